//! Steps (1) and (2) of Section 3.7: pairs of nearly parallel faces the hand can span, and
//! evenly spaced grasp points on them.

use crate::world::{Face, Object};
use crate::{Error, Result};
use nalgebra::{Isometry3, Point2, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

/// Samples per side of the grid that measures the overlap of two projected faces: the overlap
/// area is then exact to about 2 % for any face shape, and a pair costs 10 000 point tests.
const OVERLAP_SAMPLES: usize = 100;

/// More grasp points than this on one pair means the spacing was given in the wrong unit.
const MAX_POINTS_PER_PAIR: usize = 10_000;

/// How far (metres) a face may reach above the object's bottom and still count as the face it
/// stands on, which no finger can reach.
const SUPPORT_TOLERANCE: f64 = 1e-6;

/// Two faces a grasp can squeeze between F3 (on `first`) and F1/F2 (on `second`).
#[derive(Debug, Clone, PartialEq)]
pub struct FacePair {
    /// Index into [`Object::faces`] of the face F3 presses on.
    pub first: usize,
    /// Index into [`Object::faces`] of the face F1 and F2 press on.
    pub second: usize,
    /// Unit direction from `first` towards `second` (the closing direction of F3), in the object
    /// frame; the bisector of the two inward normals.
    pub axis: Unit<Vector3<f64>>,
    /// The angle by which the outward normals miss being exactly opposite, radians.
    pub angle: f64,
    /// Mean distance between the faces along `axis` over their overlap, metres.
    pub separation: f64,
    /// Area of the overlap of the two faces projected along `axis`, square metres.
    pub overlap_area: f64,
    /// The pair's frame in the object frame: z along `axis`, x the direction across the faces
    /// closest to the object's up, origin at the centre of the overlap, halfway between the faces.
    pub frame: Isometry3<f64>,
    /// The outward normals and plane offsets (`n . p = offset`) of `first` and `second`.
    pub planes: [(Unit<Vector3<f64>>, f64); 2],
    /// The boundary loops of `first` and `second` projected onto the x-y plane of `frame`.
    pub outlines: [Vec<Vec<Point2<f64>>>; 2],
}

/// A target grasp point on a [`FacePair`]: where the fingertips should touch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GraspPoint {
    /// Position in the pair's grid, counted from the overlap's centre in units of the spacing:
    /// `(along frame x, along frame y)`.
    pub cell: (i32, i32),
    /// The grasp centre, halfway between the faces, in the object frame.
    pub centre: Point3<f64>,
    /// Where F3 touches `first`, in the object frame.
    pub on_first: Point3<f64>,
    /// Where F1/F2 touch `second`, in the object frame.
    pub on_second: Point3<f64>,
    /// Distance between the two touch points, metres.
    pub separation: f64,
}

/// Step (1): the pairs of faces of `object` whose outward normals are opposite within
/// `max_angle`, whose mean distance is at most `max_opening`, and whose projections along the
/// pair's axis overlap (so fingers on the two faces can oppose each other), largest overlap first.
///
/// The face the object stands on is left out: no finger gets under it. Pairs whose faces look at
/// each other from outside (a slot, a handle's gap) are left out too: fingers squeeze, they do not
/// spread.
///
/// # Errors
/// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming `max_opening` or
/// `max_angle` when it is not finite and positive (`max_angle` below pi/2);
/// [`ErrorKind::NoCandidate`](crate::ErrorKind::NoCandidate) naming the object and the limit that
/// ruled its faces out when there is no such pair.
///
/// # Performance
/// Quadratic in the number of faces; each anti-parallel pair costs a fixed 10 000 point tests.
pub fn face_pairs(object: &Object, max_opening: f64, max_angle: f64) -> Result<Vec<FacePair>> {
    if !(max_opening.is_finite() && max_opening > 0.0) {
        return Err(Error::invalid_config(
            "max_opening",
            format!("must be a positive number of metres, got {max_opening}"),
        ));
    }
    if !(max_angle.is_finite() && max_angle > 0.0 && max_angle < std::f64::consts::FRAC_PI_2) {
        return Err(Error::invalid_config(
            "max_angle",
            format!("must be in (0, pi/2) radians, got {max_angle}"),
        ));
    }
    let faces = object.faces();
    let usable: Vec<bool> = faces.iter().map(|f| !is_support(f, max_angle)).collect();
    let mut pairs = Vec::new();
    let mut antiparallel = 0usize;
    let mut nearest: Option<f64> = None;
    for i in 0..faces.len() {
        for j in i + 1..faces.len() {
            if !(usable[i] && usable[j]) {
                continue;
            }
            let Some(pair) = pair_of(faces, i, j, max_angle) else {
                continue;
            };
            antiparallel += 1;
            nearest = Some(nearest.map_or(pair.separation, |n: f64| n.min(pair.separation)));
            if pair.separation <= max_opening {
                pairs.push(pair);
            }
        }
    }
    if pairs.is_empty() {
        let reason = match nearest {
            Some(d) => format!(
                "{antiparallel} pair(s) of overlapping faces are opposite within max_angle = \
                 {max_angle} rad, but the closest is {d:.4} m apart, more than the hand's \
                 max_opening = {max_opening:.4} m"
            ),
            None => format!(
                "no two overlapping faces (the one it stands on excluded) have outward normals \
                 opposite within max_angle = {max_angle} rad"
            ),
        };
        return Err(Error::no_candidate(object.name(), reason));
    }
    pairs.sort_by(|a, b| {
        b.overlap_area
            .total_cmp(&a.overlap_area)
            .then(a.separation.total_cmp(&b.separation))
            .then((a.first, a.second).cmp(&(b.first, b.second)))
    });
    Ok(pairs)
}

