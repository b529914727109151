//! The true world as the simulator sees it: fixed collision bodies with precomputed bounds.

use super::exact::distance;
use crate::error::{Error, Result};
use crate::robot::Body;
use crate::world::{Pose2, Scene, WorldBody};
use nalgebra::{Isometry3, Point3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::query::PointQuery;

/// The obstacles of one simulated world, built once and shared by every execution in it.
///
/// Compound obstacles (the pitcher's body and handle pieces) are split into their convex parts,
/// each with its own world bounding box, so that every query meets one convex part at a time
/// and distant parts are culled by their boxes.
#[derive(Debug, Clone)]
pub struct Environment {
    bodies: Vec<WorldBody>,
    /// The convex (or otherwise non-compound) parts, named and kinded after their body.
    parts: Vec<WorldBody>,
    aabbs: Vec<Aabb>,
}

impl Environment {
    /// An environment of the placed world `bodies` (the obstacles every hand and arm body is
    /// checked against).
    ///
    /// # Errors
    /// `InvalidConfig` naming the body if its pose is not finite or its name is empty.
    pub fn new(bodies: Vec<WorldBody>) -> Result<Environment> {
        for (k, o) in bodies.iter().enumerate() {
            let t = o.isometry.translation.vector;
            let r = o.isometry.rotation.coords;
            if !t.iter().chain(r.iter()).all(|v| v.is_finite()) {
                return Err(Error::invalid_config(
                    format!("obstacle `{}` isometry", o.name),
                    format!("{:?} / {:?} is not finite", t.as_slice(), r.as_slice()),
                ));
            }
            if o.name.trim().is_empty() {
                return Err(Error::invalid_config(
                    format!("obstacle {k} name"),
                    "must not be empty",
                ));
            }
        }
        let mut parts = Vec::new();
        for o in &bodies {
            match o.shape.as_compound() {
                Some(c) => parts.extend(c.shapes().iter().map(|(iso, shape)| WorldBody {
                    name: o.name.clone(),
                    kind: o.kind,
                    isometry: o.isometry * iso,
                    shape: shape.clone(),
                })),
                None => parts.push(o.clone()),
            }
        }
        let aabbs = parts
            .iter()
            .map(|o| o.shape.compute_aabb(&o.isometry))
            .collect();
        Ok(Environment {
            bodies,
            parts,
            aabbs,
        })
    }

    /// The scene's table and object (at the scene's true pose), in that order.
    ///
    /// # Errors
    /// As [`Environment::new`] (a scene's bodies are always valid).
    pub fn from_scene(scene: &Scene) -> Result<Environment> {
        Environment::new(scene.bodies())
    }

    /// The scene's table with the object placed at `w` instead of its true pose (a belief
    /// state, or the object frame at the origin for relative tables).
    ///
    /// # Errors
    /// `InvalidConfig` if `w` is not finite.
    pub fn from_scene_at(scene: &Scene, w: &Pose2) -> Result<Environment> {
        Environment::new(scene.bodies_at(w))
    }

    /// The bodies, in the order given.
    pub fn bodies(&self) -> &[WorldBody] {
        &self.bodies
    }

    /// The non-compound parts every query runs against, named after their bodies.
    pub(crate) fn parts(&self) -> &[WorldBody] {
        &self.parts
    }

    /// A lower bound on the distance from a sphere to part `k` (0 if they may touch).
    pub(crate) fn sphere_lower_bound(&self, k: usize, center: &Point3<f64>, radius: f64) -> f64 {
        (self.aabbs[k].distance_to_local_point(center, true) - radius).max(0.0)
    }

    /// Exact distance (0 when touching) from the robot `body` placed at `pose` to part `k`.
    ///
    /// # Errors
    /// `InvalidConfig` naming the body and the part if parry cannot compute the distance of
    /// their shapes.
    pub(crate) fn part_distance(
        &self,
        k: usize,
        body: &Body,
        pose: &Isometry3<f64>,
    ) -> Result<f64> {
        let o = &self.parts[k];
        distance(pose, body.shape.as_ref(), &o.isometry, o.shape.as_ref())
            .map(|d| d.max(0.0))
            .map_err(|_| {
                Error::invalid_config(
                    format!("collision `{}` against obstacle `{}`", body.name, o.name),
                    "parry cannot compute the distance of this pair of shapes",
                )
            })
    }

    /// Whether a box may touch part `k`.
    pub(crate) fn aabb_may_touch(&self, k: usize, aabb: &Aabb) -> bool {
        self.aabbs[k].intersects(aabb)
    }
}
