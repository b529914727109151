//! Closed triangle meshes: validation, volume and planar faces.
//!
//! Every object the robot may touch is a [`Mesh`] in its own frame. A mesh is accepted only if it
//! bounds a solid: non-empty, finite, every edge shared by exactly two triangles that traverse it
//! in opposite directions, and a positive enclosed volume (triangles counter-clockwise seen from
//! outside, so normals point out). The planar [`Face`]s, coplanar neighbouring triangles merged,
//! are what grasp planning later pairs up.

use crate::error::{Error, Result};
use nalgebra::{Point3, Unit, Vector3};
use std::collections::HashMap;

/// Relative tolerance (of the mesh's size) below which two planes count as one.
const COPLANAR_TOLERANCE: f64 = 1e-9;

/// A validated closed triangle mesh, in metres.
///
/// Built only through [`Mesh::new`], so every `Mesh` is watertight, consistently oriented
/// with outward normals, and finite.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    vertices: Vec<Point3<f64>>,
    triangles: Vec<[u32; 3]>,
}

/// A planar facet of a [`Mesh`]: the connected, coplanar triangles sharing one outward normal.
#[derive(Debug, Clone, PartialEq)]
pub struct Face {
    /// Outward unit normal.
    pub normal: Unit<Vector3<f64>>,
    /// Plane offset: the face's points `p` satisfy `normal . p = offset`, metres.
    pub offset: f64,
    /// Area, square metres.
    pub area: f64,
    /// Area-weighted centroid, in the mesh's frame.
    pub centroid: Point3<f64>,
    /// Indices into [`Mesh::triangles`] of the triangles making up the face.
    pub triangles: Vec<usize>,
    /// Boundary loops with collinear points dropped: the outer loop first, counter-clockwise
    /// seen from outside (along `-normal`), then any holes, clockwise.
    pub boundary: Vec<Vec<Point3<f64>>>,
}

