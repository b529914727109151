//! A scene: the table and one object resting on it at a planar pose.

use super::object::Object;
use super::pose::Pose2;
use super::table::{Table, TableConfig};
use crate::error::{Error, Result};
use nalgebra::Isometry3;
use parry3d_f64::shape::SharedShape;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What a [`WorldBody`] is, for the simulator's contact rules and the renderer's colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BodyKind {
    /// The table slab.
    Table,
    /// The object being grasped.
    Object,
}

/// A placed collision body of the world.
#[derive(Clone)]
pub struct WorldBody {
    /// A name for messages and legends (`"table"`, the object's name).
    pub name: String,
    /// What the body is.
    pub kind: BodyKind,
    /// Pose of the shape's frame in the robot base frame.
    pub isometry: Isometry3<f64>,
    /// The collision shape, in its own frame (cheap to clone: shared).
    pub shape: SharedShape,
}

impl std::fmt::Debug for WorldBody {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WorldBody")
            .field("name", &self.name)
            .field("kind", &self.kind)
            .field("isometry", &self.isometry)
            .field("shape", &self.shape.shape_type())
            .finish()
    }
}

/// A scene file (`config/scene.toml`): the table, the object's name or definition path, and
/// its pose, the nominal object pose every other configuration refers to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneConfig {
    /// A shipped object name or a definition path (relative to the scene file).
    pub object: String,
    /// The object's pose on the table.
    pub pose: Pose2,
    /// The table.
    pub table: TableConfig,
}

impl SceneConfig {
    /// The scene's table with `object` at the scene's pose.
    ///
    /// # Errors
    /// [`ErrorKind::InvalidConfig`](crate::ErrorKind::InvalidConfig) for a bad table or a pose
    /// off the table.
    pub fn with_object(&self, object: Object) -> Result<Scene> {
        Scene::new(Table::try_from(self.table)?, object, self.pose)
    }
}

/// The table and one object resting on its top at a [`Pose2`].
#[derive(Debug, Clone)]
pub struct Scene {
    table: Table,
    object: Object,
    pose: Pose2,
}

impl Scene {
    /// The object at `pose` on `table`.
    ///
    /// # Errors
    /// `InvalidConfig` if the pose is not finite or the object's origin is off the table top.
    pub fn new(table: Table, object: Object, pose: Pose2) -> Result<Scene> {
        check_pose(&table, &pose)?;
        Ok(Scene {
            table,
            object,
            pose,
        })
    }

    /// Reads a scene file ([`SceneConfig`]).
    ///
    /// # Errors
    /// `Io`, `Parse` (unknown fields included), `InvalidConfig` for table values or the pose,
    /// and those of [`Object::load`].
    pub fn load(path: &Path) -> Result<Scene> {
        let config: SceneConfig = crate::config::load_toml(path)?;
        let table = Table::try_from(config.table)?;
        let object = if Object::shipped_names().contains(&config.object.as_str()) {
            Object::load(&config.object)?
        } else {
            let relative = path
                .parent()
                .map_or_else(|| config.object.clone().into(), |d| d.join(&config.object));
            Object::load(&relative.to_string_lossy())?
        };
        Scene::new(table, object, config.pose)
    }

    /// The shipped scene (`config/scene.toml`, found as [`crate::shipped::locate`] says): its
    /// table, with `object` at its nominal pose.
    ///
    /// # Errors
    /// As [`Scene::load`]; [`ErrorKind::UnknownObject`](crate::ErrorKind::UnknownObject).
    pub fn shipped(object: &str) -> Result<Scene> {
        let config: SceneConfig = crate::config::load_toml(Path::new(crate::shipped::SCENE))?;
        config.with_object(Object::load(object)?)
    }

    /// The table.
    pub fn table(&self) -> &Table {
        &self.table
    }

    /// The object.
    pub fn object(&self) -> &Object {
        &self.object
    }

    /// The object's pose on the table.
    pub fn pose(&self) -> Pose2 {
        self.pose
    }

    /// Moves the object to `pose`.
    ///
    /// # Errors
    /// As [`Scene::new`]; the scene is unchanged on error.
    pub fn set_pose(&mut self, pose: Pose2) -> Result<()> {
        check_pose(&self.table, &pose)?;
        self.pose = pose;
        Ok(())
    }

    /// The object frame in the robot base frame at the scene's pose.
    pub fn object_isometry(&self) -> Isometry3<f64> {
        self.object_isometry_at(&self.pose)
    }

    /// The object frame in the robot base frame if the object were at `w`: the planar pose
    /// lifted to the table's height.
    pub fn object_isometry_at(&self, w: &Pose2) -> Isometry3<f64> {
        w.to_isometry(self.table.height())
    }

    /// The world's collision bodies at the scene's pose: the table, then the object.
    pub fn bodies(&self) -> Vec<WorldBody> {
        self.bodies_at(&self.pose)
    }

    /// The world's collision bodies with the object at `w` (not checked against the table:
    /// belief states may sit anywhere).
    pub fn bodies_at(&self, w: &Pose2) -> Vec<WorldBody> {
        vec![
            WorldBody {
                name: "table".into(),
                kind: BodyKind::Table,
                isometry: self.table.isometry(),
                shape: self.table.shape(),
            },
            WorldBody {
                name: self.object.name().to_string(),
                kind: BodyKind::Object,
                isometry: self.object_isometry_at(w),
                shape: self.object.collision_shape().clone(),
            },
        ]
    }
}

fn check_pose(table: &Table, pose: &Pose2) -> Result<()> {
    if !pose.is_finite() {
        return Err(Error::invalid_config(
            "pose",
            format!(
                "must be finite, got ({}, {}, {})",
                pose.x, pose.y, pose.theta
            ),
        ));
    }
    if !table.contains_xy(pose.x, pose.y) {
        return Err(Error::invalid_config(
            "pose",
            format!(
                "the object's origin ({}, {}) is off the table top (centre {:?}, size {:?})",
                pose.x,
                pose.y,
                table.center(),
                table.size()
            ),
        ));
    }
    Ok(())
}
