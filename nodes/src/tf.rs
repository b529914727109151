//! tf2 for the node set: the robot model's link frames as `robot_state_publisher` sends them,
//! and planar poses as frames.
//!
//! # Frames (REP 103, REP 105)
//! Metres and radians, right-handed, x forward, z up. The URDF's root link (`wam/base_link`, the
//! base frame of every pose the nodes publish) is the root of the tree; each joint gives its
//! child link's frame in its parent link's frame, named as the URDF names the links. Planar
//! poses on the table (the estimate, the simulated true pose) are frames under the frame their
//! node publishes poses in (its `frame_id` parameter), at z = 0 and turned by their yaw about z:
//! the same placement as `/wrt/pose_estimate`'s pose.
//!
//! The transforms come from the core's [`Tree`] (each [`Joint::transform`](wrt::robot::Joint::transform)),
//! so tf and the library's kinematics agree by construction.

use nalgebra::Isometry3;
use wrt::robot::{JointKind, Tree};
use wrt::world::Pose2;
use wrt_msgs::builtin_interfaces::Time;
use wrt_msgs::geometry_msgs::{Quaternion, Transform, TransformStamped, Vector3};
use wrt_msgs::tf2_msgs::TFMessage;

use crate::convert::{header, yaw_quaternion};

/// The frame of the `belief_estimator`'s most likely object pose `w*(b)`, under its `frame_id`.
pub const OBJECT_ESTIMATE_FRAME: &str = "wrt/object_estimate";

/// The frame of the simulated object's hidden true pose, under `sim_arm`'s `frame_id`; only
/// with its debug parameter `debug_true_pose_frame` on: a real arm has no such frame.
pub const TRUE_POSE_FRAME: &str = "sim/object_true";

/// A rigid transform as `geometry_msgs/Transform` carries it.
pub fn transform(iso: &Isometry3<f64>) -> Transform {
    let t = iso.translation.vector;
    let q = iso.rotation;
    Transform {
        translation: Vector3 {
            x: t.x,
            y: t.y,
            z: t.z,
        },
        rotation: Quaternion {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        },
    }
}

/// The frame `child` in `parent`, stamped `stamp`.
pub fn transform_stamped(
    parent: &str,
    child: &str,
    stamp: Time,
    iso: &Isometry3<f64>,
) -> TransformStamped {
    TransformStamped {
        header: header(stamp, parent),
        child_frame_id: child.into(),
        transform: transform(iso),
    }
}

/// The planar pose `p` as the frame `child` in `parent` (z = 0, the yaw about z).
pub fn planar_frame(parent: &str, child: &str, stamp: Time, p: &Pose2) -> TransformStamped {
    TransformStamped {
        header: header(stamp, parent),
        child_frame_id: child.into(),
        transform: Transform {
            translation: Vector3 {
                x: p.x,
                y: p.y,
                z: 0.0,
            },
            rotation: yaw_quaternion(p.theta),
        },
    }
}

/// What `robot_state_publisher` publishes for a tree: the frames of the fixed joints' children
/// once on `/tf_static`, those of the moving joints' children on `/tf` with every joint state.
#[derive(Debug, Clone)]
pub struct LinkFrames {
    tree: Tree,
    moving: Vec<usize>,
    fixed: Vec<usize>,
}

impl LinkFrames {
    /// The frames of `tree`, in its topological order (a parent's frame before its children's).
    pub fn new(tree: &Tree) -> LinkFrames {
        let (fixed, moving) = tree
            .order
            .iter()
            .partition(|&&j| tree.joints[j].kind == JointKind::Fixed);
        LinkFrames {
            tree: tree.clone(),
            moving,
            fixed,
        }
    }

    /// How many frames go on `/tf` with each joint state.
    pub fn moving_count(&self) -> usize {
        self.moving.len()
    }

    fn frames(&self, joints: &[usize], values: Option<&[f64]>, stamp: &Time) -> TFMessage {
        let links = &self.tree.links;
        TFMessage {
            transforms: joints
                .iter()
                .map(|&j| {
                    let joint = &self.tree.joints[j];
                    let at = joint.transform(values.map_or(0.0, |v| v[j]));
                    transform_stamped(
                        &links[joint.parent].name,
                        &links[joint.child].name,
                        stamp.clone(),
                        &at,
                    )
                })
                .collect(),
        }
    }

    /// `/tf_static`: every fixed joint's child in its parent, in one message.
    pub fn fixed_frames(&self, stamp: Time) -> TFMessage {
        self.frames(&self.fixed, None, &stamp)
    }