/// Step (2): grasp points on `pair` on a square grid of `spacing`, centred on the overlap, each at
/// least `margin` inside both faces' outlines (half a finger's width keeps the pad on the face).
///
/// # Errors
/// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) naming `spacing` (not positive
/// and finite, or so small that a pair would get more than 10 000 points) or `margin` (negative
/// or not finite). An empty result is not an error: the overlap may be narrower than the margins.
pub fn grasp_points(pair: &FacePair, spacing: f64, margin: f64) -> Result<Vec<GraspPoint>> {
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(Error::invalid_config(
            "spacing",
            format!("must be a positive number of metres, got {spacing}"),
        ));
    }
    if !(margin.is_finite() && margin >= 0.0) {
        return Err(Error::invalid_config(
            "edge_margin",
            format!("must be a non-negative number of metres, got {margin}"),
        ));
    }
    let (lo, hi) = common_bounds(&pair.outlines);
    let reach = (lo.x.abs().max(hi.x.abs()), lo.y.abs().max(hi.y.abs()));
    let (nx, ny) = (
        (reach.0 / spacing).floor() as i64,
        (reach.1 / spacing).floor() as i64,
    );
    if ((2 * nx + 1) * (2 * ny + 1)) as usize > MAX_POINTS_PER_PAIR {
        return Err(Error::invalid_config(
            "spacing",
            format!(
                "{spacing} m would put more than {MAX_POINTS_PER_PAIR} points on faces {} and {}: \
                 spacing is metres (REP 103); was it given in millimetres?",
                pair.first, pair.second
            ),
        ));
    }
    let mut points = Vec::new();
    for i in -nx..=nx {
        for j in -ny..=ny {
            let p = Point2::new(i as f64 * spacing, j as f64 * spacing);
            let inside = pair
                .outlines
                .iter()
                .all(|loops| contains(loops, &p) && boundary_distance(loops, &p) >= margin);
            if inside {
                points.push(point_at(pair, &p, (i as i32, j as i32)));
            }
        }
    }
    Ok(points)
}

/// Whether `face` is the one the object stands on: facing down and lying in the bottom plane.
fn is_support(face: &Face, max_angle: f64) -> bool {
    face.normal.z < -max_angle.cos()
        && face
            .boundary
            .iter()
            .flatten()
            .all(|p| p.z.abs() <= SUPPORT_TOLERANCE)
}

/// Faces `i` and `j` as a pair, if their normals are opposite within `max_angle`, they face away
/// from each other, and their projections overlap.
fn pair_of(faces: &[Face], i: usize, j: usize, max_angle: f64) -> Option<FacePair> {
    let (a, b) = (&faces[i], &faces[j]);
    let cos = a.normal.dot(&b.normal);
    if cos > -max_angle.cos() {
        return None;
    }
    let axis = Unit::try_new(b.normal.into_inner() - a.normal.into_inner(), 1e-12)?;
    if axis.dot(&(b.centroid - a.centroid)) <= 0.0 {
        return None;
    }
    let up = Vector3::z();
    let across = Unit::try_new(up - axis.into_inner() * axis.dot(&up), 1e-6)
        .unwrap_or_else(|| Unit::new_normalize(axis.cross(&Vector3::x()).cross(&axis)));
    let side = axis.cross(&across);
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_basis_unchecked(&[
        across.into_inner(),
        side,
        axis.into_inner(),
    ]));
    let mid = Point3::from((a.centroid.coords + b.centroid.coords) / 2.0);
    let planes = [(a.normal, a.offset), (b.normal, b.offset)];
    let provisional = Isometry3::from_parts(Translation3::from(mid.coords), rotation);
    let outlines = [a, b].map(|f| project(f, &provisional));

    // The overlap, by sampling: the faces may be any simple polygons with holes.
    let (lo, hi) = common_bounds(&outlines);
    if lo.x >= hi.x || lo.y >= hi.y {
        return None;
    }
    let step = (hi - lo) / OVERLAP_SAMPLES as f64;
    let (mut count, mut sum) = (0usize, nalgebra::Vector2::zeros());
    for ix in 0..OVERLAP_SAMPLES {
        for iy in 0..OVERLAP_SAMPLES {
            let p =
                lo + nalgebra::Vector2::new((ix as f64 + 0.5) * step.x, (iy as f64 + 0.5) * step.y);
            if outlines.iter().all(|l| contains(l, &p)) {
                count += 1;
                sum += p.coords;
            }
        }
    }
    if count == 0 {
        return None;
    }
    let centre2 = Point2::from(sum / count as f64);
    // The distance between two planes is affine across them: its mean over the overlap is its
    // value at the overlap's centroid.
    let (t_first, t_second, width) = crossing(&planes, &provisional, &centre2);
    let centre = provisional * Point3::new(centre2.x, centre2.y, (t_first + t_second) / 2.0);
    let frame = Isometry3::from_parts(Translation3::from(centre.coords), rotation);
    let outlines = [a, b].map(|f| project(f, &frame));
    Some(FacePair {
        first: i,
        second: j,
        axis,
        angle: (-cos).clamp(-1.0, 1.0).acos(),
        separation: width,
        overlap_area: count as f64 * step.x * step.y,
        frame,
        planes,
        outlines,
    })
}

