//! Items turned into world-frame triangles with the edge flags the outliner needs.

use super::{Geometry, Item};
use crate::error::{Error, Result};
use crate::world::mesh::weld;
use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::shape::{Cuboid, Shape};
use std::collections::HashMap;

/// Neighbouring faces bent by more than this (cosine of 30 degrees) get a crease line.
const CREASE_COS: f64 = 0.866;

/// A world-frame triangle.
pub(super) struct Triangle {
    pub corners: [Point3<f64>; 3],
    /// Unit outward normal.
    pub normal: Vector3<f64>,
    /// Per edge k (corner k to k + 1): an open edge or a crease, outlined in every view.
    pub outlined: [bool; 3],
    /// Per edge k: the neighbour's unit normal, if there is one.
    pub neighbour: [Option<Vector3<f64>>; 3],
}

impl Triangle {
    pub fn centroid(&self) -> Point3<f64> {
        Point3::from(
            (self.corners[0].coords + self.corners[1].coords + self.corners[2].coords) / 3.0,
        )
    }

    /// Whether edge k separates this (front-facing) triangle from a back-facing neighbour.
    pub fn silhouette(&self, k: usize, toward_viewer: &Vector3<f64>) -> bool {
        self.neighbour[k].is_some_and(|n| n.dot(toward_viewer) <= 1e-9)
    }
}

/// The item's triangles in the world frame.
pub(super) fn world_triangles(item: &Item, segments: u32) -> Result<Vec<Triangle>> {
    let mut pieces = Vec::new();
    match item.geometry {
        Geometry::Shape(shape) => shape_pieces(shape, &item.isometry, segments, &mut pieces)?,
        Geometry::Mesh(mesh) => pieces.push((
            item.isometry,
            mesh.vertices().to_vec(),
            mesh.triangles().to_vec(),
        )),
    }
    let mut out = Vec::new();
    for (iso, vertices, indices) in pieces {
        let (vertices, indices) = weld(&vertices, &indices);
        let world: Vec<Point3<f64>> = vertices.iter().map(|p| iso * p).collect();
        if !world.iter().all(|p| p.iter().all(|c| c.is_finite())) {
            return Err(Error::render(format!(
                "a {} item has non-finite coordinates (check its pose)",
                item.legend()
            )));
        }
        triangles_of(&world, &indices, &mut out);
    }
    Ok(out)
}

type Piece = (Isometry3<f64>, Vec<Point3<f64>>, Vec<[u32; 3]>);

fn shape_pieces(
    shape: &dyn Shape,
    iso: &Isometry3<f64>,
    n: u32,
    out: &mut Vec<Piece>,
) -> Result<()> {
    let (v, t) = if let Some(c) = shape.as_compound() {
        for (local, part) in c.shapes() {
            shape_pieces(part.as_ref(), &(iso * local), n, out)?;
        }
        return Ok(());
    } else if let Some(s) = shape.as_cuboid() {
        s.to_trimesh()
    } else if let Some(s) = shape.as_round_cuboid() {
        // Drawn as the box that bounds it: the rounding is below a pixel at scene scale.
        let h = s.inner_shape.half_extents + Vector3::repeat(s.border_radius);
        Cuboid::new(h).to_trimesh()
    } else if let Some(s) = shape.as_ball() {
        s.to_trimesh(n, n / 2 + 1)
    } else if let Some(s) = shape.as_cylinder() {
        s.to_trimesh(n)
    } else if let Some(s) = shape.as_cone() {
        s.to_trimesh(n)
    } else if let Some(s) = shape.as_capsule() {
        s.to_trimesh(n, n / 2 + 1)
    } else if let Some(s) = shape.as_convex_polyhedron() {
        s.to_trimesh()
    } else if let Some(s) = shape.as_trimesh() {
        (s.vertices().to_vec(), s.indices().to_vec())
    } else {
        return Err(Error::render(format!(
            "cannot draw a {:?} shape (unbounded or not supported)",
            shape.shape_type()
        )));
    };
    out.push((*iso, v, t));
    Ok(())
}

fn triangles_of(vertices: &[Point3<f64>], indices: &[[u32; 3]], out: &mut Vec<Triangle>) {
    let corners = |t: &[u32; 3]| t.map(|i| vertices[i as usize]);
    let normals: Vec<Option<Vector3<f64>>> = indices
        .iter()
        .map(|t| {
            let [a, b, c] = corners(t);
            (b - a).cross(&(c - a)).try_normalize(1e-300)
        })
        .collect();
    let mut by_edge: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (i, t) in indices.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            by_edge.entry((a.min(b), a.max(b))).or_default().push(i);
        }
    }
    for (i, t) in indices.iter().enumerate() {
        let Some(normal) = normals[i] else { continue };
        let mut outlined = [false; 3];
        let mut neighbour = [None; 3];
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let others: Vec<Vector3<f64>> = by_edge[&(a.min(b), a.max(b))]
                .iter()
                .filter(|&&j| j != i)
                .filter_map(|&j| normals[j])
                .collect();
            match others.as_slice() {
                [n] => {
                    neighbour[k] = Some(*n);
                    outlined[k] = n.dot(&normal) < CREASE_COS;
                }
                _ => outlined[k] = true,
            }
        }
        out.push(Triangle {
            corners: corners(t),
            normal,
            outlined,
            neighbour,
        });
    }
}
