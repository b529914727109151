//! The kinematic tree read from a URDF: links, joints, a validated topological order, and
//! forward kinematics over the whole tree.

use crate::error::{Error, Result};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;

/// How a joint moves its child link relative to its parent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointKind {
    /// Rotation about the axis, within `[lower, upper]` radians.
    Revolute {
        /// Lowest allowed angle, radians.
        lower: f64,
        /// Highest allowed angle, radians.
        upper: f64,
    },
    /// Unlimited rotation about the axis.
    Continuous,
    /// Translation along the axis, within `[lower, upper]` metres.
    Prismatic {
        /// Lowest allowed displacement, metres.
        lower: f64,
        /// Highest allowed displacement, metres.
        upper: f64,
    },
    /// No motion.
    Fixed,
}

impl JointKind {
    /// The `(lower, upper)` limits, or `None` for continuous and fixed joints.
    pub fn limits(&self) -> Option<(f64, f64)> {
        match *self {
            JointKind::Revolute { lower, upper } | JointKind::Prismatic { lower, upper } => {
                Some((lower, upper))
            }
            JointKind::Continuous | JointKind::Fixed => None,
        }
    }
}

/// A joint whose value follows another: `value = multiplier * leader + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mimic {
    /// Index of the leading joint in [`Tree::joints`].
    pub joint: usize,
    /// Factor on the leader's value.
    pub multiplier: f64,
    /// Added after scaling (radians or metres).
    pub offset: f64,
}

/// One link of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// The URDF name.
    pub name: String,
    /// Index of the joint whose child this link is; `None` for the root.
    pub parent_joint: Option<usize>,
}

/// One joint of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The URDF name.
    pub name: String,
    /// How it moves, with its limits.
    pub kind: JointKind,
    /// Index of the parent link in [`Tree::links`].
    pub parent: usize,
    /// Index of the child link in [`Tree::links`].
    pub child: usize,
    /// The child frame in the parent frame at joint value zero.
    pub origin: Isometry3<f64>,
    /// The motion axis in the joint frame (unit length).
    pub axis: Unit<Vector3<f64>>,
    /// The joint this one follows, if any.
    pub mimic: Option<Mimic>,
}

impl Joint {
    /// The child link's frame in the parent link's frame at joint value `value`.
    pub fn transform(&self, value: f64) -> Isometry3<f64> {
        match self.kind {
            JointKind::Revolute { .. } | JointKind::Continuous => {
                self.origin * UnitQuaternion::from_axis_angle(&self.axis, value)
            }
            JointKind::Prismatic { .. } => {
                self.origin * Translation3::from(self.axis.into_inner() * value)
            }
            JointKind::Fixed => self.origin,
        }
    }
}

/// A validated kinematic tree: one root, every other link the child of exactly one joint.
#[derive(Debug, Clone)]
pub struct Tree {
    /// Links, in URDF order.
    pub links: Vec<Link>,
    /// Joints, in URDF order.
    pub joints: Vec<Joint>,
    /// Index of the root link.
    pub root: usize,
    /// Joint indices such that a joint's parent link is placed before the joint is visited.
    pub order: Vec<usize>,
}

