//! Closing one finger until its first contact, by conservative advancement.
//!
//! A closing finger is not one rigid motion: the proximal link turns about the proximal axis
//! and the coupled distal link turns about its own axis at the coupling ratio as well. But a
//! bound on how fast any point of a finger body moves per radian of proximal angle is easy:
//! `rho = r_p` for a proximal-link body and `rho = |o_d - o_p| + r_d + m r_d` for a distal one,
//! where `r_p` (`r_d`) bounds the distance of the body's points from the proximal (distal)
//! axis, `o_p`, `o_d` are points on the axes and `m` is the coupling multiplier. From an angle
//! where the finger's clearance is `d`, advancing by `d / rho` cannot pass through anything,
//! so the finger advances in such steps until its clearance is below
//! [`CONTACT_DISTANCE`] (the contact) or it reaches its limit (free).

use super::environment::Environment;
use crate::error::Result;
use crate::robot::{Body, Finger, FingerLinkPoses, Robot};
use nalgebra::{Isometry3, Vector3};
use parry3d_f64::bounding_volume::BoundingSphere;
use parry3d_f64::shape::Shape;

/// A finger has touched when its clearance is below this, metres.
pub const CONTACT_DISTANCE: f64 = 1e-6;
/// Pairs whose distance bound is below this (metres) always get an exact distance, so that
/// every body within [`CONTACT_DISTANCE`] is found.
const NEAR: f64 = 1e-3;
/// Cap on advancement steps per finger (a grazing approach converges slowly); a finger still
/// short of contact after it stops at the angle reached, which is conservative (never inside).
const MAX_STEPS: usize = 2000;

/// A body of a finger with its speed bound.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FingerBody {
    pub body: usize,
    pub distal: bool,
    /// Bounding sphere in the body frame.
    pub sphere: BoundingSphere,
    /// Upper bound on any point's speed per radian of proximal angle, metres per radian.
    pub rho: f64,
}

/// Precomputes `finger`'s bodies and their speed bounds, given the bounding sphere of every
/// robot body.
pub(crate) fn finger_bodies(
    robot: &Robot,
    finger: Finger,
    spheres: &[BoundingSphere],
) -> Vec<FingerBody> {
    let links = robot.finger_link_poses(finger, 0.0, 0.0);
    let gap = (links.distal.translation.vector - links.proximal.translation.vector).norm();
    let m = robot.hand().coupling(finger).0.abs();
    let distal_link = robot.hand().distal_link(finger);
    robot
        .finger_bodies(finger)
        .iter()
        .map(|&b| {
            let body = &robot.bodies()[b];
            let sphere = spheres[b];
            let distal = body.link == distal_link;
            // distance bound of the body's points from its link's origin (on its axis).
            let r = (body.local * sphere.center).coords.norm() + sphere.radius;
            let rho = if distal { gap + r + m * r } else { r };
            FingerBody {
                body: b,
                distal,
                sphere,
                rho,
            }
        })
        .collect()
}

/// A finger body touching an obstacle at the end of a closing sweep.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FingerTouch {
    /// Index into the finger's [`FingerBody`] list.
    pub finger_body: usize,
    pub obstacle: usize,
}

/// The interval a placed shape covers along the unit `axis`.
fn extent(shape: &dyn Shape, pose: &Isometry3<f64>, axis: &Vector3<f64>) -> (f64, f64) {
    match shape.as_support_map() {
        Some(s) => (
            s.support_point(pose, &-axis).coords.dot(axis),
            s.support_point(pose, axis).coords.dot(axis),
        ),
        None => {
            let aabb = shape.compute_aabb(pose);
            let (c, h) = (aabb.center().coords, aabb.half_extents());
            let reach = h.x * axis.x.abs() + h.y * axis.y.abs() + h.z * axis.z.abs();
            (c.dot(axis) - reach, c.dot(axis) + reach)
        }
    }
}

/// Pose in the tool frame of finger body `fb` for link poses `links`.
pub(crate) fn body_in_tool(
    bodies: &[Body],
    fb: &FingerBody,
    links: &FingerLinkPoses,
) -> Isometry3<f64> {
    let link = if fb.distal {
        links.distal
    } else {
        links.proximal
    };
    link * bodies[fb.body].local
}

