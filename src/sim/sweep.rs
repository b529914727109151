//! Exact times of impact of the rigid hand moving along one straight Cartesian segment.
//!
//! Along a segment the tool frame moves from `a` to `b` with constant linear velocity
//! `v = p_b - p_a` and constant angular velocity `w = log(R_b R_a^-1)` (slerp), over the path
//! parameter `t` in [0, 1]. With the fingers held at their preshape every hand body is then one
//! parry [`NonlinearRigidMotion`] (rotation about the moving tool origin), or a pure
//! translation when `w = 0`, and parry's shape casts give its exact first time of impact
//! against each obstacle.

use super::environment::Environment;
use super::exact::Exact;
use crate::error::{Error, Result};
use crate::robot::Body;
use nalgebra::{Isometry3, Point3, Unit, UnitQuaternion, Vector3};
use parry3d_f64::bounding_volume::{Aabb, BoundingSphere, BoundingVolume};
use parry3d_f64::query::{
    NonlinearRigidMotion, QueryDispatcher, ShapeCastHit, ShapeCastOptions, cast_shapes,
};

/// Hits whose contact lies within this distance (metres of the fastest hand point's travel)
/// of the first one happen "at the same time": e.g. a finger's side face touching with its pad
/// and its back together.
pub const TIE_DISTANCE: f64 = 1e-6;

/// Below this rotation (radians) a segment is a pure translation, cast linearly.
const PURE_TRANSLATION: f64 = 1e-12;

/// A hand body placed in the tool frame for one preshape.
#[derive(Debug, Clone, Copy)]
pub(crate) struct HandBody {
    /// Index into `Robot::bodies`.
    pub body: usize,
    /// The body's pose in the tool frame.
    pub local: Isometry3<f64>,
    /// Its bounding sphere in the tool frame.
    pub sphere: BoundingSphere,
}

/// One body-obstacle time of impact.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Hit {
    /// Path parameter of the impact in [0, 1].
    pub t: f64,
    /// Index into the hand-body slice.
    pub hand: usize,
    /// Index into the environment's obstacles.
    pub obstacle: usize,
    /// Contact point in the tool frame.
    pub point: Point3<f64>,
    /// Contact normal in the tool frame, from the hand into the obstacle.
    pub normal: Unit<Vector3<f64>>,
}

/// The tool motion of one segment.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Segment {
    pub a: Isometry3<f64>,
    pub v: Vector3<f64>,
    pub w: Vector3<f64>,
}

impl Segment {
    pub fn new(a: &Isometry3<f64>, b: &Isometry3<f64>) -> Segment {
        Segment {
            a: *a,
            v: b.translation.vector - a.translation.vector,
            w: (b.rotation * a.rotation.inverse()).scaled_axis(),
        }
    }

    /// The tool frame at path parameter `t`.
    pub fn at(&self, t: f64) -> Isometry3<f64> {
        Isometry3::from_parts(
            (self.a.translation.vector + self.v * t).into(),
            UnitQuaternion::from_scaled_axis(self.w * t) * self.a.rotation,
        )
    }

    /// Length of the tool origin's path, metres.
    pub fn length(&self) -> f64 {
        self.v.norm()
    }

    /// Rotation angle of the whole segment, radians.
    pub fn angle(&self) -> f64 {
        self.w.norm()
    }
}

/// The earliest impacts of `hand` (tool-frame bodies) moving along `seg` over `[0, t_max]`.
///
/// Fills `out` with every hit within [`TIE_DISTANCE`] of the earliest, earliest first; leaves it
/// empty if the sweep is free. Contacts present at `t = 0` whose motion separates them are
/// ignored (parry's `stop_at_penetration = false`), so a path can leave a contact it stopped at.
///
/// # Errors
/// `InvalidConfig` if parry cannot cast a body against an obstacle's shape.
pub(crate) fn first_hits(
    bodies: &[Body],
    hand: &[HandBody],
    env: &Environment,
    seg: &Segment,
    t_max: f64,
    out: &mut Vec<Hit>,
) -> Result<()> {
    out.clear();
    let angle = seg.angle();
    let linear = angle < PURE_TRANSLATION;
    let b = seg.at(t_max);
    let reach = hand
        .iter()
        .map(|h| h.sphere.center.coords.norm() + h.sphere.radius)
        .fold(0.0, f64::max);
    let speed = seg.length() + angle * reach;
    if speed == 0.0 {
        return Ok(());
    }
    let tie = TIE_DISTANCE / speed;
    let mut limit = t_max;
    for (k, h) in hand.iter().enumerate() {
        let start = seg.a * h.local;
        let (ca, cb) = (seg.a * h.sphere.center, b * h.sphere.center);
        let bulge = h.sphere.radius + sagitta(h.sphere.center.coords.norm(), angle * t_max);
        let swept = Aabb::new(ca.inf(&cb), ca.sup(&cb)).loosened(bulge);
        let shape = bodies[h.body].shape.as_ref();
        for (j, obstacle) in env.parts().iter().enumerate() {
            if !env.aabb_may_touch(j, &swept) {
                continue;
            }
            let cast = if linear {
                let options = ShapeCastOptions {
                    max_time_of_impact: limit,
                    target_distance: 0.0,
                    stop_at_penetration: false,
                    compute_impact_geometry_on_penetration: true,
                };
                cast_shapes(
                    &start,
                    &seg.v,
                    shape,
                    &obstacle.isometry,
                    &Vector3::zeros(),
                    obstacle.shape.as_ref(),
                    options,
                )
            } else {
                let motion = NonlinearRigidMotion::new(
                    start,
                    h.local.inverse_transform_point(&Point3::origin()),
                    seg.v,
                    seg.w,
                );
                Exact.cast_shapes_nonlinear(
                    &motion,
                    shape,
                    &NonlinearRigidMotion::constant_position(obstacle.isometry),
                    obstacle.shape.as_ref(),
                    0.0,
                    limit,
                    false,
                )
            };
            let hit = cast.map_err(|_| {
                Error::invalid_config(
                    format!(
                        "collision `{}` against obstacle `{}`",
                        bodies[h.body].name, obstacle.name
                    ),
                    "parry cannot compute a time of impact for this pair of shapes",
                )
            })?;
            if let Some(hit) = hit.filter(|hit| hit.time_of_impact <= limit) {
                out.push(to_hit(&hit, k, j, h));
                let first = out.iter().map(|h| h.t).fold(f64::INFINITY, f64::min);
                limit = limit.min(first + tie);
            }
        }
    }
    let first = out.iter().map(|h| h.t).fold(f64::INFINITY, f64::min);
    out.retain(|h| h.t <= first + tie);
    out.sort_by(|x, y| x.t.total_cmp(&y.t));
    Ok(())
}

/// How far a point at distance `r` from the moving tool origin leaves the chord between its
/// end positions while the tool turns by `angle` (the translation part follows the chord
/// exactly): the sagitta `r (1 - cos(angle / 2))` of its arc, or `2 r` beyond half a turn.
fn sagitta(r: f64, angle: f64) -> f64 {
    if angle <= std::f64::consts::PI {
        r * (1.0 - (0.5 * angle).cos())
    } else {
        2.0 * r
    }
}

fn to_hit(hit: &ShapeCastHit, hand: usize, obstacle: usize, h: &HandBody) -> Hit {
    Hit {
        t: hit.time_of_impact,
        hand,
        obstacle,
        point: h.local * hit.witness1,
        normal: h.local.rotation * hit.normal1,
    }
}
