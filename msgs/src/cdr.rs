//! CDR bytes as they travel: a 4-byte encapsulation header, then plain CDR.
//!
//! The encoder is the `cdr-encoding` crate that rustdds (under ros2-client) uses, so these bytes
//! are what a wrt node publishes. Fast DDS (rclpy, rosbag2) writes the same layout but leaves
//! alignment padding uninitialised and may hand over a buffer a few bytes longer than the data;
//! [`from_cdr`] therefore ignores bytes after the value.

use byteorder::{BigEndian, LittleEndian};

use crate::RosType;
use crate::error::{Error, Result};

/// The encapsulation header of little-endian plain CDR (`CDR_LE`, options 0).
pub const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
/// The representation identifier of big-endian plain CDR (`CDR_BE`).
const CDR_BE_ID: [u8; 2] = [0x00, 0x00];

/// Encodes `value` as little-endian CDR with its encapsulation header.
///
/// # Errors
/// [`ErrorKind::Cdr`](crate::ErrorKind::Cdr) if the encoder refuses the value (it does not for
/// the generated types; kept for a `Serialize` it cannot express).
///
/// # Example
/// ```
/// let t = wrt_msgs::builtin_interfaces::Time { sec: 1, nanosec: 2 };
/// assert_eq!(wrt_msgs::to_cdr(&t).unwrap(), [0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0]);
/// ```
pub fn to_cdr<T: RosType>(value: &T) -> Result<Vec<u8>> {
    let mut out = CDR_LE_HEADER.to_vec();
    cdr_encoding::to_writer::<T, LittleEndian, _>(&mut out, value)
        .map_err(|e| Error::cdr(format!("encoding {}", T::TYPE_NAME), e))?;
    Ok(out)
}

/// Decodes a `T` from CDR bytes with their encapsulation header (little- or big-endian).
///
/// Bytes after the value are ignored (Fast DDS buffers may be longer than the data).
///
/// # Errors
/// [`ErrorKind::Cdr`](crate::ErrorKind::Cdr) naming the type when the header is missing or not
/// plain CDR, or the data ends early or holds an invalid value (a bool not 0/1, a string that is
/// not UTF-8).
pub fn from_cdr<T: RosType>(bytes: &[u8]) -> Result<T> {
    let what = || format!("decoding {}", T::TYPE_NAME);
    let (header, body) = bytes.split_at_checked(4).ok_or_else(|| {
        Error::cdr(
            what(),
            format!("{} bytes, shorter than the 4-byte header", bytes.len()),
        )
    })?;
    let decoded = match [header[0], header[1]] {
        [0x00, 0x01] => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        id if id == CDR_BE_ID => cdr_encoding::from_bytes::<T, BigEndian>(body),
        id => {
            return Err(Error::cdr(
                what(),
                format!(
                    "representation identifier {:02x}{:02x} is not plain CDR (0000 or 0001)",
                    id[0], id[1]
                ),
            ));
        }
    };
    decoded
        .map(|(value, _consumed)| value)
        .map_err(|e| Error::cdr(what(), e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;
    use crate::std_msgs::Header;

    #[test]
    fn header_layout_is_plain_cdr() {
        let h = Header {
            stamp: crate::builtin_interfaces::Time {
                sec: -1,
                nanosec: 7,
            },
            frame_id: "ab".into(),
        };
        let b = to_cdr(&h).unwrap();
        // sec, nanosec, string length with its NUL, "ab\0"; no trailing padding.
        assert_eq!(
            b,
            [
                0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff, 7, 0, 0, 0, 3, 0, 0, 0, b'a', b'b', 0
            ]
        );
        assert_eq!(from_cdr::<Header>(&b).unwrap(), h);
    }

    #[test]
    fn trailing_bytes_are_ignored_and_big_endian_is_read() {
        let t = crate::builtin_interfaces::Time { sec: 3, nanosec: 4 };
        let mut b = to_cdr(&t).unwrap();
        b.extend([0xde, 0xad, 0xbe, 0xef]);
        assert_eq!(from_cdr::<crate::builtin_interfaces::Time>(&b).unwrap(), t);
        let be = [0, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0, 4];
        assert_eq!(from_cdr::<crate::builtin_interfaces::Time>(&be).unwrap(), t);
    }

    fn cdr_error<T: RosType>(bytes: &[u8]) -> String {
        let e = from_cdr::<T>(bytes).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Cdr);
        e.to_string()
    }

    #[test]
    fn bad_bytes_are_errors_naming_the_type() {
        let short = cdr_error::<Header>(&[0, 1]);
        assert!(
            short.contains("std_msgs/msg/Header") && short.contains("shorter"),
            "{short}"
        );
        let pl = cdr_error::<Header>(&[0, 3, 0, 0, 0, 0, 0, 0]);
        assert!(pl.contains("0003"), "{pl}");
        let eof = cdr_error::<Header>(&[0, 1, 0, 0, 1, 0]);
        assert!(eof.contains("std_msgs/msg/Header"), "{eof}");
        let mut bad_bool = to_cdr(&crate::std_srvs::TriggerResponse::default()).unwrap();
        bad_bool[4] = 2;
        let msg = cdr_error::<crate::std_srvs::TriggerResponse>(&bad_bool);
        assert!(msg.contains("std_srvs/srv/Trigger_Response"), "{msg}");
        let huge_len = [0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xff, 0xff, 0xff, 0x7f];
        let msg = cdr_error::<Header>(&huge_len);
        assert!(msg.contains("decoding std_msgs/msg/Header"), "{msg}");
    }
}
