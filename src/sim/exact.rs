//! A parry query dispatcher whose distances are exact for every convex pair.
//!
//! parry 0.25's default dispatcher answers cuboid-cuboid distance and closest points with a
//! separating-axis shortcut that projects one support point onto the other box. When the
//! closest features are not that vertex and a face, this *over*-estimates the distance
//! (measured: 0.054 m reported for a finger pad 0.018 m from a bar). The conservative
//! advancement of the closing fingers and the arm's clearance bound both need distances that
//! never exceed the truth, so every convex pair here goes through GJK instead, and compound
//! shapes recurse through this dispatcher so their convex parts do too. Everything else is
//! the default dispatcher's.

use nalgebra::{Isometry3, Vector3};
use parry3d_f64::query::details::{
    self, NonlinearShapeCastMode, cast_shapes_nonlinear_support_map_support_map,
};
use parry3d_f64::query::{
    ClosestPoints, Contact, DefaultQueryDispatcher, NonlinearRigidMotion, QueryDispatcher,
    ShapeCastHit, ShapeCastOptions, Unsupported,
};
use parry3d_f64::shape::{CompositeShape, Shape, SupportMap};

/// Which way [`Exact`] answers a pair of shapes: both convex (GJK), a composite on the first
/// or the second side (recursing through [`Exact`] so that its convex parts do too), or
/// parry's default dispatcher.
enum Route<'a> {
    Convex(&'a dyn SupportMap, &'a dyn SupportMap),
    FirstComposite(&'a dyn CompositeShape),
    SecondComposite(&'a dyn CompositeShape),
    Default,
}

fn route<'a>(g1: &'a dyn Shape, g2: &'a dyn Shape) -> Route<'a> {
    if let (Some(s1), Some(s2)) = (g1.as_support_map(), g2.as_support_map()) {
        Route::Convex(s1, s2)
    } else if let Some(c1) = g1.as_composite_shape() {
        Route::FirstComposite(c1)
    } else if let Some(c2) = g2.as_composite_shape() {
        Route::SecondComposite(c2)
    } else {
        Route::Default
    }
}

/// The exact-distance dispatcher (see the module docs).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Exact;

impl QueryDispatcher for Exact {
    fn intersection_test(
        &self,
        pos12: &Isometry3<f64>,
        g1: &dyn Shape,
        g2: &dyn Shape,
    ) -> Result<bool, Unsupported> {
        DefaultQueryDispatcher.intersection_test(pos12, g1, g2)
    }

    fn distance(
        &self,
        pos12: &Isometry3<f64>,
        g1: &dyn Shape,
        g2: &dyn Shape,
    ) -> Result<f64, Unsupported> {
        match route(g1, g2) {
            Route::Convex(s1, s2) => Ok(details::distance_support_map_support_map(pos12, s1, s2)),
            Route::FirstComposite(c1) => {
                Ok(details::distance_composite_shape_shape(self, pos12, c1, g2))
            }
            Route::SecondComposite(c2) => {
                Ok(details::distance_shape_composite_shape(self, pos12, g1, c2))
            }
            Route::Default => DefaultQueryDispatcher.distance(pos12, g1, g2),
        }
    }

    fn contact(
        &self,
        pos12: &Isometry3<f64>,
        g1: &dyn Shape,
        g2: &dyn Shape,
        prediction: f64,
    ) -> Result<Option<Contact>, Unsupported> {
        DefaultQueryDispatcher.contact(pos12, g1, g2, prediction)
    }

    fn closest_points(
        &self,
        pos12: &Isometry3<f64>,
        g1: &dyn Shape,
        g2: &dyn Shape,
        max_dist: f64,
    ) -> Result<ClosestPoints, Unsupported> {
        match route(g1, g2) {
            Route::Convex(s1, s2) => Ok(details::closest_points_support_map_support_map(
                pos12, s1, s2, max_dist,
            )),
            Route::FirstComposite(c1) => Ok(details::closest_points_composite_shape_shape(
                self, pos12, c1, g2, max_dist,
            )),
            Route::SecondComposite(c2) => Ok(details::closest_points_shape_composite_shape(
                self, pos12, g1, c2, max_dist,
            )),
            Route::Default => DefaultQueryDispatcher.closest_points(pos12, g1, g2, max_dist),
        }
    }

    fn cast_shapes(
        &self,
        pos12: &Isometry3<f64>,
        local_vel12: &Vector3<f64>,
        g1: &dyn Shape,
        g2: &dyn Shape,
        options: ShapeCastOptions,
    ) -> Result<Option<ShapeCastHit>, Unsupported> {
        DefaultQueryDispatcher.cast_shapes(pos12, local_vel12, g1, g2, options)
    }

    fn cast_shapes_nonlinear(
        &self,
        motion1: &NonlinearRigidMotion,
        g1: &dyn Shape,
        motion2: &NonlinearRigidMotion,
        g2: &dyn Shape,
        start_time: f64,
        end_time: f64,
        stop_at_penetration: bool,
    ) -> Result<Option<ShapeCastHit>, Unsupported> {
        match route(g1, g2) {
            Route::Convex(s1, s2) => {
                let mode = if stop_at_penetration {
                    NonlinearShapeCastMode::StopAtPenetration
                } else {
                    NonlinearShapeCastMode::directional_toi(g1, g2)
                };
                Ok(cast_shapes_nonlinear_support_map_support_map(
                    self, motion1, s1, g1, motion2, s2, g2, start_time, end_time, mode,
                ))
            }
            Route::FirstComposite(c1) => Ok(details::cast_shapes_nonlinear_composite_shape_shape(
                self,
                motion1,
                c1,
                motion2,
                g2,
                start_time,
                end_time,
                stop_at_penetration,
            )),
            Route::SecondComposite(c2) => Ok(details::cast_shapes_nonlinear_shape_composite_shape(
                self,
                motion1,
                g1,
                motion2,
                c2,
                start_time,
                end_time,
                stop_at_penetration,
            )),
            Route::Default => DefaultQueryDispatcher.cast_shapes_nonlinear(
                motion1,
                g1,
                motion2,
                g2,
                start_time,
                end_time,
                stop_at_penetration,
            ),
        }
    }
}

/// Exact distance between two placed shapes (0 when they intersect).
pub(crate) fn distance(
    pos1: &Isometry3<f64>,
    g1: &dyn Shape,
    pos2: &Isometry3<f64>,
    g2: &dyn Shape,
) -> Result<f64, Unsupported> {
    Exact.distance(&pos1.inv_mul(pos2), g1, g2)
}
