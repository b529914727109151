//! Prints the CDR bytes of fixed values of every wrt_msgs type, for `tests/ros/` to compare with
//! rclpy's, and decodes bytes rclpy made.
//!
//! ```text
//! cdr_dump                      # one line per value: TYPE_NAME <TAB> LABEL <TAB> HEX
//! cdr_dump decode TYPE_NAME HEX # decodes HEX as TYPE_NAME and prints it re-encoded
//! cdr_dump schemas              # one line per type: TYPE_NAME <TAB> HEX of its rosbag2 schema
//! ```
//! Labels: `sample` (the rule of `wrt_msgs::sample`, for every type), `default` (every type) and
//! `example` (hand-made values of the types the project publishes, built the same way in
//! `tests/ros/test_cdr.py`).

use std::process::ExitCode;

use wrt_msgs::builtin_interfaces::{Duration, Time};
use wrt_msgs::geometry_msgs::{
    Point, Pose, Pose2D, PoseWithCovarianceStamped, Quaternion, Vector3,
};
use wrt_msgs::msg::{Belief, BeliefGrid, ContactObservation, ExecutionStatus, TrajectoryCommand};
use wrt_msgs::sensor_msgs::JointState;
use wrt_msgs::std_msgs::{ColorRGBA, Header};
use wrt_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use wrt_msgs::visualization_msgs::{Marker, MarkerArray};
use wrt_msgs::{RosType, for_each_type, from_cdr, sample::sample, to_cdr};

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn unhex(text: &str) -> Option<Vec<u8>> {
    if !text.len().is_multiple_of(2) {
        return None;
    }
    (0..text.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(text.get(i..i + 2)?, 16).ok())
        .collect()
}

fn line<T: RosType>(label: &str, value: &T) -> String {
    let bytes = to_cdr(value).unwrap_or_else(|e| panic!("{e}"));
    format!("{}\t{label}\t{}", T::TYPE_NAME, hex(&bytes))
}

fn header(sec: i32, frame: &str) -> Header {
    Header {
        stamp: Time {
            sec,
            nanosec: 250_000_000,
        },
        frame_id: frame.into(),
    }
}

const ARM: [&str; 7] = [
    "wam_j1", "wam_j2", "wam_j3", "wam_j4", "wam_j5", "wam_j6", "wam_j7",
];