impl Tree {
    /// Builds and validates the tree of a parsed URDF; `origin` names the source in errors.
    pub(crate) fn from_urdf(urdf: &urdf_rs::Robot, origin: &str) -> Result<Tree> {
        let bad = |reason: String| Error::invalid_model(origin, reason);
        let mut link_index = HashMap::new();
        let mut links = Vec::with_capacity(urdf.links.len());
        for (i, l) in urdf.links.iter().enumerate() {
            if link_index.insert(l.name.as_str(), i).is_some() {
                return Err(bad(format!("link `{}` is defined twice", l.name)));
            }
            links.push(Link {
                name: l.name.clone(),
                parent_joint: None,
            });
        }
        if links.is_empty() {
            return Err(bad("the model has no links".into()));
        }
        let mut joint_index = HashMap::new();
        for (i, j) in urdf.joints.iter().enumerate() {
            if joint_index.insert(j.name.as_str(), i).is_some() {
                return Err(bad(format!("joint `{}` is defined twice", j.name)));
            }
        }
        let mut joints = Vec::with_capacity(urdf.joints.len());
        for (i, j) in urdf.joints.iter().enumerate() {
            let find = |role: &str, name: &str| {
                link_index.get(name).copied().ok_or_else(|| {
                    bad(format!(
                        "joint `{}`: {role} link `{name}` is not defined",
                        j.name
                    ))
                })
            };
            let parent = find("parent", &j.parent.link)?;
            let child = find("child", &j.child.link)?;
            if let Some(other) = links[child].parent_joint {
                return Err(bad(format!(
                    "link `{}` is the child of two joints, `{}` and `{}`",
                    j.child.link, urdf.joints[other].name, j.name
                )));
            }
            links[child].parent_joint = Some(i);
            let kind = joint_kind(j).map_err(|r| bad(format!("joint `{}`: {r}", j.name)))?;
            let origin = pose(&j.origin)
                .ok_or_else(|| bad(format!("joint `{}`: origin is not finite", j.name)))?;
            let axis = Vector3::from(j.axis.xyz.0);
            let axis = if kind == JointKind::Fixed {
                Vector3::z_axis()
            } else if axis.iter().all(|v| v.is_finite()) && axis.norm() > 1e-9 {
                Unit::new_normalize(axis)
            } else {
                return Err(bad(format!(
                    "joint `{}`: axis {:?} is zero or not finite",
                    j.name, j.axis.xyz.0
                )));
            };
            joints.push(Joint {
                name: j.name.clone(),
                kind,
                parent,
                child,
                origin,
                axis,
                mimic: None,
            });
        }
        for (i, j) in urdf.joints.iter().enumerate() {
            let Some(m) = &j.mimic else { continue };
            let leader = *joint_index.get(m.joint.as_str()).ok_or_else(|| {
                bad(format!(
                    "joint `{}`: mimics unknown joint `{}`",
                    j.name, m.joint
                ))
            })?;
            let multiplier = m.multiplier.unwrap_or(1.0);
            let offset = m.offset.unwrap_or(0.0);
            if !multiplier.is_finite() || !offset.is_finite() {
                return Err(bad(format!(
                    "joint `{}`: mimic multiplier/offset not finite",
                    j.name
                )));
            }
            if urdf.joints[leader].mimic.is_some() || leader == i {
                return Err(bad(format!(
                    "joint `{}`: mimics `{}`, which is itself a mimic joint",
                    j.name, m.joint
                )));
            }
            if joints[leader].kind == JointKind::Fixed || joints[i].kind == JointKind::Fixed {
                return Err(bad(format!(
                    "joint `{}`: mimic between `{}` and a fixed joint",
                    j.name, m.joint
                )));
            }
            joints[i].mimic = Some(Mimic {
                joint: leader,
                multiplier,
                offset,
            });
        }
        let roots: Vec<usize> = (0..links.len())
            .filter(|&l| links[l].parent_joint.is_none())
            .collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => return Err(bad("no root link: the joints form a cycle".into())),
            many => {
                let names: Vec<&str> = many.iter().map(|&l| links[l].name.as_str()).collect();
                return Err(bad(format!(
                    "{} root links (links that are no joint's child): {}",
                    many.len(),
                    names.join(", ")
                )));
            }
        };
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
        for (i, j) in joints.iter().enumerate() {
            children[j.parent].push(i);
        }
        let mut order = Vec::with_capacity(joints.len());
        let mut stack = vec![root];
        while let Some(l) = stack.pop() {
            for &j in &children[l] {
                order.push(j);
                stack.push(joints[j].child);
            }
        }
        if order.len() != joints.len() {
            let reached: Vec<bool> = {
                let mut r = vec![false; joints.len()];
                for &j in &order {
                    r[j] = true;
                }
                r
            };
            let lost = (0..joints.len()).find(|&j| !reached[j]).unwrap_or(0);
            return Err(bad(format!(
                "joint `{}` is part of a cycle (not reachable from root link `{}`)",
                joints[lost].name, links[root].name
            )));
        }
        Ok(Tree {
            links,
            joints,
            root,
            order,
        })
    }

    /// Index of the link named `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }

    /// Index of the joint named `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Overwrites every mimic joint's entry of `values` from its leader.
    pub fn apply_mimics(&self, values: &mut [f64]) {
        for (i, j) in self.joints.iter().enumerate() {
            if let Some(m) = j.mimic {
                values[i] = m.multiplier * values[m.joint] + m.offset;
            }
        }
    }

    /// Forward kinematics of every link frame.
    ///
    /// # Arguments
    /// * `values`: one value per joint (index as in [`Tree::joints`]; fixed joints ignored,
    ///   mimic joints must already hold their derived value, see [`Tree::apply_mimics`]).
    /// * `root_pose`: the pose given to the root link.
    /// * `out`: one pose per link, overwritten.
    ///
    /// Values outside the joint limits are used as given: this is geometry, not control.
    pub fn link_poses_into(
        &self,
        values: &[f64],
        root_pose: &Isometry3<f64>,
        out: &mut [Isometry3<f64>],
    ) {
        out[self.root] = *root_pose;
        for &j in &self.order {
            let joint = &self.joints[j];
            out[joint.child] = out[joint.parent] * joint.transform(values[j]);
        }
    }

    /// The joint indices from the root down to `link`, root first.
    pub fn path_to(&self, link: usize) -> Vec<usize> {
        let mut path = Vec::new();
        let mut l = link;
        while let Some(j) = self.links[l].parent_joint {
            path.push(j);
            l = self.joints[j].parent;
        }
        path.reverse();
        path
    }

    /// Whether `link` is `ancestor` or lies below it.
    pub fn is_descendant(&self, link: usize, ancestor: usize) -> bool {
        let mut l = link;
        loop {
            if l == ancestor {
                return true;
            }
            match self.links[l].parent_joint {
                Some(j) => l = self.joints[j].parent,
                None => return false,
            }
        }
    }
}

fn joint_kind(j: &urdf_rs::Joint) -> std::result::Result<JointKind, String> {
    let limits = || {
        let (lower, upper) = (j.limit.lower, j.limit.upper);
        if lower.is_nan() || upper.is_nan() || lower > upper {
            Err(format!("limits [{lower}, {upper}] are not an interval"))
        } else {
            Ok((lower, upper))
        }
    };
    Ok(match j.joint_type {
        urdf_rs::JointType::Revolute => {
            let (lower, upper) = limits()?;
            JointKind::Revolute { lower, upper }
        }
        urdf_rs::JointType::Prismatic => {
            let (lower, upper) = limits()?;
            JointKind::Prismatic { lower, upper }
        }
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        ref other => return Err(format!("unsupported joint type {other:?}")),
    })
}

/// A URDF origin as an isometry (URDF rpy is fixed-axis roll, pitch, yaw: `Rz * Ry * Rx`).
pub(crate) fn pose(p: &urdf_rs::Pose) -> Option<Isometry3<f64>> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    if [x, y, z, r, pi, ya].iter().all(|v| v.is_finite()) {
        Some(Isometry3::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(r, pi, ya),
        ))
    } else {
        None
    }
}