impl Mesh {
    /// Validates and wraps a triangle list.
    ///
    /// # Arguments
    /// - `vertices`: points in metres.
    /// - `triangles`: vertex indices, counter-clockwise seen from outside.
    /// - `source`: what the mesh came from (a file name, `"box"`), used in error messages.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidMesh`](crate::ErrorKind::InvalidMesh), naming `source` and the first
    /// defect found: no triangles; a non-finite vertex; an index out of range; a degenerate
    /// triangle; an edge used twice in one direction (a flipped triangle) or by more than two
    /// triangles; an edge used once (a hole); a non-positive enclosed volume (inside out).
    ///
    /// # Performance
    /// O(n) in the number of triangles, one hash map of edges.
    pub fn new(vertices: Vec<Point3<f64>>, triangles: Vec<[u32; 3]>, source: &str) -> Result<Mesh> {
        if triangles.is_empty() || vertices.is_empty() {
            return Err(Error::invalid_mesh(
                source,
                format!(
                    "empty: {} vertices, {} triangles",
                    vertices.len(),
                    triangles.len()
                ),
            ));
        }
        if let Some((i, v)) = vertices
            .iter()
            .enumerate()
            .find(|(_, v)| !v.coords.iter().all(|c| c.is_finite()))
        {
            return Err(Error::invalid_mesh(
                source,
                format!("vertex {i} is not finite: ({}, {}, {})", v.x, v.y, v.z),
            ));
        }
        let scale = extent(&vertices);
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(&i) = tri.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(Error::invalid_mesh(
                    source,
                    format!(
                        "triangle {t} uses vertex {i}, but there are only {} vertices",
                        vertices.len()
                    ),
                ));
            }
            let [a, b, c] = tri.map(|i| vertices[i as usize]);
            // Area relative to the mesh's size, so millimetre and metre meshes are judged alike.
            if (b - a).cross(&(c - a)).norm() <= COPLANAR_TOLERANCE * scale * scale {
                return Err(Error::invalid_mesh(
                    source,
                    format!("triangle {t} {tri:?} is degenerate (zero area)"),
                ));
            }
        }
        check_closed(&triangles, source)?;
        let mesh = Mesh {
            vertices,
            triangles,
        };
        let volume = mesh.volume();
        if volume <= 0.0 {
            return Err(Error::invalid_mesh(
                source,
                format!(
                    "enclosed volume is {volume:e} m^3: the triangles wind clockwise seen from \
                     outside (normals point inward)"
                ),
            ));
        }
        Ok(mesh)
    }

    /// The vertices, metres.
    pub fn vertices(&self) -> &[Point3<f64>] {
        &self.vertices
    }

    /// The triangles, as vertex indices counter-clockwise seen from outside.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The corners of triangle `t`.
    ///
    /// # Panics
    /// If `t >= self.triangles().len()`, like slice indexing.
    pub fn triangle(&self, t: usize) -> [Point3<f64>; 3] {
        self.triangles[t].map(|i| self.vertices[i as usize])
    }

    /// The enclosed volume, cubic metres (positive for every valid mesh).
    pub fn volume(&self) -> f64 {
        // Sum of signed tetrahedra against the origin: exact for any closed mesh.
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize].coords);
                a.dot(&b.cross(&c))
            })
            .sum::<f64>()
            / 6.0
    }

    /// The total surface area, square metres.
    pub fn area(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| triangle_area_vector(&self.triangle(t)).norm())
            .sum()
    }

    /// The axis-aligned bounds `(min, max)` of the vertices.
    pub fn bounds(&self) -> (Point3<f64>, Point3<f64>) {
        let mut lo = self.vertices[0];
        let mut hi = self.vertices[0];
        for v in &self.vertices {
            lo = lo.inf(v);
            hi = hi.sup(v);
        }
        (lo, hi)
    }

    /// The outward unit normal of triangle `t`.
    ///
    /// # Panics
    /// If `t >= self.triangles().len()`, like slice indexing.
    pub fn triangle_normal(&self, t: usize) -> Unit<Vector3<f64>> {
        // Never degenerate: `new` rejects zero-area triangles.
        Unit::new_normalize(triangle_area_vector(&self.triangle(t)))
    }

    /// The planar faces: connected coplanar triangles merged, largest area first.
    ///
    /// # Performance
    /// O(n) in the number of triangles (a union-find over shared edges).
    pub fn faces(&self) -> Vec<Face> {
        let n = self.triangles.len();
        let normals: Vec<_> = (0..n).map(|t| self.triangle_normal(t)).collect();
        let offsets: Vec<f64> = (0..n)
            .map(|t| normals[t].dot(&self.vertices[self.triangles[t][0] as usize].coords))
            .collect();
        let tolerance = COPLANAR_TOLERANCE.sqrt() * extent(&self.vertices);
        let mut parent: Vec<usize> = (0..n).collect();
        for (t, u) in self.neighbour_pairs() {
            if normals[t].dot(&normals[u]) > 1.0 - COPLANAR_TOLERANCE.sqrt()
                && (offsets[t] - offsets[u]).abs() <= tolerance
            {
                let (rt, ru) = (find(&mut parent, t), find(&mut parent, u));
                parent[rt.max(ru)] = rt.min(ru);
            }
        }
        let mut groups: HashMap<usize, Vec<usize>> = HashMap::new();
        for t in 0..n {
            let root = find(&mut parent, t);
            groups.entry(root).or_default().push(t);
        }
        let mut faces: Vec<Face> = groups
            .into_values()
            .map(|triangles| self.face_of(triangles))
            .collect();
        faces.sort_by(|a, b| {
            b.area
                .total_cmp(&a.area)
                .then(a.triangles[0].cmp(&b.triangles[0]))
        });
        faces
    }

    /// The mesh as a parry triangle mesh (for distance queries or drawing).
    ///
    /// # Errors
    /// [`ErrorKind::InvalidMesh`](crate::ErrorKind::InvalidMesh) if parry rejects it, which a
    /// validated mesh should never cause.
    pub fn to_trimesh(&self) -> Result<parry3d_f64::shape::TriMesh> {
        parry3d_f64::shape::TriMesh::new(self.vertices.clone(), self.triangles.clone())
            .map_err(|e| Error::invalid_mesh("mesh", format!("parry rejected it: {e:?}")))
    }

    /// Pairs of triangles sharing an edge, each pair once.
    fn neighbour_pairs(&self) -> Vec<(usize, usize)> {
        let mut by_edge: HashMap<(u32, u32), usize> = HashMap::new();
        for (t, tri) in self.triangles.iter().enumerate() {
            for k in 0..3 {
                by_edge.insert((tri[k], tri[(k + 1) % 3]), t);
            }
        }
        by_edge
            .iter()
            .filter(|((a, b), _)| a < b)
            .filter_map(|((a, b), &t)| by_edge.get(&(*b, *a)).map(|&u| (t, u)))
            .collect()
    }

    fn face_of(&self, triangles: Vec<usize>) -> Face {
        let mut area_vector = Vector3::zeros();
        let mut weighted = Vector3::zeros();
        let mut area = 0.0;
        for &t in &triangles {
            let corners = self.triangle(t);
            let av = triangle_area_vector(&corners);
            let a = av.norm();
            area_vector += av;
            area += a;
            weighted += a * (corners[0].coords + corners[1].coords + corners[2].coords) / 3.0;
        }
        let normal = Unit::new_normalize(area_vector);
        let centroid = Point3::from(weighted / area);
        let offset = normal.dot(&centroid.coords);
        let boundary = self.boundary_loops(&triangles, &normal);
        Face {
            normal,
            offset,
            area,
            centroid,
            triangles,
            boundary,
        }
    }

    /// The boundary loops of a set of triangles, outer (largest) first.
    fn boundary_loops(&self, triangles: &[usize], normal: &Vector3<f64>) -> Vec<Vec<Point3<f64>>> {
        let mut directed: HashMap<(u32, u32), ()> = HashMap::new();
        for &t in triangles {
            let tri = self.triangles[t];
            for k in 0..3 {
                directed.insert((tri[k], tri[(k + 1) % 3]), ());
            }
        }
        let mut next: HashMap<u32, Vec<u32>> = HashMap::new();
        for &(a, b) in directed.keys() {
            if !directed.contains_key(&(b, a)) {
                next.entry(a).or_default().push(b);
            }
        }
        let mut starts: Vec<u32> = next.keys().copied().collect();
        starts.sort_unstable();
        let mut loops = Vec::new();
        for start in starts {
            let mut chain = Vec::new();
            let mut at = start;
            while let Some(b) = next.get_mut(&at).and_then(|v| v.pop()) {
                chain.push(self.vertices[at as usize]);
                at = b;
                if at == start {
                    break;
                }
            }
            if chain.len() >= 3 {
                loops.push(drop_collinear(chain, normal));
            }
        }
        loops.sort_by(|a, b| {
            polygon_area(b, normal)
                .abs()
                .total_cmp(&polygon_area(a, normal).abs())
        });
        loops
    }
}

