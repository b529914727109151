//! The DDS participant, with the domain id of `ROS_DOMAIN_ID` and the SROS2 settings (ros2-client
//! reads no environment).

use std::path::Path;

use ros2_client::{Context, ContextOptions, CreateError};

use super::security::{self, Plan, SecurityEnv};
use crate::{Error, Result};

/// The largest domain id ROS 2 allows (ids above 101 and below 215 need care on Linux: their
/// ports overlap the ephemeral range, but they are valid).
pub const MAX_DOMAIN_ID: u16 = 232;

/// The domain id that the value of `ROS_DOMAIN_ID` names: unset or empty means 0, as in rcl.
///
/// # Errors
/// [`ErrorKind::DomainId`](crate::ErrorKind::DomainId) naming the value when it is not an integer
/// in `0..=232`.
///
/// # Example
/// ```
/// use wrt_nodes::ros::participant::domain_id;
/// assert_eq!(domain_id(None).unwrap(), 0);
/// assert_eq!(domain_id(Some(" 42 ")).unwrap(), 42);
/// assert!(domain_id(Some("233")).is_err());
/// ```
pub fn domain_id(value: Option<&str>) -> Result<u16> {
    let Some(raw) = value else { return Ok(0) };
    let text = raw.trim();
    if text.is_empty() {
        return Ok(0);
    }
    let id: u64 = text
        .parse()
        .map_err(|_| Error::domain_id(raw, format!("is not an integer in 0..={MAX_DOMAIN_ID}")))?;
    u16::try_from(id)
        .ok()
        .filter(|id| *id <= MAX_DOMAIN_ID)
        .ok_or_else(|| Error::domain_id(raw, format!("is outside 0..={MAX_DOMAIN_ID}")))
}

/// A ROS 2 context (one DDS participant) on the domain of `ROS_DOMAIN_ID`, secured as the
/// `ROS_SECURITY_*` variables and `--enclave` (`enclave`) say ([`super::security`]).
///
/// # Errors
/// [`ErrorKind::DomainId`](crate::ErrorKind::DomainId) as [`domain_id`];
/// [`ErrorKind::Security`](crate::ErrorKind::Security) and
/// [`ErrorKind::Name`](crate::ErrorKind::Name) as [`security::plan`], and when DDS Security
/// refuses the enclave's files; [`ErrorKind::Ros`](crate::ErrorKind::Ros) when DDS cannot create
/// the participant.
pub fn context_from_env(enclave: Option<&str>) -> Result<Context> {
    dds_log_from_env();
    let raw = std::env::var("ROS_DOMAIN_ID").ok();
    let id = domain_id(raw.as_deref())?;
    let options = ContextOptions::new().domain_id(id);
    match security::plan(&SecurityEnv::from_process(), enclave, Path::exists)? {
        Plan::Unsecured => Context::with_options(options)
            .map_err(|e| Error::ros(format!("DDS participant on domain {id}"), e)),
        Plan::UnsecuredPermissive { warning } => {
            eprintln!("[WARN] {warning}");
            Context::with_options(options)
                .map_err(|e| Error::ros(format!("DDS participant on domain {id}"), e))
        }
        Plan::Secured { enclave, dir } => {
            // SROS2 keys are not encrypted (sros2 writes them so): no password.
            Context::with_options(options.enable_security(&dir, String::new())).map_err(|e| {
                match e {
                    // ros2-client's form of RustDDS's NotAllowedBySecurity.
                    CreateError::Middleware { reason } => security::refused(&enclave, &dir, reason),
                    other => Error::ros(
                        format!("secured DDS participant on domain {id} (enclave {enclave})"),
                        other,
                    ),
                }
            })
        }
    }
}

/// Sends the log records of RustDDS and ros2-client to stderr when `RUST_LOG` is set (for example
/// `RUST_LOG=rustdds=debug` to follow discovery); without it they are dropped, as before. The
/// nodes' own messages go to `/rosout` and the console through [`Logger`](super::log::Logger),
/// whatever `RUST_LOG` says.
fn dds_log_from_env() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        if std::env::var_os("RUST_LOG").is_some() {
            // A logger installed earlier (by a test harness, say) keeps its place.
            let _ = env_logger::Builder::from_default_env()
                .format_timestamp_micros()
                .try_init();
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;

    #[test]
    fn valid_ids() {
        assert_eq!(domain_id(Some("")).unwrap(), 0);
        assert_eq!(domain_id(Some("0")).unwrap(), 0);
        assert_eq!(domain_id(Some("232")).unwrap(), 232);
        assert_eq!(domain_id(Some("101")).unwrap(), 101);
    }

    #[test]
    fn bad_ids_are_named() {
        for bad in ["233", "-1", "x", "1.5", "70000", "99999999999999999999"] {
            let e = domain_id(Some(bad)).unwrap_err();
            assert_eq!(e.kind(), ErrorKind::DomainId);
            let s = e.to_string();
            assert!(
                s.contains("ROS_DOMAIN_ID") && s.contains(bad) && s.contains("232"),
                "{s}"
            );
        }
    }
}