/// Sweeps `finger` from proximal angle `from` to `to` at the tool pose `tool`.
///
/// # Returns
/// `None` if it reaches `to` free; else the contact angle and every finger body within
/// [`CONTACT_DISTANCE`] of an obstacle there (the closest first).
///
/// # Errors
/// `InvalidConfig` if parry cannot compute a distance for a pair of shapes.
pub(crate) fn sweep_finger(
    robot: &Robot,
    fingers: &[FingerBody],
    env: &Environment,
    tool: &Isometry3<f64>,
    finger: Finger,
    spread: f64,
    (from, to): (f64, f64),
) -> Result<Option<(f64, Vec<FingerTouch>)>> {
    let bodies = robot.bodies();
    let mut a = from;
    let mut clear = vec![(f64::INFINITY, 0usize); fingers.len()];
    // Every point of a closing finger moves in a plane normal to the flexion axis (the
    // proximal and distal axes are parallel), so its coordinate along the axis never changes:
    // a part whose extent along the axis misses a body's can never touch it.
    let start = robot.finger_link_poses(finger, spread, a);
    let axis = tool.rotation * (start.proximal.rotation * Vector3::y());
    let reachable: Vec<Vec<usize>> = fingers
        .iter()
        .map(|fb| {
            let body = &bodies[fb.body];
            let (lo, hi) = extent(
                body.shape.as_ref(),
                &(tool * body_in_tool(bodies, fb, &start)),
                &axis,
            );
            (0..env.parts().len())
                .filter(|&j| {
                    let o = &env.parts()[j];
                    let (plo, phi) = extent(o.shape.as_ref(), &o.isometry, &axis);
                    plo <= hi && lo <= phi
                })
                .collect()
        })
        .collect();
    // (lower bound / rho, finger body, obstacle) of every pair, reused across steps.
    let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(fingers.len() * env.parts().len());
    for _ in 0..MAX_STEPS {
        let links = robot.finger_link_poses(finger, spread, a);
        let poses: Vec<Isometry3<f64>> = fingers
            .iter()
            .map(|fb| tool * body_in_tool(bodies, fb, &links))
            .collect();
        pairs.clear();
        for (k, fb) in fingers.iter().enumerate() {
            let center = poses[k] * fb.sphere.center;
            clear[k] = (f64::INFINITY, 0);
            for &j in &reachable[k] {
                let lb = env.sphere_lower_bound(j, &center, fb.sphere.radius);
                if lb < clear[k].0 {
                    clear[k] = (lb, j);
                }
                pairs.push((lb / fb.rho, k, j));
            }
        }
        // Exact distances nearest-first by their bound; a pair whose lower bound already
        // allows a longer step than the best so far cannot shorten the step, and (beyond a
        // millimetre) cannot be touching either, so it keeps its bound.
        pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut step = f64::INFINITY;
        let mut exact = vec![false; fingers.len()];
        for &(bound, k, j) in &pairs {
            let fb = &fingers[k];
            if bound >= step && bound * fb.rho > NEAR {
                continue;
            }
            let d = env.part_distance(j, &bodies[fb.body], &poses[k])?;
            if !exact[k] || d < clear[k].0 {
                clear[k] = (d, j);
                exact[k] = true;
            }
            step = step.min(d / fb.rho);
        }
        for (k, fb) in fingers.iter().enumerate() {
            if !exact[k] {
                step = step.min(clear[k].0 / fb.rho);
            }
        }
        let mut touching: Vec<FingerTouch> = (0..fingers.len())
            .filter(|&k| clear[k].0 <= CONTACT_DISTANCE)
            .map(|k| FingerTouch {
                finger_body: k,
                obstacle: clear[k].1,
            })
            .collect();
        if !touching.is_empty() {
            touching.sort_by(|x, y| clear[x.finger_body].0.total_cmp(&clear[y.finger_body].0));
            return Ok(Some((a, touching)));
        }
        if a >= to {
            return Ok(None);
        }
        a = (a + step).min(to);
    }
    let nearest = (0..fingers.len())
        .min_by(|&x, &y| clear[x].0.total_cmp(&clear[y].0))
        .unwrap_or(0);
    Ok(Some((
        a,
        vec![FingerTouch {
            finger_body: nearest,
            obstacle: clear[nearest].1,
        }],
    )))
}