/// Twice the triangle's area along its (unnormalised) normal.
fn triangle_area_vector(c: &[Point3<f64>; 3]) -> Vector3<f64> {
    (c[1] - c[0]).cross(&(c[2] - c[0])) * 0.5
}

/// Signed area of a planar polygon seen along `-normal` (counter-clockwise positive).
fn polygon_area(points: &[Point3<f64>], normal: &Vector3<f64>) -> f64 {
    let n = points.len();
    (0..n)
        .map(|i| points[i].coords.cross(&points[(i + 1) % n].coords))
        .sum::<Vector3<f64>>()
        .dot(normal)
        * 0.5
}

fn drop_collinear(points: Vec<Point3<f64>>, normal: &Vector3<f64>) -> Vec<Point3<f64>> {
    let n = points.len();
    let scale = extent(&points);
    let kept: Vec<Point3<f64>> = (0..n)
        .filter(|&i| {
            let prev = points[(i + n - 1) % n];
            let next = points[(i + 1) % n];
            let turn = (points[i] - prev).cross(&(next - points[i])).dot(normal);
            turn.abs() > COPLANAR_TOLERANCE * scale * scale
        })
        .map(|i| points[i])
        .collect();
    if kept.len() >= 3 { kept } else { points }
}

/// The largest side of the points' bounding box (1 for a single point, so tolerances stay > 0).
fn extent(points: &[Point3<f64>]) -> f64 {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in points {
        lo = lo.inf(&p.coords);
        hi = hi.sup(&p.coords);
    }
    let e = (hi - lo).max();
    if e > 0.0 && e.is_finite() { e } else { 1.0 }
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Checks that every edge is used exactly twice, once in each direction.
fn check_closed(triangles: &[[u32; 3]], source: &str) -> Result<()> {
    let mut edges: HashMap<(u32, u32), usize> = HashMap::with_capacity(triangles.len() * 3);
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let edge = (tri[k], tri[(k + 1) % 3]);
            if let Some(other) = edges.insert(edge, t) {
                return Err(Error::invalid_mesh(
                    source,
                    format!(
                        "triangles {other} and {t} both traverse edge {}->{} in the same \
                         direction: inconsistent orientation (a flipped triangle) or an edge \
                         shared by more than two triangles",
                        edge.0, edge.1
                    ),
                ));
            }
        }
    }
    let mut open: Vec<_> = edges
        .iter()
        .filter(|((a, b), _)| !edges.contains_key(&(*b, *a)))
        .map(|(&(a, b), &t)| (t, a, b))
        .collect();
    if !open.is_empty() {
        open.sort_unstable();
        let (t, a, b) = open[0];
        return Err(Error::invalid_mesh(
            source,
            format!(
                "not watertight: {} edges belong to one triangle only, the first is {a}->{b} of \
                 triangle {t}",
                open.len()
            ),
        ));
    }
    Ok(())
}

