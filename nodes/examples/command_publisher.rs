//! `command_publisher`: a test tool that publishes `TrajectoryCommand`s on
//! `/wrt/trajectory_command` with the selector's endpoint row, as a node named
//! `belief_estimator` (`-r __node:=...` renames it), secured as the `ROS_SECURITY_*` variables
//! and `--enclave` say. `tests/ros/test_security.py` runs it in an enclave whose permissions do
//! not grant that topic (the estimator's), and in one that does (the selector's).
//!
//! With `--skip-local-checks` it plays a participant that does not enforce its own permissions
//! (a malicious or buggy one): its access control is RustDDS's builtin plugin, fed the enclave's
//! real signed documents (which it validates and sends to every peer at authentication), except
//! that it allows every DataWriter, DataReader and Topic it is asked to create locally. What then
//! keeps its commands from the arm is the receiver's check of the *remote* writer
//! (`check_remote_datawriter`) against those documents. It prints its participant's GUID prefix
//! as RustDDS logs it, so that a test can find the receiver's refusal.
//!
//! ```text
//! command_publisher [COUNT] [--skip-local-checks] --ros-args -e /wrt/belief_estimator
//! ```

use std::path::Path;
use std::time::Duration;

use anyhow::{Context as _, bail};
use ros2_client::Context;
use ros2_client::dds::rustdds;
use rustdds::security::access_control::{
    EndpointSecurityAttributes, LocalEntityAccessControl, ParticipantAccessControl,
    ParticipantSecurityAttributes, PermissionsCredentialToken, PermissionsHandle, PermissionsToken,
    RemoteEntityAccessControl, TopicSecurityAttributes,
};
use rustdds::security::authentication::{AuthenticatedPeerCredentialToken, IdentityHandle};
use rustdds::security::{
    AccessControl, AccessControlBuiltin, Authentication, AuthenticationBuiltin,
    CryptographicBuiltin, PublicationBuiltinTopicDataSecure, SecurityResult,
    SubscriptionBuiltinTopicDataSecure,
};
use rustdds::{
    DomainParticipantBuilder, DomainParticipantSecurityConfigFiles, QosPolicies, RTPSEntity as _,
};
use wrt_msgs::msg::TrajectoryCommand;
use wrt_nodes::ros::params::ParamTable;
use wrt_nodes::ros::security::{Plan, SecurityEnv};
use wrt_nodes::ros::{NodeSetup, args, participant, security};
use wrt_nodes::topics::TRAJECTORY_COMMAND;

const SKIP: &str = "--skip-local-checks";

