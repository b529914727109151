//! The world the robot acts in: a table of known height and one object of known shape resting
//! on it at a planar pose.
//!
//! - [`Pose2`]: SE(2) poses, their composition, inverse and the relative transform `e^-1 * w`.
//! - [`Mesh`] and [`Face`]: validated closed triangle meshes and their planar facets.
//! - [`Object`]: a shipped (`box`, `pitcher`) or user object: mesh, faces, collision shape.
//! - [`Table`] and [`Scene`]: the table slab, and the object placed on it, as collision bodies.

pub mod mesh;
pub mod object;
pub mod pose;
pub mod scene;
pub mod table;

pub use mesh::{Face, Mesh};
pub use object::{Object, ObjectSpec, ShapeSpec};
pub use pose::Pose2;
pub use scene::{BodyKind, Scene, SceneConfig, WorldBody};
pub use table::{Table, TableConfig};
