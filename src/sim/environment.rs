//! The true world as the simulator sees it: fixed collision bodies with precomputed bounds.

use crate::error::{Error, Result};
use crate::world::{Pose2, Scene, WorldBody};
use nalgebra::{Isometry3, Point3};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::SharedShape;

/// One fixed collision body of the world (the table, the object).
#[derive(Clone)]
pub struct Obstacle {
    /// A name for outcomes and errors (`"table"`, `"pitcher"`).
    pub name: String,
    /// The shape's frame in the robot base frame.
    pub isometry: Isometry3<f64>,
    /// The shape in its own frame (convex, or a parry compound of convex parts).
    pub shape: SharedShape,
}

impl std::fmt::Debug for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Obstacle")
            .field("name", &self.name)
            .field("isometry", &self.isometry)
            .field("shape", &self.shape.shape_type())
            .finish()
    }
}

/// The obstacles of one simulated world, built once and shared by every execution in it.
///
/// Compound obstacles (the pitcher's body and handle pieces) are split into their convex parts,
/// each with its own world bounding box, so that every query meets one convex part at a time
/// and distant parts are culled by their boxes.
#[derive(Debug, Clone)]
pub struct Environment {
    obstacles: Vec<Obstacle>,
    /// The convex (or otherwise non-compound) parts, named after their obstacle.
    parts: Vec<Obstacle>,
    aabbs: Vec<Aabb>,
}

impl Environment {
    /// An environment of `obstacles`.
    ///
    /// # Errors
    /// `InvalidConfig` naming the obstacle if its pose is not finite or its name is empty.
    pub fn new(obstacles: Vec<Obstacle>) -> Result<Environment> {
        for (k, o) in obstacles.iter().enumerate() {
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
        for o in &obstacles {
            match o.shape.as_compound() {
                Some(c) => parts.extend(c.shapes().iter().map(|(iso, shape)| Obstacle {
                    name: o.name.clone(),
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
            obstacles,
            parts,
            aabbs,
        })
    }

    /// The scene's table and object (at the scene's true pose), in that order.
    ///
    /// # Errors
    /// As [`Environment::new`] (a scene's bodies are always valid).
    pub fn from_scene(scene: &Scene) -> Result<Environment> {
        Environment::from_bodies(&scene.bodies())
    }

    /// The scene's table with the object placed at `w` instead of its true pose (a belief
    /// state, or the object frame at the origin for relative tables).
    ///
    /// # Errors
    /// `InvalidConfig` if `w` is not finite.
    pub fn from_scene_at(scene: &Scene, w: &Pose2) -> Result<Environment> {
        Environment::from_bodies(&scene.bodies_at(w))
    }

    /// Obstacles made from placed world bodies.
    ///
    /// # Errors
    /// As [`Environment::new`].
    pub fn from_bodies(bodies: &[WorldBody]) -> Result<Environment> {
        Environment::new(
            bodies
                .iter()
                .map(|b| Obstacle {
                    name: b.name.clone(),
                    isometry: b.isometry,
                    shape: b.shape.clone(),
                })
                .collect(),
        )
    }

    /// The obstacles, in the order given.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The non-compound parts every query runs against, named after their obstacles.
    pub(crate) fn parts(&self) -> &[Obstacle] {
        &self.parts
    }

    /// A lower bound on the distance from a sphere to part `k` (0 if they may touch).
    pub(crate) fn sphere_lower_bound(&self, k: usize, center: &Point3<f64>, radius: f64) -> f64 {
        (self.aabbs[k].distance_to_local_point(center, true) - radius).max(0.0)
    }

    /// Whether a box may touch part `k`.
    pub(crate) fn aabb_may_touch(&self, k: usize, aabb: &Aabb) -> bool {
        self.aabbs[k].intersects(aabb)
    }
}