fn main() -> anyhow::Result<()> {
    let line = args::parse(std::env::args().skip(1))?;
    let skip_local_checks = line.user.iter().any(|a| a == SKIP);
    let count: u64 = match line.user.iter().find(|a| *a != SKIP) {
        Some(n) => n.parse().context("COUNT")?,
        None => 20,
    };
    let setup = NodeSetup::new("belief_estimator", ParamTable::new(vec![])?, &line)?;
    let row = wrt_nodes::selector::node::ENDPOINTS
        .iter()
        .find(|e| e.name == TRAJECTORY_COMMAND)
        .context("the selector's command row")?;
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?
        .block_on(async {
            let ctx = if skip_local_checks {
                unchecked_context(setup.enclave.as_deref())?
            } else {
                participant::context_from_env(setup.enclave.as_deref())?
            };
            let mut node = setup.create(&ctx)?;
            let publisher = node.publisher::<TrajectoryCommand>(row)?;
            eprintln!("command_publisher: publishing {count} commands on {TRAJECTORY_COMMAND}");
            for id in 0..count {
                let m = TrajectoryCommand {
                    command_id: 9000 + id,
                    wrt_name: "command_publisher".into(),
                    ..TrajectoryCommand::default()
                };
                node.publish(&publisher, TRAJECTORY_COMMAND, m).await;
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
            anyhow::Ok(())
        })
}

/// A secured context whose access control skips the local checks ([`Unchecked`]); only under
/// `ROS_SECURITY_ENABLE=true` with the enclave's files (the point is to be authenticated).
fn unchecked_context(enclave: Option<&str>) -> anyhow::Result<Context> {
    let id = participant::domain_id(std::env::var("ROS_DOMAIN_ID").ok().as_deref())?;
    let Plan::Secured { dir, .. } =
        security::plan(&SecurityEnv::from_process(), enclave, Path::exists)?
    else {
        bail!("{SKIP} needs ROS_SECURITY_ENABLE=true and the enclave's files");
    };
    let files = DomainParticipantSecurityConfigFiles::with_ros_default_names(dir, String::new());
    let mut builder = DomainParticipantBuilder::new(id);
    builder.security(
        Box::new(AuthenticationBuiltin::new()),
        Box::new(Unchecked(AccessControlBuiltin::new())),
        Box::new(CryptographicBuiltin::new()),
        files.into_property_policy(),
    );
    let dp = builder.build().context("the secured DDS participant")?;
    eprintln!(
        "command_publisher: participant {:?}, local checks skipped",
        dp.guid().prefix
    );
    Ok(Context::from_domain_participant(dp)?)
}

/// RustDDS's builtin access control, except that `check_create_datawriter`,
/// `check_create_datareader` and `check_create_topic` allow everything.
struct Unchecked(AccessControlBuiltin);

impl AccessControl for Unchecked {}

impl ParticipantAccessControl for Unchecked {
    fn validate_local_permissions(
        &mut self,
        auth_plugin: &dyn Authentication,
        identity: IdentityHandle,
        domain_id: u16,
        participant_qos: &QosPolicies,
    ) -> SecurityResult<PermissionsHandle> {
        self.0
            .validate_local_permissions(auth_plugin, identity, domain_id, participant_qos)
    }

    fn validate_remote_permissions(
        &mut self,
        auth_plugin: &dyn Authentication,
        local_identity_handle: IdentityHandle,
        remote_identity_handle: IdentityHandle,
        remote_permissions_token: &PermissionsToken,
        remote_credential_token: &AuthenticatedPeerCredentialToken,
    ) -> SecurityResult<PermissionsHandle> {
        self.0.validate_remote_permissions(
            auth_plugin,
            local_identity_handle,
            remote_identity_handle,
            remote_permissions_token,
            remote_credential_token,
        )
    }

    fn check_create_participant(
        &self,
        permissions_handle: PermissionsHandle,
        domain_id: u16,
        qos: &QosPolicies,
    ) -> SecurityResult<bool> {
        self.0
            .check_create_participant(permissions_handle, domain_id, qos)
    }

    fn check_remote_participant(
        &self,
        permissions_handle: PermissionsHandle,
        domain_id: u16,
        participant_data: Option<&rustdds::discovery::SpdpDiscoveredParticipantData>,
    ) -> SecurityResult<bool> {
        self.0
            .check_remote_participant(permissions_handle, domain_id, participant_data)
    }

    fn get_permissions_token(&self, handle: PermissionsHandle) -> SecurityResult<PermissionsToken> {
        self.0.get_permissions_token(handle)
    }

    fn get_permissions_credential_token(
        &self,
        handle: PermissionsHandle,
    ) -> SecurityResult<PermissionsCredentialToken> {
        self.0.get_permissions_credential_token(handle)
    }

    fn set_listener(&self) -> SecurityResult<()> {
        self.0.set_listener()
    }

    fn get_participant_sec_attributes(
        &self,
        permissions_handle: PermissionsHandle,
    ) -> SecurityResult<ParticipantSecurityAttributes> {
        self.0.get_participant_sec_attributes(permissions_handle)
    }
}

impl LocalEntityAccessControl for Unchecked {
    fn check_create_datawriter(
        &self,
        _: PermissionsHandle,
        _: u16,
        _: String,
        _: &QosPolicies,
    ) -> SecurityResult<bool> {
        Ok(true)
    }

    fn check_create_datareader(
        &self,
        _: PermissionsHandle,
        _: u16,
        _: String,
        _: &QosPolicies,
    ) -> SecurityResult<bool> {
        Ok(true)
    }

    fn check_create_topic(
        &self,
        _: PermissionsHandle,
        _: u16,
        _: String,
        _: &QosPolicies,
    ) -> SecurityResult<bool> {
        Ok(true)
    }

    fn get_topic_sec_attributes(
        &self,
        permissions_handle: PermissionsHandle,
        topic_name: &str,
    ) -> SecurityResult<TopicSecurityAttributes> {
        self.0
            .get_topic_sec_attributes(permissions_handle, topic_name)
    }

    fn get_datawriter_sec_attributes(
        &self,
        permissions_handle: PermissionsHandle,
        topic_name: String,
    ) -> SecurityResult<EndpointSecurityAttributes> {
        self.0
            .get_datawriter_sec_attributes(permissions_handle, topic_name)
    }

    fn get_datareader_sec_attributes(
        &self,
        permissions_handle: PermissionsHandle,
        topic_name: String,
    ) -> SecurityResult<EndpointSecurityAttributes> {
        self.0
            .get_datareader_sec_attributes(permissions_handle, topic_name)
    }
}

impl RemoteEntityAccessControl for Unchecked {
    fn check_remote_datawriter(
        &self,
        permissions_handle: PermissionsHandle,
        domain_id: u16,
        publication_data: &PublicationBuiltinTopicDataSecure,
    ) -> SecurityResult<bool> {
        self.0
            .check_remote_datawriter(permissions_handle, domain_id, publication_data)
    }

    fn check_remote_datareader(
        &self,
        permissions_handle: PermissionsHandle,
        domain_id: u16,
        subscription_data: &SubscriptionBuiltinTopicDataSecure,
    ) -> SecurityResult<(bool, bool)> {
        self.0
            .check_remote_datareader(permissions_handle, domain_id, subscription_data)
    }

    fn check_remote_topic(
        &self,
        permissions_handle: PermissionsHandle,
        domain_id: u16,
        topic_data: &rustdds::discovery::TopicBuiltinTopicData,
    ) -> SecurityResult<bool> {
        self.0
            .check_remote_topic(permissions_handle, domain_id, topic_data)
    }
}
