//! The table the object rests on.

use crate::error::{Error, Result};
use nalgebra::Isometry3;
use parry3d_f64::shape::SharedShape;
use serde::{Deserialize, Serialize};

/// A table of known height: a horizontal slab whose top face is at `height`.
///
/// Built through [`Table::new`] (or deserialised, which checks the same things), so every
/// `Table` has finite values and positive extents.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TableConfig", into = "TableConfig")]
pub struct Table {
    height: f64,
    center: [f64; 2],
    size: [f64; 2],
    thickness: f64,
}

/// A table as written in TOML (`[table]`); see [`Table::new`] for the meaning of the fields.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableConfig {
    /// Height of the top face in the robot base frame, metres.
    pub height: f64,
    /// (x, y) of the top face's centre, metres.
    pub center: [f64; 2],
    /// Extent of the top along x and y, metres.
    pub size: [f64; 2],
    /// Thickness of the slab below the top, metres.
    #[serde(default = "default_thickness")]
    pub thickness: f64,
}

fn default_thickness() -> f64 {
    0.05
}

impl Table {
    /// A table whose top face is the rectangle `center +- size / 2` at z = `height`.
    ///
    /// # Arguments
    /// - `height`: z of the top face in the robot base frame, metres (may be negative: the WAM's
    ///   base frame is at its shoulder).
    /// - `center`: (x, y) of the top's centre, metres.
    /// - `size`: extent of the top along x and y, metres.
    /// - `thickness`: how far the slab extends below the top, metres.
    ///
    /// # Errors
    /// `InvalidConfig` naming the field if a value is not finite or an extent is not positive.
    pub fn new(height: f64, center: [f64; 2], size: [f64; 2], thickness: f64) -> Result<Table> {
        let finite = |field: &str, v: f64| {
            if v.is_finite() {
                Ok(v)
            } else {
                Err(Error::invalid_config(
                    format!("table.{field}"),
                    format!("must be finite, got {v}"),
                ))
            }
        };
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(Error::invalid_config(
                    format!("table.{field}"),
                    format!("must be a positive number of metres, got {v}"),
                ))
            }
        };
        Ok(Table {
            height: finite("height", height)?,
            center: [
                finite("center.x", center[0])?,
                finite("center.y", center[1])?,
            ],
            size: [positive("size.x", size[0])?, positive("size.y", size[1])?],
            thickness: positive("thickness", thickness)?,
        })
    }

    /// z of the top face, metres.
    pub fn height(&self) -> f64 {
        self.height
    }

    /// (x, y) of the top face's centre, metres.
    pub fn center(&self) -> [f64; 2] {
        self.center
    }

    /// Extent of the top along x and y, metres.
    pub fn size(&self) -> [f64; 2] {
        self.size
    }

    /// Thickness of the slab, metres.
    pub fn thickness(&self) -> f64 {
        self.thickness
    }

    /// Whether the point (x, y) lies on the top face (boundary included).
    pub fn contains_xy(&self, x: f64, y: f64) -> bool {
        (x - self.center[0]).abs() <= self.size[0] / 2.0
            && (y - self.center[1]).abs() <= self.size[1] / 2.0
    }

    /// The slab's collision shape: a cuboid centred at [`Table::isometry`].
    pub fn shape(&self) -> SharedShape {
        SharedShape::cuboid(self.size[0] / 2.0, self.size[1] / 2.0, self.thickness / 2.0)
    }

    /// Where the slab's centre is: half a thickness below the top's centre.
    pub fn isometry(&self) -> Isometry3<f64> {
        Isometry3::translation(
            self.center[0],
            self.center[1],
            self.height - self.thickness / 2.0,
        )
    }
}

impl TryFrom<TableConfig> for Table {
    type Error = Error;

    fn try_from(c: TableConfig) -> Result<Table> {
        Table::new(c.height, c.center, c.size, c.thickness)
    }
}

impl From<Table> for TableConfig {
    fn from(t: Table) -> TableConfig {
        TableConfig {
            height: t.height,
            center: t.center,
            size: t.size,
            thickness: t.thickness,
        }
    }
}
