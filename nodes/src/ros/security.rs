//! SROS2 settings, read as rcl reads them (`rcl/security.c`, `rmw_dds_common/security.cpp`).
//!
//! | setting | meaning |
//! |---|---|
//! | `ROS_SECURITY_ENABLE=true` | secure the participant (any other value, or none: unsecured) |
//! | `ROS_SECURITY_STRATEGY=Enforce` | refuse to start without the enclave's files (anything else: `Permissive`, start unsecured with a warning) |
//! | `ROS_SECURITY_KEYSTORE=DIR` | the keystore (`launch-scripts/keystore`, `ros2 security create_keystore`) |
//! | `--ros-args --enclave /e` (`-e /e`) | the enclave, default `/` |
//! | `ROS_SECURITY_ENCLAVE_OVERRIDE=/e` | the enclave, whatever the command line says |
//!
//! The enclave's folder is `DIR/enclaves/<enclave>` and holds [`ENCLAVE_FILES`]. Their content
//! (signatures, subject names, validity dates, the grant) is checked by RustDDS's DDS Security
//! plugins when the participant is created; a refusal there is an
//! [`ErrorKind::Security`](crate::ErrorKind::Security) error with RustDDS's reason.

use std::path::{Path, PathBuf};

use super::names::check_absolute;
use crate::{Error, Result};

/// The files an enclave's folder must hold, as `rmw_dds_common::get_security_files` names them
/// (`crl.pem` is optional there and not supported by RustDDS).
pub const ENCLAVE_FILES: [&str; 6] = [
    "identity_ca.cert.pem",
    "cert.pem",
    "key.pem",
    "permissions_ca.cert.pem",
    "governance.p7s",
    "permissions.p7s",
];

/// What to do when security is enabled but the enclave's files are not all there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// `ROS_SECURITY_STRATEGY=Enforce`: refuse to start.
    Enforce,
    /// Any other value: start unsecured, with a warning.
    Permissive,
}

/// The security environment variables of a process (each `None` when unset).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SecurityEnv {
    /// `ROS_SECURITY_ENABLE`.
    pub enable: Option<String>,
    /// `ROS_SECURITY_STRATEGY`.
    pub strategy: Option<String>,
    /// `ROS_SECURITY_KEYSTORE`.
    pub keystore: Option<String>,
    /// `ROS_SECURITY_ENCLAVE_OVERRIDE`.
    pub enclave_override: Option<String>,
}

impl SecurityEnv {
    /// The variables of this process.
    pub fn from_process() -> SecurityEnv {
        let var = |name| std::env::var(name).ok();
        SecurityEnv {
            enable: var("ROS_SECURITY_ENABLE"),
            strategy: var("ROS_SECURITY_STRATEGY"),
            keystore: var("ROS_SECURITY_KEYSTORE"),
            enclave_override: var("ROS_SECURITY_ENCLAVE_OVERRIDE"),
        }
    }
}

/// How the participant is to be created.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Plan {
    /// Security is not enabled.
    Unsecured,
    /// Security is enabled, `Permissive`, and the enclave cannot be used: run unsecured and say
    /// why.
    UnsecuredPermissive {
        /// Why the enclave cannot be used.
        warning: String,
    },
    /// Secure the participant with the enclave's files.
    Secured {
        /// The enclave's name.
        enclave: String,
        /// The enclave's folder in the keystore.
        dir: PathBuf,
    },
}

fn security_error(enclave: &str, strategy: Strategy, reason: impl std::fmt::Display) -> Error {
    Error::security(
        format!("enclave {enclave} (ROS_SECURITY_ENABLE=true, ROS_SECURITY_STRATEGY={strategy:?})"),
        reason,
    )
}

/// The enclave a node runs in: `ROS_SECURITY_ENCLAVE_OVERRIDE` when set and not empty, else
/// `--enclave`, else `/`.
///
/// # Errors
/// [`ErrorKind::Name`](crate::ErrorKind::Name) when the enclave is not `/` nor an absolute name.
pub fn enclave_name(env: &SecurityEnv, from_args: Option<&str>) -> Result<String> {
    let name = env
        .enclave_override
        .as_deref()
        .filter(|e| !e.is_empty())
        .or(from_args)
        .unwrap_or("/");
    if name != "/" {
        check_absolute(name)?;
    }
    Ok(name.to_owned())
}

/// The plan for the participant, from the environment, the `--enclave` argument and what
/// `exists` says of the enclave's files (`Path::exists` in a node; anything in a test).
///
/// # Errors
/// [`ErrorKind::Security`](crate::ErrorKind::Security) under `Enforce` when the keystore is not
/// set, the enclave's folder or one of [`ENCLAVE_FILES`] is missing (the message names the
/// path); [`ErrorKind::Name`](crate::ErrorKind::Name) as [`enclave_name`], whatever the
/// strategy.
pub fn plan(
    env: &SecurityEnv,
    enclave_arg: Option<&str>,
    exists: impl Fn(&Path) -> bool,
) -> Result<Plan> {
    if env.enable.as_deref() != Some("true") {
        return Ok(Plan::Unsecured);
    }
    let strategy = if env.strategy.as_deref() == Some("Enforce") {
        Strategy::Enforce
    } else {
        Strategy::Permissive
    };
    let enclave = enclave_name(env, enclave_arg)?;
    let found = match env.keystore.as_deref().filter(|k| !k.is_empty()) {
        None => Err("ROS_SECURITY_KEYSTORE is not set".to_owned()),
        Some(keystore) => {
            let dir = Path::new(keystore)
                .join("enclaves")
                .join(enclave.trim_start_matches('/'));
            if !exists(&dir) {
                Err(format!("the enclave's folder {} is missing", dir.display()))
            } else if let Some(f) = ENCLAVE_FILES.iter().find(|f| !exists(&dir.join(f))) {
                Err(format!(
                    "{} is missing (an enclave holds {})",
                    dir.join(f).display(),
                    ENCLAVE_FILES.join(", ")
                ))
            } else {
                Ok(dir)
            }
        }
    };
    match (found, strategy) {
        (Ok(dir), _) => Ok(Plan::Secured { enclave, dir }),
        (Err(reason), Strategy::Enforce) => Err(security_error(&enclave, strategy, reason)),
        (Err(reason), Strategy::Permissive) => Ok(Plan::UnsecuredPermissive {
            warning: format!(
                "security is enabled but {reason}: running UNSECURED (enclave {enclave}, ROS_SECURITY_STRATEGY=Permissive; set Enforce to refuse)"
            ),
        }),
    }
}

