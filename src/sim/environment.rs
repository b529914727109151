//! The true world as the simulator sees it: fixed collision bodies with precomputed bounds.

use crate::error::{Error, Result};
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

/// The obstacles of one simulated world, each with its world bounding box, built once and
/// shared by every execution in it.
#[derive(Debug, Clone)]
pub struct Environment {
    obstacles: Vec<Obstacle>,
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
        let aabbs = obstacles
            .iter()
            .map(|o| o.shape.compute_aabb(&o.isometry))
            .collect();
        Ok(Environment { obstacles, aabbs })
    }

    /// The obstacles, in the order given.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// A lower bound on the distance from a sphere to obstacle `k` (0 if they may touch).
    pub(crate) fn sphere_lower_bound(&self, k: usize, center: &Point3<f64>, radius: f64) -> f64 {
        (self.aabbs[k].distance_to_local_point(center, true) - radius).max(0.0)
    }

    /// Whether a box may touch obstacle `k`.
    pub(crate) fn aabb_may_touch(&self, k: usize, aabb: &Aabb) -> bool {
        self.aabbs[k].intersects(aabb)
    }
}
