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

/// The hashes of the action's derived types, as rosidl (Kilted) writes them in the
/// `type_hashes` of `share/wrt_msgs/action/ExecuteGrasp.json` (tests/ros/test_type_hash.py
/// checks every derived type against that file; this pins the values without the Python peer).
#[test]
fn execute_grasp_derived_type_hashes_are_rosidls() {
    use wrt_msgs::RosAction;
    let h = wrt_msgs::msg::ExecuteGrasp::TYPE_HASHES;
    assert_eq!(
        h.send_goal_request,
        "RIHS01_12dba037d035900b779ab3abedb14ebc2622a758d8fc72772a1a182f785f76e1"
    );
    assert_eq!(
        h.send_goal_response,
        "RIHS01_a20f771e6c172e0c12ee655c6c747f408938d545dd5c52c513129560ff681f3f"
    );
    assert_eq!(
        h.get_result_request,
        "RIHS01_6dbc3f4633ea1fafa0a2a1ac3e5dd0613bb46bb027c142e476d742a827e5ff00"
    );
    assert_eq!(
        h.get_result_response,
        "RIHS01_4b1bfc94ca89057e5e445ea4c05451e3ee2a31f92bc3d53df532db6a82067bbe"
    );
    assert_eq!(
        h.feedback_message,
        "RIHS01_2c1a0fd5e652f13267ed509949ddd1efc68dc6d2494ee64c43c66279fe625da3"
    );
    assert_eq!(wrt_msgs::ACTIONS.len(), 1);
    assert_eq!(wrt_msgs::ACTIONS[0].type_hashes, h);
}
