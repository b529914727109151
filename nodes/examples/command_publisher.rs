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
//! With `--stream FILE` it is the belief_estimator's other inputs, for
//! `tests/ros/bench_security.py`: its participant (named `sim_arm`, in the `-e` enclave, secured
//! as `/wrt/sim_arm` is allowed to be) publishes the initial estimate and the contact
//! observations, and a second participant (named `wrt_selector`, in the enclave
//! `/wrt/wrt_selector`) the commands and reads `/wrt/belief`, each from its node's endpoint row.
//! FILE is what `bench_security.py` (or the `arm_contacts` example) writes: an initial estimate
//! and batches of (command, contact) pairs, CDR in hex. Per batch: the estimate, until the
//! prior's belief; every command; 300 ms (every command in before its contact: the two come from
//! different participants); then the contacts at `--hz` (default 25), each timed from just
//! before its publication to the receipt of the belief of its command id, one clock. Prints
//! `{"contact_to_belief_ms": [...]}` on stdout; fails if a belief does not come within 30 s.
//!
//! ```text
//! command_publisher [COUNT] [--skip-local-checks] --ros-args -e /wrt/belief_estimator
//! command_publisher --stream FILE [--hz HZ] --ros-args -e /wrt/sim_arm
//! ```

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context as _, anyhow, bail};
use futures::StreamExt as _;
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
use wrt_msgs::from_cdr;
use wrt_msgs::geometry_msgs::PoseWithCovarianceStamped;
use wrt_msgs::msg::{Belief, ContactObservation, TrajectoryCommand};
use wrt_nodes::ros::params::ParamTable;
use wrt_nodes::ros::qos::Endpoint;
use wrt_nodes::ros::security::{Plan, SecurityEnv};
use wrt_nodes::ros::{NodeSetup, args, participant, security, wait_for_match};
use wrt_nodes::topics::{BELIEF, CONTACT_OBSERVATION, INITIAL_ESTIMATE, TRAJECTORY_COMMAND};
use wrt_nodes::{keystore, selector, sim_arm};

const SKIP: &str = "--skip-local-checks";

/// What the command line asked for (the arguments outside `--ros-args`).
enum Mode {
    Commands { count: u64, skip_local_checks: bool },
    Stream { file: PathBuf, hz: f64 },
}

fn mode(user: &[String]) -> anyhow::Result<Mode> {
    let mut count = None;
    let (mut skip_local_checks, mut file, mut hz) = (false, None, None);
    let mut it = user.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            SKIP => skip_local_checks = true,
            "--stream" => file = Some(PathBuf::from(it.next().context("--stream needs FILE")?)),
            "--hz" => {
                let v = it.next().context("--hz needs a rate")?;
                let v: f64 = v.parse().with_context(|| format!("--hz {v:?}"))?;
                if !(v.is_finite() && v > 0.0) {
                    bail!("--hz {v}: must be a positive rate");
                }
                hz = Some(v);
            }
            n => count = Some(n.parse().with_context(|| format!("COUNT {n:?}"))?),
        }
    }
    match file {
        Some(file) => {
            if skip_local_checks || count.is_some() {
                bail!("--stream takes neither COUNT nor {SKIP}");
            }
            Ok(Mode::Stream {
                file,
                hz: hz.unwrap_or(25.0),
            })
        }
        None if hz.is_some() => bail!("--hz is for --stream"),
        None => Ok(Mode::Commands {
            count: count.unwrap_or(20),
            skip_local_checks,
        }),
    }
}