/// Merges vertices with bit-identical coordinates, so meshes built from separate pieces close.
///
/// Returns the welded vertices and the triangles re-indexed into them.
pub(crate) fn weld(
    points: &[Point3<f64>],
    triangles: &[[u32; 3]],
) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    let mut vertices = Vec::new();
    let remap: Vec<u32> = points
        .iter()
        .map(|p| {
            // +0.0 and -0.0 are one point.
            let key = [p.x + 0.0, p.y + 0.0, p.z + 0.0].map(f64::to_bits);
            *index.entry(key).or_insert_with(|| {
                vertices.push(*p);
                (vertices.len() - 1) as u32
            })
        })
        .collect();
    let triangles = triangles
        .iter()
        .map(|t| t.map(|i| remap.get(i as usize).copied().unwrap_or(i)))
        .collect();
    (vertices, triangles)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boundary_loops_enclose_the_face_area() {
        // counter-clockwise seen from outside, so the signed area is the face's own.
        let shipped = crate::world::Object::load("box").unwrap();
        assert_eq!(shipped.faces().len(), 6);
        for f in shipped.faces() {
            assert_eq!(f.boundary.len(), 1);
            assert!((polygon_area(&f.boundary[0], &f.normal) - f.area).abs() < 1e-15);
        }
    }

    #[test]
    fn weld_merges_signed_zero() {
        let p = vec![Point3::new(0.0, 0.0, 0.0), Point3::new(-0.0, 0.0, 0.0)];
        let (v, t) = weld(&p, &[[0, 1, 1]]);
        assert_eq!(v.len(), 1);
        assert_eq!(t, vec![[0, 0, 0]]);
    }
}