    /// `/tf`: every moving joint's child in its parent at `values` (one per joint of the tree,
    /// indexed as [`Tree::joints`], mimic joints holding their derived values, as
    /// [`Robot::joint_values`](wrt::robot::Robot::joint_values) gives them), stamped `stamp`.
    ///
    /// # Panics
    /// If `values` has fewer entries than the tree has joints (a caller's bug: the values come
    /// from the same model).
    pub fn moving_frames(&self, values: &[f64], stamp: Time) -> TFMessage {
        assert!(
            values.len() >= self.tree.joints.len(),
            "{} joint values for {} joints",
            values.len(),
            self.tree.joints.len()
        );
        self.frames(&self.moving, Some(values), &stamp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};
    use std::collections::HashMap;
    use wrt::robot::{HandConfig, Robot, home};

    fn iso(t: &Transform) -> Isometry3<f64> {
        let q = &t.rotation;
        Isometry3::from_parts(
            Translation3::new(t.translation.x, t.translation.y, t.translation.z),
            UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)),
        )
    }

    /// Composes the tf tree of both messages from the root: every link's frame in the base.
    fn compose(root: &str, msgs: &[&TFMessage]) -> HashMap<String, Isometry3<f64>> {
        let mut parent_of = HashMap::new();
        for m in msgs {
            for t in &m.transforms {
                let old = parent_of.insert(
                    t.child_frame_id.clone(),
                    (t.header.frame_id.clone(), iso(&t.transform)),
                );
                assert!(old.is_none(), "{} is a child twice", t.child_frame_id);
            }
        }
        let mut out = HashMap::from([(root.to_owned(), Isometry3::identity())]);
        fn place(
            f: &str,
            parent_of: &HashMap<String, (String, Isometry3<f64>)>,
            out: &mut HashMap<String, Isometry3<f64>>,
        ) -> Isometry3<f64> {
            if let Some(p) = out.get(f) {
                return *p;
            }
            let (parent, t) = &parent_of[f];
            let p = place(parent, parent_of, out) * t;
            out.insert(f.to_owned(), p);
            p
        }
        for f in parent_of.keys() {
            place(f, &parent_of, &mut out);
        }
        out
    }

    #[test]
    fn the_frames_are_the_models_link_poses() {
        let robot = Robot::wam_bh8();
        let tree = robot.tree();
        let frames = LinkFrames::new(tree);
        let hand = HandConfig {
            spread: 0.4,
            proximal: [0.3, 1.0, 1.7],
        };
        let arm = home() + wrt::robot::ArmConfig::from([0.1, -0.2, 0.3, -0.1, 0.2, 0.1, -0.3]);
        let stamp = Time { sec: 5, nanosec: 7 };
        let moving = frames.moving_frames(&robot.joint_values(&arm, &hand), stamp.clone());
        let fixed = frames.fixed_frames(stamp.clone());
        assert_eq!(
            moving.transforms.len() + fixed.transforms.len(),
            tree.links.len() - 1
        );
        assert_eq!(frames.moving_count(), moving.transforms.len());
        assert!(moving.transforms.iter().all(|t| t.header.stamp == stamp));
        let root = &tree.links[tree.root].name;
        let placed = compose(root, &[&moving, &fixed]);
        let want = robot.link_poses(&arm, &hand);
        assert_eq!(placed.len(), tree.links.len());
        for (l, link) in tree.links.iter().enumerate() {
            let got = placed[&link.name];
            let d = got.inverse() * want[l];
            assert!(
                d.translation.vector.norm() < 1e-12 && d.rotation.angle() < 1e-12,
                "{}",
                link.name
            );
        }
        let tool = placed[wrt::robot::TOOL_LINK].inverse() * robot.tool_pose(&arm);
        assert!(tool.translation.vector.norm() < 1e-12 && tool.rotation.angle() < 1e-12);
        for t in &fixed.transforms {
            let j = tree
                .joints
                .iter()
                .find(|j| tree.links[j.child].name == t.child_frame_id)
                .unwrap();
            assert_eq!(j.kind, JointKind::Fixed, "{}", t.child_frame_id);
        }
    }

    /// The shipped Foxglove layout names only topics the node set publishes and frames it has.
    #[test]
    fn the_foxglove_layout_names_what_the_nodes_publish() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/foxglove/wrt.json");
        let layout: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let topics = crate::endpoints::node_set_topics();
        let panels = layout["configById"].as_object().unwrap();
        let scene = &panels["3D!wrt-scene"];
        let named = scene["topics"].as_object().unwrap().keys().cloned();
        let paths = panels.values().flat_map(|p| {
            let plotted = p["paths"].as_array().into_iter().flatten();
            plotted
                .filter_map(|v| v["value"].as_str())
                .chain(p["topicPath"].as_str())
                .map(|v| v.split('.').next().unwrap().to_owned())
                .collect::<Vec<_>>()
        });
        for t in named.chain(paths) {
            assert!(
                topics.contains(&t.as_str()),
                "{t} is no topic of the node set"
            );
        }
        let robot = Robot::wam_bh8();
        let root = &robot.tree().links[robot.tree().root].name;
        assert_eq!(scene["followTf"], root.as_str());
        for f in scene["transforms"].as_object().unwrap().keys() {
            let f = f.strip_prefix("frame:").unwrap();
            assert!([OBJECT_ESTIMATE_FRAME, TRUE_POSE_FRAME].contains(&f), "{f}");
        }
        for l in layout["layout"].to_string().split('"') {
            if l.contains('!') {
                assert!(panels.contains_key(l), "{l} has no configuration");
            }
        }
    }

    #[test]
    fn a_planar_frame_is_the_pose_at_table_level() {
        let p = Pose2::new(0.6, -0.1, 0.5);
        let t = planar_frame("wam/base_link", "x", Time::default(), &p);
        assert_eq!(t.header.frame_id, "wam/base_link");
        let i = iso(&t.transform);
        let want = p.to_isometry(0.0);
        assert!((i.inverse() * want).translation.vector.norm() < 1e-15);
        assert!((i.rotation.angle_to(&want.rotation)).abs() < 1e-12);
    }
}
