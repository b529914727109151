"""The rosbag2 schemas of the Rust types decode the Rust bytes in both independent bag readers."""

import pytest
from conftest import plain
from mcap_ros2._dynamic import generate_dynamic
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from test_cdr import cases, python_value

MSG_CASES = [c for c in cases() if "/msg/" in c[0]]


@pytest.mark.parametrize("type_name,label", MSG_CASES, ids=lambda v: v)
def test_schema_decodes_rust_bytes(rust_dump, rust_schemas, type_name, label):
    schema = rust_schemas[type_name]
    rust = rust_dump[(type_name, label)]
    expected = plain(python_value(type_name, label))

    store = get_typestore(Stores.EMPTY)
    store.register(get_types_from_msg(schema, type_name))
    value = store.deserialize_cdr(rust, type_name)
    assert plain(value) == expected
    assert store.serialize_cdr(value, type_name) == rust

    decoded = generate_dynamic(type_name, schema)[type_name](rust)
    assert plain(decoded) == expected


def test_every_message_has_a_schema(rust_schemas):
    assert {t for t, _ in MSG_CASES} <= set(rust_schemas)