fn main() -> anyhow::Result<()> {
    let line = args::parse(std::env::args().skip(1))?;
    let mode = mode(&line.user)?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    let (count, skip_local_checks) = match mode {
        Mode::Commands {
            count,
            skip_local_checks,
        } => (count, skip_local_checks),
        Mode::Stream { file, hz } => {
            let input = Stream::read(&file)?;
            let setup = NodeSetup::new(sim_arm::node::NODE_NAME, ParamTable::new(vec![])?, &line)?;
            let ms = runtime.block_on(stream(setup, input, Duration::from_secs_f64(1.0 / hz)))?;
            println!("{}", serde_json::json!({ "contact_to_belief_ms": ms }));
            return Ok(());
        }
    };
    let setup = NodeSetup::new("belief_estimator", ParamTable::new(vec![])?, &line)?;
    let row = row(&selector::node::ENDPOINTS, TRAJECTORY_COMMAND)?;
    runtime.block_on(async {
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

/// The row of `topic` in a node's endpoint table.
fn row<'a>(table: &'a [Endpoint], topic: &str) -> anyhow::Result<&'a Endpoint> {
    table
        .iter()
        .find(|e| e.name == topic)
        .with_context(|| format!("no row for {topic}"))
}

/// The input of `--stream`: an initial estimate and batches of (command, contact) pairs.
struct Stream {
    estimate: PoseWithCovarianceStamped,
    batches: Vec<Vec<(TrajectoryCommand, ContactObservation)>>,
}

impl Stream {
    /// Reads `{"estimate": HEX, "batches": [{"pairs": [{"command": HEX, "contact": HEX}]}]}`.
    fn read(path: &Path) -> anyhow::Result<Stream> {
        let what = || format!("--stream {}", path.display());
        let text = std::fs::read_to_string(path).with_context(what)?;
        let v: serde_json::Value = serde_json::from_str(&text).with_context(what)?;
        let estimate = from_cdr(cdr(&v, "estimate")?.as_slice()).context("estimate")?;
        let mut batches = Vec::new();
        for (i, b) in v["batches"]
            .as_array()
            .context("no array \"batches\"")?
            .iter()
            .enumerate()
        {
            let mut pairs = Vec::new();
            for p in b["pairs"]
                .as_array()
                .with_context(|| format!("batch {i}: no \"pairs\""))?
            {
                let command =
                    from_cdr(&cdr(p, "command")?).with_context(|| format!("batch {i}"))?;
                let contact =
                    from_cdr(&cdr(p, "contact")?).with_context(|| format!("batch {i}"))?;
                pairs.push((command, contact));
            }
            batches.push(pairs);
        }
        if batches.iter().all(Vec::is_empty) {
            bail!("{}: no (command, contact) pair", what());
        }
        Ok(Stream { estimate, batches })
    }
}

/// The bytes of the hex string `v[key]`.
fn cdr(v: &serde_json::Value, key: &str) -> anyhow::Result<Vec<u8>> {
    let hex = v[key]
        .as_str()
        .with_context(|| format!("no string {key:?}"))?;
    if hex.len() % 2 != 0 {
        bail!("{key}: odd hex length {}", hex.len());
    }
    (0..hex.len())
        .step_by(2)
        .map(|i| {
            hex.get(i..i + 2)
                .and_then(|b| u8::from_str_radix(b, 16).ok())
                .with_context(|| format!("{key}: not hex at {i}"))
        })
        .collect()
}

/// `--stream`: publishes `input` as [`Stream`] says and returns each contact's latency (ms).
async fn stream(source: NodeSetup, input: Stream, period: Duration) -> anyhow::Result<Vec<f64>> {
    const WITHIN: Duration = Duration::from_secs(30);
    let source_ctx = participant::context_from_env(source.enclave.as_deref())?;
    let mut source = source.create(&source_ctx)?;
    let enclave = keystore::enclave(selector::node::NODE_NAME);
    let executive = args::parse(["--ros-args", "-e", &enclave].map(String::from))?;
    let executive = NodeSetup::new(
        selector::node::NODE_NAME,
        ParamTable::new(vec![])?,
        &executive,
    )?;
    let executive_ctx = participant::context_from_env(executive.enclave.as_deref())?;
    let mut executive = executive.create(&executive_ctx)?;
    let estimates = source.publisher::<PoseWithCovarianceStamped>(row(
        &sim_arm::node::ENDPOINTS,
        INITIAL_ESTIMATE,
    )?)?;
    let contacts = source
        .publisher::<ContactObservation>(row(&sim_arm::node::ENDPOINTS, CONTACT_OBSERVATION)?)?;
    let commands = executive
        .publisher::<TrajectoryCommand>(row(&selector::node::ENDPOINTS, TRAJECTORY_COMMAND)?)?;
    let belief_sub = executive.subscription::<Belief>(row(&selector::node::ENDPOINTS, BELIEF)?)?;
    let matched = wait_for_match(Duration::from_secs(60), || {
        estimates.get_subscription_count(&source.node) > 0
            && contacts.get_subscription_count(&source.node) > 0
            && commands.get_subscription_count(&executive.node) > 0
            && belief_sub.get_publisher_count(&executive.node) > 0
    })
    .await;
    if !matched {
        bail!("the belief_estimator's endpoints did not all match within 60 s");
    }
    let mut beliefs = std::pin::pin!(belief_sub.async_stream());
    // The belief that includes command `id` (0: a new prior's), and when it came.
    let mut belief_of = async |id: u64| -> anyhow::Result<Instant> {
        let wait = async {
            while let Some(r) = beliefs.next().await {
                let (b, _) = r.map_err(|e| anyhow!("reading {BELIEF}: {e:?}"))?;
                if b.command_id == id {
                    return Ok(Instant::now());
                }
            }
            bail!("the {BELIEF} stream ended")
        };
        tokio::time::timeout(WITHIN, wait)
            .await
            .with_context(|| format!("no belief of command {id} within {WITHIN:?}"))?
    };
    let mut out = Vec::new();
    for batch in &input.batches {
        source
            .publish(&estimates, INITIAL_ESTIMATE, input.estimate.clone())
            .await;
        belief_of(0).await?;
        for (command, _) in batch {
            executive
                .publish(&commands, TRAJECTORY_COMMAND, command.clone())
                .await;
        }
        tokio::time::sleep(Duration::from_millis(300)).await;
        let mut tick = tokio::time::Instant::now();
        for (_, contact) in batch {
            let t0 = Instant::now();
            source
                .publish(&contacts, CONTACT_OBSERVATION, contact.clone())
                .await;
            let t1 = belief_of(contact.command_id).await?;
            out.push((t1 - t0).as_secs_f64() * 1e3);
            tick += period;
            tokio::time::sleep_until(tick).await;
        }
    }
    eprintln!(
        "command_publisher: {} contacts timed at {:.1} Hz",
        out.len(),
        1.0 / period.as_secs_f64()
    );
    Ok(out)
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