/// The error for a participant that RustDDS's security plugins refused (an expired or foreign
/// certificate, a bad signature, a grant for another subject...).
pub(crate) fn refused(enclave: &str, dir: &Path, reason: impl std::fmt::Display) -> Error {
    security_error(
        enclave,
        Strategy::Enforce,
        format!("DDS Security refused {}: {reason}", dir.display()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;

    fn env(enable: &str, strategy: &str, keystore: &str, over: &str) -> SecurityEnv {
        let some = |s: &str| (!s.is_empty()).then(|| s.to_owned());
        SecurityEnv {
            enable: some(enable),
            strategy: some(strategy),
            keystore: some(keystore),
            enclave_override: some(over),
        }
    }

    fn all_there(_: &Path) -> bool {
        true
    }

    #[test]
    fn off_unless_enable_is_exactly_true() {
        for enable in ["", "false", "True", "1", "yes", " true"] {
            let e = env(enable, "Enforce", "", "");
            assert_eq!(
                plan(&e, None, |_| false).unwrap(),
                Plan::Unsecured,
                "{enable}"
            );
        }
    }

    #[test]
    fn enclave_from_override_then_argument_then_root() {
        let e = env("true", "Enforce", "/ks", "");
        let p = plan(&e, Some("/wrt/sim_arm"), all_there).unwrap();
        assert_eq!(
            p,
            Plan::Secured {
                enclave: "/wrt/sim_arm".into(),
                dir: "/ks/enclaves/wrt/sim_arm".into()
            }
        );
        let e = env("true", "Enforce", "/ks", "/wrt/other");
        let Plan::Secured { enclave, dir } = plan(&e, Some("/wrt/sim_arm"), all_there).unwrap()
        else {
            panic!()
        };
        assert_eq!(
            (enclave.as_str(), dir),
            ("/wrt/other", "/ks/enclaves/wrt/other".into())
        );
        let e = env("true", "Enforce", "/ks", "");
        let Plan::Secured { enclave, dir } = plan(&e, None, all_there).unwrap() else {
            panic!()
        };
        assert_eq!((enclave.as_str(), dir), ("/", "/ks/enclaves".into()));
    }

    #[test]
    fn bad_enclave_names_are_named() {
        for bad in ["wrt/sim_arm", "/wrt/", "/wrt//x", "/1wrt"] {
            let e = env("true", "Permissive", "/ks", "");
            let err = plan(&e, Some(bad), all_there).unwrap_err();
            assert_eq!(err.kind(), ErrorKind::Name, "{bad}");
            assert!(err.to_string().contains(bad), "{err}");
            let e = env("true", "Enforce", "/ks", bad);
            assert_eq!(
                plan(&e, None, all_there).unwrap_err().kind(),
                ErrorKind::Name
            );
        }
    }

    #[test]
    fn enforce_names_what_is_missing() {
        let e = env("true", "Enforce", "", "");
        let err = plan(&e, Some("/wrt/sim_arm"), all_there).unwrap_err();
        assert_eq!(err.kind(), ErrorKind::Security);
        let s = err.to_string();
        assert!(
            s.contains("ROS_SECURITY_KEYSTORE is not set") && s.contains("/wrt/sim_arm"),
            "{s}"
        );

        let e = env("true", "Enforce", "/ks", "");
        let s = plan(&e, Some("/wrt/sim_arm"), |_| false)
            .unwrap_err()
            .to_string();
        assert!(
            s.contains("folder /ks/enclaves/wrt/sim_arm is missing"),
            "{s}"
        );

        for missing in ENCLAVE_FILES {
            let s = plan(&e, Some("/wrt/sim_arm"), |p: &Path| !p.ends_with(missing))
                .unwrap_err()
                .to_string();
            assert!(
                s.contains(&format!("/ks/enclaves/wrt/sim_arm/{missing} is missing")),
                "{s}"
            );
            assert!(s.contains("ROS_SECURITY_STRATEGY=Enforce"), "{s}");
        }
    }

    #[test]
    fn permissive_runs_unsecured_and_says_why() {
        for strategy in ["", "Permissive", "enforce"] {
            let e = env("true", strategy, "/ks", "");
            let p = plan(&e, Some("/wrt/sim_arm"), |p: &Path| !p.ends_with("key.pem")).unwrap();
            let Plan::UnsecuredPermissive { warning } = p else {
                panic!("{strategy}: {p:?}")
            };
            assert!(
                warning.contains("/ks/enclaves/wrt/sim_arm/key.pem is missing"),
                "{warning}"
            );
            assert!(warning.contains("UNSECURED"), "{warning}");
        }
    }
}
