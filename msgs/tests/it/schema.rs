//! Definitions and rosbag2 schemas: the texts come from the files, nested types follow.

use wrt_msgs::{RosType, TYPES, for_each_type, type_entry};

const RULE: &str =
    "================================================================================";

fn file(rel: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)).unwrap()
}

#[test]
fn definitions_are_the_files() {
    use wrt_msgs::msg::Belief;
    use wrt_msgs::std_srvs::{TriggerRequest, TriggerResponse};
    assert_eq!(Belief::DEFINITION, file("msg/Belief.msg"));
    assert_eq!(
        wrt_msgs::geometry_msgs::Pose::DEFINITION,
        file("std/geometry_msgs/msg/Pose.msg")
    );
    let srv = file("std/std_srvs/srv/Trigger.srv");
    assert_eq!(
        format!(
            "{}---\n{}",
            TriggerRequest::DEFINITION,
            TriggerResponse::DEFINITION
        ),
        srv
    );
}

#[test]
fn pose_schema_is_in_rosbag2_form() {
    let expected = format!(
        "Point position\nQuaternion orientation\n{RULE}\nMSG: geometry_msgs/msg/Point\n{}{RULE}\n\
         MSG: geometry_msgs/msg/Quaternion\n{}",
        file("std/geometry_msgs/msg/Point.msg"),
        file("std/geometry_msgs/msg/Quaternion.msg")
    );
    assert_eq!(wrt_msgs::geometry_msgs::Pose::SCHEMA, expected);
    assert_eq!(RULE.len(), 80);
}

#[test]
fn every_schema_names_each_nested_type_once() {
    // Marker nests Header (nesting Time), Pose (Point, Quaternion), Vector3, ColorRGBA, Duration,
    // CompressedImage (Header again, not repeated), UVCoordinate and MeshFile: 12 with Marker.
    let s = wrt_msgs::visualization_msgs::MarkerArray::SCHEMA;
    let deps: Vec<&str> = s.lines().filter_map(|l| l.strip_prefix("MSG: ")).collect();
    let mut unique = deps.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(deps.len(), unique.len(), "{deps:?}");
    assert_eq!(deps.len(), 12, "{deps:?}");
    assert_eq!(deps[0], "visualization_msgs/msg/Marker");
    assert_eq!(s.matches(RULE).count(), deps.len());
    macro_rules! check {
        ($t:ty) => {{
            let e = type_entry(<$t>::TYPE_NAME).unwrap();
            assert_eq!(e.schema, <$t>::SCHEMA);
            assert!(e.schema.starts_with(<$t>::DEFINITION));
        }};
    }
    for_each_type!(check);
    assert!(TYPES.windows(2).all(|w| w[0].type_name < w[1].type_name));
}
