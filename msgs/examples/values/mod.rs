//! The hand-made example values of `cdr_dump` and `ros2_peer`, built the same way in
//! `tests/ros/test_cdr.py`.

use wrt_msgs::builtin_interfaces::{Duration, Time};
use wrt_msgs::geometry_msgs::{
    Point, Pose, Pose2D, PoseWithCovarianceStamped, Quaternion, Vector3,
};
use wrt_msgs::msg::{Belief, BeliefGrid, ContactObservation, ExecutionStatus, TrajectoryCommand};
use wrt_msgs::sensor_msgs::JointState;
use wrt_msgs::std_msgs::{ColorRGBA, Header};
use wrt_msgs::trajectory_msgs::{JointTrajectory, JointTrajectoryPoint};
use wrt_msgs::visualization_msgs::{Marker, MarkerArray};

pub fn header(sec: i32, frame: &str) -> Header {
    Header {
        stamp: Time {
            sec,
            nanosec: 250_000_000,
        },
        frame_id: frame.into(),
    }
}

pub const ARM: [&str; 7] = [
    "wam_j1", "wam_j2", "wam_j3", "wam_j4", "wam_j5", "wam_j6", "wam_j7",
];

/// Every example value.
pub struct Examples {
    pub contact: ContactObservation,
    pub command: TrajectoryCommand,
    pub belief: Belief,
    pub status: ExecutionStatus,
    pub joints: JointState,
    pub pose: PoseWithCovarianceStamped,
    pub markers: MarkerArray,
}

/// Builds them.
pub fn examples() -> Examples {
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
        command_id: 42,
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
        failed_probability: 0.0,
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
        ending: String::new(),
        detail: "IG - c FP is the largest".into(),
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
    Examples {
        contact,
        command,
        belief,
        status,
        joints,
        pose,
        markers,
    }
}
