//! Conversions between ROS messages and the core library's types that more than one node uses:
//! stamps and headers, planar poses, yaw and quaternions, the belief grid.

use wrt::belief::Grid;
use wrt::world::Pose2;
use wrt_msgs::builtin_interfaces::Time;
use wrt_msgs::geometry_msgs::{Pose2D, Quaternion};
use wrt_msgs::msg::BeliefGrid;
use wrt_msgs::std_msgs::Header;

/// The wall-clock time now as a message stamp (this node set has no simulated time).
pub fn stamp_now() -> Time {
    let d = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap_or_default();
    Time {
        sec: i32::try_from(d.as_secs()).unwrap_or(i32::MAX),
        nanosec: d.subsec_nanos(),
    }
}

/// A header stamped `stamp` in frame `frame_id`.
pub fn header(stamp: Time, frame_id: &str) -> Header {
    Header {
        stamp,
        frame_id: frame_id.into(),
    }
}

/// A planar pose as the message carries it.
pub fn pose2d(p: &Pose2) -> Pose2D {
    Pose2D {
        x: p.x,
        y: p.y,
        theta: p.theta,
    }
}

/// The rotation by `yaw` about z as a unit quaternion.
///
/// # Example
/// ```
/// let q = wrt_nodes::convert::yaw_quaternion(0.3);
/// assert!((wrt_nodes::convert::quaternion_yaw(&q) - 0.3).abs() < 1e-15);
/// ```
pub fn yaw_quaternion(yaw: f64) -> Quaternion {
    let (s, c) = (yaw / 2.0).sin_cos();
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: s,
        w: c,
    }
}

/// The yaw (rotation about z, in (-pi, pi]) of the quaternion `q`, whatever its non-zero norm
/// (ROS messages carry unnormalised ones); the roll and pitch are dropped.
pub fn quaternion_yaw(q: &Quaternion) -> f64 {
    // w^2 + x^2 - y^2 - z^2 is 1 - 2 (y^2 + z^2) times the squared norm: both arguments scale
    // alike, so atan2 reads the same angle from q and from k q.
    (2.0 * (q.w * q.z + q.x * q.y)).atan2(q.w * q.w + q.x * q.x - q.y * q.y - q.z * q.z)
}

/// The grid as the message describes it.
pub fn grid_msg(g: &Grid) -> BeliefGrid {
    BeliefGrid {
        origin: Pose2D {
            x: g.x.first,
            y: g.y.first,
            theta: g.theta.first,
        },
        x_step: g.x.step,
        y_step: g.y.step,
        theta_step: g.theta.step,
        x_count: g.x.n as u32,
        y_count: g.y.n as u32,
        theta_count: g.theta.n as u32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_survives_the_quaternion() {
        for yaw in [-3.0, -1.0, 0.0, 0.5, 3.1] {
            let q = yaw_quaternion(yaw);
            assert!((q.z * q.z + q.w * q.w - 1.0).abs() < 1e-15);
            assert!((quaternion_yaw(&q) - yaw).abs() < 1e-12, "{yaw}");
        }
        // A quarter turn about x then none about z: the yaw is 0, the roll is dropped.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let roll = Quaternion {
            x: h,
            y: 0.0,
            z: 0.0,
            w: h,
        };
        assert!(quaternion_yaw(&roll).abs() < 1e-15);
    }

    #[test]
    fn a_scaled_quaternion_has_the_yaw_of_the_unit_one() {
        // Regression: the formula assumed a unit norm, so 2 q read 0.5 rad as about 1.31 rad.
        for k in [0.5, 2.0, 10.0] {
            for yaw in [-2.5, 0.5, 3.0] {
                let u = yaw_quaternion(yaw);
                let q = Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: k * u.z,
                    w: k * u.w,
                };
                assert!((quaternion_yaw(&q) - yaw).abs() < 1e-12, "{k} {yaw}");
            }
        }
    }

    #[test]
    fn stamps_are_now_and_headers_carry_them() {
        let before = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_secs();
        let h = header(stamp_now(), "table");
        assert_eq!(h.frame_id, "table");
        assert!(u64::try_from(h.stamp.sec).unwrap() >= before);
        assert!(h.stamp.nanosec < 1_000_000_000);
    }
}