fn examples() -> Vec<String> {
    let names: Vec<String> = ARM.iter().map(|s| (*s).to_owned()).collect();
    let contact = ContactObservation {
        header: header(12, "wam_base"),
        command_id: 42,
        outcome: ContactObservation::OUTCOME_CONTACT,
        waypoint_index: 3,
        joint_names: names.clone(),
        joint_positions: vec![0.1, -0.2, 0.3, 1.5, -0.5, 0.25, 0.0],
        sensor_names: vec![
            "f1_tip".into(),
            "f2_tip".into(),
            "f3_tip".into(),
            "palm".into(),
        ],
        touched: vec![true, false, false, false],
        forces: vec![2.5, 0.0, 0.0, 0.0],
        finger_angles: vec![],
    };
    let point = |t: f64, sec: i32| JointTrajectoryPoint {
        positions: vec![t, -t, 0.5, 1.0 + t, 0.0, 0.75, -0.125],
        time_from_start: Duration { sec, nanosec: 500 },
        ..Default::default()
    };
    let command = TrajectoryCommand {
        header: header(11, "table"),
        command_id: 42,
        wrt_name: "box_top_grasp".into(),
        estimated_pose: Pose2D {
            x: 0.55,
            y: -0.125,
            theta: 0.3,
        },
        trajectory: JointTrajectory {
            header: header(11, "wam_base"),
            joint_names: names.clone(),
            points: vec![point(0.0, 0), point(0.25, 2), point(0.5, 4)],
        },
        guarded: true,
        close_hand: true,
    };
    let belief = Belief {
        header: header(13, "table"),
        grid: BeliefGrid {
            origin: Pose2D {
                x: 0.45,
                y: -0.2,
                theta: -0.4,
            },
            x_step: 0.01,
            y_step: 0.01,
            theta_step: 0.05,
            x_count: 21,
            y_count: 41,
            theta_count: 17,
        },
        most_likely_pose: Pose2D {
            x: 0.55,
            y: -0.1,
            theta: 0.0,
        },
        most_likely_probability: 0.5,
        entropy: 1.0397207708399179,
        goal_probability: 0.875,
        cell_indices: vec![7, 700, 14000],
        probabilities: vec![0.25, 0.5, 0.25],
    };
    let status = ExecutionStatus {
        header: header(14, ""),
        mode: ExecutionStatus::MODE_INFORMATION,
        wrt_name: "box_side_probe".into(),
        command_id: 43,
        information_gain: 4.95,
        failure_probability: 0.0625,
        attempt: 2,
        done: false,
        success: false,
    };
    let joints = JointState {
        header: header(15, ""),
        name: names,
        position: vec![0.0, 0.5, 0.0, 1.25, 0.0, -0.5, 0.0],
        velocity: vec![],
        effort: vec![0.5; 7],
    };
    let mut pose = PoseWithCovarianceStamped {
        header: header(16, "table"),
        ..Default::default()
    };
    pose.pose.pose.position = Point {
        x: 0.55,
        y: -0.1,
        z: 0.8,
    };
    pose.pose.pose.orientation = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.25,
        w: 0.96875,
    };
    pose.pose.covariance[0] = 0.0001;
    pose.pose.covariance[7] = 0.0004;
    pose.pose.covariance[35] = 0.01;
    let marker = Marker {
        header: header(17, "table"),
        ns: "belief".into(),
        id: 3,
        r#type: Marker::SPHERE_LIST,
        action: Marker::ADD,
        pose: Pose::default(),
        scale: Vector3 {
            x: 0.01,
            y: 0.01,
            z: 0.01,
        },
        color: ColorRGBA {
            r: 1.0,
            g: 0.5,
            b: 0.0,
            a: 0.75,
        },
        points: vec![
            Point {
                x: 0.5,
                y: 0.0,
                z: 0.75,
            },
            Point {
                x: 0.5,
                y: 0.01,
                z: 0.75,
            },
        ],
        text: "w*".into(),
        ..Default::default()
    };
    let markers = MarkerArray {
        markers: vec![marker.clone(), Marker { id: 4, ..marker }],
    };
    vec![
        line("example", &contact),
        line("example", &command),
        line("example", &belief),
        line("example", &status),
        line("example", &joints),
        line("example", &pose),
        line("example", &markers),
    ]
}

fn decode(type_name: &str, hex_text: &str) -> Result<String, String> {
    let bytes = unhex(hex_text).ok_or_else(|| format!("'{hex_text}' is not hex"))?;
    macro_rules! try_type {
        ($t:ty) => {
            if <$t>::TYPE_NAME == type_name {
                let v: $t = from_cdr(&bytes).map_err(|e| e.to_string())?;
                return Ok(hex(&to_cdr(&v).map_err(|e| e.to_string())?));
            }
        };
    }
    for_each_type!(try_type);
    Err(format!("unknown type '{type_name}'"))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [] => {
            macro_rules! dump {
                ($t:ty) => {
                    println!("{}", line("sample", &sample::<$t>()));
                    println!("{}", line("default", &<$t>::default()));
                };
            }
            for_each_type!(dump);
            for l in examples() {
                println!("{l}");
            }
            ExitCode::SUCCESS
        }
        [cmd] if cmd == "schemas" => {
            for e in wrt_msgs::TYPES {
                println!("{}\t{}", e.type_name, hex(e.schema.as_bytes()));
            }
            ExitCode::SUCCESS
        }
        [cmd, ty, h] if cmd == "decode" => match decode(ty, h) {
            Ok(out) => {
                println!("{out}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("cdr_dump: {e}");
                ExitCode::FAILURE
            }
        },
        _ => {
            eprintln!("usage: cdr_dump | cdr_dump decode TYPE_NAME HEX | cdr_dump schemas");
            ExitCode::from(2)
        }
    }
}
