"""`ros2 security create_keystore ROOT` and `ros2 security create_enclave ROOT NAME`, done by
sros2's own code (vendored in tests/ros/vendor/sros2, see its VENDORED.md): the verbs call
`sros2.keystore.create_keystore` and `create_enclave` and nothing else, so this is what a ROS 2
install's `ros2 security` writes. Run as a script it is those two verbs; `ros2_security` runs it
in a process of its own (sros2 sets XML_CATALOG_FILES and reads ROS_DOMAIN_ID from its
environment).

    python sros2_keystore.py create_keystore ROOT
    python sros2_keystore.py create_enclave ROOT NAME
"""

import os
import pathlib
import subprocess
import sys

VENDOR = pathlib.Path(__file__).resolve().parent / "vendor" / "sros2"


def ros2_security(verb, root, *args, domain):
    """Runs `ros2 security VERB ROOT ARGS...` with ROS_DOMAIN_ID=domain; returns the completed
    process, asserting it succeeded."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain),
               # sros2's package root, as an install's prefix: its share/ has the ament index
               # entry and the xml_cache that sros2/__init__.py looks up.
               AMENT_PREFIX_PATH=os.pathsep.join(
                   p for p in [str(VENDOR), os.environ.get("AMENT_PREFIX_PATH")] if p),
               PYTHONPATH=os.pathsep.join(
                   p for p in [str(VENDOR), os.environ.get("PYTHONPATH")] if p))
    r = subprocess.run([sys.executable, __file__, verb, str(root), *map(str, args)], env=env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, f"ros2 security {verb} {root} {' '.join(args)}:\n{r.stderr}"
    return r


def main(argv):
    import sros2.errors
    import sros2.keystore

    verbs = {"create_keystore": (sros2.keystore.create_keystore, 1),
             "create_enclave": (sros2.keystore.create_enclave, 2)}
    if len(argv) < 1 or argv[0] not in verbs or len(argv) - 1 != verbs[argv[0]][1]:
        print(__doc__, file=sys.stderr)
        return 2
    create, _ = verbs[argv[0]]
    try:
        create(pathlib.Path(argv[1]), *argv[2:])
    except sros2.errors.SROS2Error as e:
        print(f"Unable to {argv[0].replace('_', ' ')}: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