/// The face's boundary loops in the x-y plane of `frame`.
fn project(face: &Face, frame: &Isometry3<f64>) -> Vec<Vec<Point2<f64>>> {
    let inv = frame.inverse();
    face.boundary
        .iter()
        .map(|l| {
            l.iter()
                .map(|p| {
                    let q = inv * p;
                    Point2::new(q.x, q.y)
                })
                .collect()
        })
        .collect()
}

/// Where the line through `p` (frame x-y) along the frame's z crosses the two planes:
/// `(t_first, t_second, t_second - t_first)`.
fn crossing(
    planes: &[(Unit<Vector3<f64>>, f64); 2],
    frame: &Isometry3<f64>,
    p: &Point2<f64>,
) -> (f64, f64, f64) {
    let origin = frame * Point3::new(p.x, p.y, 0.0);
    let dir = frame.rotation * Vector3::z();
    let t = |(n, o): &(Unit<Vector3<f64>>, f64)| (o - n.dot(&origin.coords)) / n.dot(&dir);
    let (a, b) = (t(&planes[0]), t(&planes[1]));
    (a, b, b - a)
}

/// The grasp point at grid position `p` of `pair`.
fn point_at(pair: &FacePair, p: &Point2<f64>, cell: (i32, i32)) -> GraspPoint {
    let (a, b, width) = crossing(&pair.planes, &pair.frame, p);
    let at = |t: f64| pair.frame * Point3::new(p.x, p.y, t);
    GraspPoint {
        cell,
        centre: at((a + b) / 2.0),
        on_first: at(a),
        on_second: at(b),
        separation: width,
    }
}

/// The intersection of the bounding boxes of the two faces' outer loops.
fn common_bounds(outlines: &[Vec<Vec<Point2<f64>>>; 2]) -> (Point2<f64>, Point2<f64>) {
    let mut lo = Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut hi = Point2::new(f64::INFINITY, f64::INFINITY);
    for loops in outlines {
        let mut l = Point2::new(f64::INFINITY, f64::INFINITY);
        let mut h = Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        for p in loops.iter().flatten() {
            l = l.inf(p);
            h = h.sup(p);
        }
        lo = lo.sup(&l);
        hi = hi.inf(&h);
    }
    (lo, hi)
}

/// Even-odd point-in-polygon over every loop, so holes count as outside.
fn contains(loops: &[Vec<Point2<f64>>], p: &Point2<f64>) -> bool {
    let mut inside = false;
    for l in loops {
        for k in 0..l.len() {
            let (a, b) = (l[k], l[(k + 1) % l.len()]);
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                inside = !inside;
            }
        }
    }
    inside
}

/// Distance from `p` to the nearest edge of any loop.
fn boundary_distance(loops: &[Vec<Point2<f64>>], p: &Point2<f64>) -> f64 {
    let mut best = f64::INFINITY;
    for l in loops {
        for k in 0..l.len() {
            let (a, b) = (l[k], l[(k + 1) % l.len()]);
            let ab = b - a;
            let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            best = best.min((a + ab * t - p).norm());
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(s: f64) -> Vec<Vec<Point2<f64>>> {
        vec![vec![
            Point2::new(-s, -s),
            Point2::new(s, -s),
            Point2::new(s, s),
            Point2::new(-s, s),
        ]]
    }

    #[test]
    fn holes_are_outside() {
        let mut loops = square(1.0);
        loops.extend(square(0.5).into_iter().map(|mut l| {
            l.reverse();
            l
        }));
        assert!(contains(&loops, &Point2::new(0.75, 0.0)));
        assert!(!contains(&loops, &Point2::new(0.0, 0.0)));
        assert!(!contains(&loops, &Point2::new(1.5, 0.0)));
        assert!((boundary_distance(&loops, &Point2::new(0.75, 0.0)) - 0.25).abs() < 1e-12);
    }
}
