//! What the nodes accept from the wire: the one check of each incoming message type, and the
//! limits that keep what a node holds bounded.
//!
//! Every subscription decodes a message and hands it to its node's logic (`SimArm`, `Estimator`,
//! `Selector`); the logic first passes it through the check of its type here, before it looks
//! at anything else, so a refused message changes nothing. A check is only about the message
//! itself (sizes, duplicate names, lengths that must agree, finite numbers, codes in range);
//! what depends on the node's models (which joint and sensor names exist, the grid) is the
//! node's, through [`check_names`] and [`check_belief`]'s cell count.
//!
//! The refusal is a [`BadField`], whose text names the field (`joint_names has duplicate
//! "wam/elbow_pitch_joint"`); the node prefixes it with [`refused`] (the topic) and logs it as a
//! `/rosout` warning, as a [`Rejected`]. `docs/limits.md` states every bound and why.

use wrt_msgs::geometry_msgs::PoseWithCovarianceStamped;
use wrt_msgs::msg::{Belief, ContactObservation, TrajectoryCommand};
use wrt_msgs::std_msgs::Header;

/// Default of `max_array_length`: far above any real message (11 joints, 10 sensors, a few
/// dozen via-points), far below what would make a node's work or memory noticeable.
pub const DEFAULT_MAX_ARRAY_LENGTH: usize = 1000;
/// Default of `max_string_length` (bytes): ROS names and frame ids are a few dozen bytes.
pub const DEFAULT_MAX_STRING_LENGTH: usize = 256;
/// Default of `queue_depth`: the history of the reliable, volatile subscriptions (commands and
/// contacts come one per step; this is a burst of 100 steps).
pub const DEFAULT_QUEUE_DEPTH: usize = 100;

/// The sizes a node accepts in an incoming message (the parameters `max_array_length` and
/// `max_string_length`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Most elements in any array of an incoming message (names, values, via-points and each
    /// via-point's arrays); a belief's cell arrays are bounded by its grid instead.
    pub max_array_length: usize,
    /// Most bytes in any string of an incoming message (names, frame ids, the WRT name).
    pub max_string_length: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_array_length: DEFAULT_MAX_ARRAY_LENGTH,
            max_string_length: DEFAULT_MAX_STRING_LENGTH,
        }
    }
}

/// Why an incoming message was refused, naming the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BadField {
    /// An array longer than `max_array_length`.
    #[error("{field} has {len} elements, more than max_array_length = {max}")]
    TooManyElements {
        /// The field, e.g. `joint_names` or `trajectory.points[2].velocities`.
        field: String,
        /// Its length.
        len: usize,
        /// The limit.
        max: usize,
    },
    /// A string longer than `max_string_length` (its text is not repeated).
    #[error("{field} is {len} bytes long, more than max_string_length = {max}")]
    StringTooLong {
        /// The field, e.g. `wrt_name` or `sensor_names[3]`.
        field: String,
        /// Its length in bytes.
        len: usize,
        /// The limit.
        max: usize,
    },
    /// A belief with more cells than its grid has.
    #[error("{field} has {len} elements, more than the grid's {cells} cells")]
    MoreThanCells {
        /// `cell_indices` or `probabilities`.
        field: String,
        /// Its length.
        len: usize,
        /// The grid's cell count.
        cells: usize,
    },
    /// A name given twice in a name array.
    #[error("{field} has duplicate {name:?}")]
    Duplicate {
        /// The name array.
        field: String,
        /// The repeated name.
        name: String,
    },
    /// A name the node does not know.
    #[error("{field} has {name:?}, which is not one of {expected}")]
    Unknown {
        /// The name array.
        field: String,
        /// The unknown name.
        name: String,
        /// The known names, comma-separated.
        expected: String,
    },
    /// A name that must be there and is not.
    #[error("{field} has no {name:?} (expected exactly {expected})")]
    Missing {
        /// The name array.
        field: String,
        /// The missing name.
        name: String,
        /// The names it must hold, comma-separated.
        expected: String,
    },
    /// Two arrays whose lengths must agree.
    #[error("{len} {field} but {other_len} {other}")]
    Lengths {
        /// The array that sets the length.
        field: String,
        /// Its length.
        len: usize,
        /// The array that disagrees.
        other: String,
        /// Its length.
        other_len: usize,
    },
    /// A NaN or infinite number.
    #[error("{field} is {value}")]
    NotFinite {
        /// The field with its index and, where there is one, the name it belongs to:
        /// `joint_positions[0] (probe_travel)`.
        field: String,
        /// The value (`NaN`, `inf`, `-inf`).
        value: f64,
    },
    /// An enumerated code (outcome, mode) outside its constants.
    #[error("{field} {value} is not one of {allowed}")]
    Code {
        /// The field, e.g. `outcome`.
        field: String,
        /// The value received.
        value: u64,
        /// The allowed values, e.g. `0..=3`.
        allowed: &'static str,
    },
}

/// Why a message was not used; the node's state is unchanged. Its text is the `/rosout`
/// warning, usually made by [`refused`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rejected(pub String);

impl std::fmt::Display for Rejected {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The warning text of a refused message on `topic`: `refused TOPIC (what): why`.
pub fn refused(topic: &str, what: &str, why: impl std::fmt::Display) -> String {
    if what.is_empty() {
        format!("refused {topic}: {why}")
    } else {
        format!("refused {topic} ({what}): {why}")
    }
}

/// Most publishers a [`SampleGaps`] follows at once; past that it starts over (a gap that
/// spans the restart goes uncounted), so a peer creating writers without end cannot grow it.
pub const MAX_TRACKED_PUBLISHERS: usize = 1000;

/// The samples a reliable subscription dropped before the node took them, counted from the gaps
/// in each publisher's sequence numbers.
///
/// A reliable, volatile subscription holds `queue_depth` samples (RustDDS keeps max(64, depth)
/// per topic) that the node has not taken yet; when the node falls further behind, KEEP_LAST
/// drops the oldest, and DDS says nothing of it. A publisher numbers its samples 1, 2, 3, ...
/// and a reliable reader hands them over in that order, so a jump in the numbers of one
/// publisher is exactly what was dropped (or what the publisher itself no longer had to repair).
///
/// # Example
/// ```
/// let mut gaps = wrt_nodes::wire::SampleGaps::default();
/// assert_eq!(gaps.taken("rclpy", 7), 0); // the first one seen: the subscription matched late
/// assert_eq!(gaps.taken("rclpy", 8), 0);
/// assert_eq!(gaps.taken("rclpy", 12), 3); // 9, 10 and 11 never arrived
/// assert_eq!(gaps.taken("another", 1), 0);
/// ```
#[derive(Debug, Clone)]
pub struct SampleGaps<K> {
    last: std::collections::BTreeMap<K, i64>,
}

impl<K> Default for SampleGaps<K> {
    fn default() -> Self {
        SampleGaps {
            last: std::collections::BTreeMap::new(),
        }
    }
}

impl<K: Ord> SampleGaps<K> {
    /// Notes that the node took sample `sequence_number` of publisher `from`; returns how many
    /// samples of that publisher between the last one taken and this one it never got (0 for the
    /// first one seen from a publisher, and for a repeated or older number).
    pub fn taken(&mut self, from: K, sequence_number: i64) -> u64 {
        if self.last.len() >= MAX_TRACKED_PUBLISHERS && !self.last.contains_key(&from) {
            self.last.clear();
        }
        match self.last.get_mut(&from) {
            None => {
                self.last.insert(from, sequence_number);
                0
            }
            Some(last) if sequence_number > *last => {
                let lost = sequence_number - *last - 1;
                *last = sequence_number;
                u64::try_from(lost).unwrap_or(0)
            }
            Some(_) => 0,
        }
    }
}

/// The warning for `lost` messages on `topic` that the node never got, because more than its
/// `queue_depth` (`depth`) waited while it was busy; `then` says what that means for the node.
pub fn lost(topic: &str, lost: u64, depth: usize, then: &str) -> String {
    format!(
        "lost {lost} message(s) on {topic} before this one: more than queue_depth ({depth}) \
         waited while the node was busy and the oldest were dropped; {then}"
    )
}

/// The refusal of the message about `command {id}` on `topic`, saying what became of it
/// (`then`: `ignored`, `belief unchanged`).
pub fn command_rejecter(
    topic: &'static str,
    id: u64,
    then: &'static str,
) -> impl Fn(String) -> Rejected + Copy {
    move |why| {
        Rejected(refused(
            topic,
            &format!("command {id}"),
            format!("{why}; {then}"),
        ))
    }
}

fn array<T>(field: impl FnOnce() -> String, v: &[T], l: &Limits) -> Result<(), BadField> {
    if v.len() > l.max_array_length {
        return Err(BadField::TooManyElements {
            field: field(),
            len: v.len(),
            max: l.max_array_length,
        });
    }
    Ok(())
}

fn string(field: impl FnOnce() -> String, s: &str, l: &Limits) -> Result<(), BadField> {
    if s.len() > l.max_string_length {
        return Err(BadField::StringTooLong {
            field: field(),
            len: s.len(),
            max: l.max_string_length,
        });
    }
    Ok(())
}

/// A name array: its length, each name's length, no name twice.
fn names(field: &str, v: &[String], l: &Limits) -> Result<(), BadField> {
    array(|| field.to_owned(), v, l)?;
    for (i, s) in v.iter().enumerate() {
        string(|| format!("{field}[{i}]"), s, l)?;
    }
    // Lengths are bounded above, so sorting a copy of the references is cheap.
    let mut sorted: Vec<&String> = v.iter().collect();
    sorted.sort_unstable();
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        return Err(BadField::Duplicate {
            field: field.to_owned(),
            name: w[0].clone(),
        });
    }
    Ok(())
}

fn lengths(field: &str, len: usize, other: &str, other_len: usize) -> Result<(), BadField> {
    if len != other_len {
        return Err(BadField::Lengths {
            field: field.to_owned(),
            len,
            other: other.to_owned(),
            other_len,
        });
    }
    Ok(())
}

/// The first non-finite value of `values`, named `field[i]` plus ` (name)` from `names`.
fn finite(field: &str, values: &[f64], names: Option<&[String]>) -> Result<(), BadField> {
    if let Some((i, &v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        let name = names
            .and_then(|n| n.get(i))
            .map_or_else(String::new, |n| format!(" ({n})"));
        return Err(BadField::NotFinite {
            field: format!("{field}[{i}]{name}"),
            value: v,
        });
    }
    Ok(())
}

fn scalar(field: &str, v: f64) -> Result<(), BadField> {
    if !v.is_finite() {
        return Err(BadField::NotFinite {
            field: field.to_owned(),
            value: v,
        });
    }
    Ok(())
}

fn header(field: &str, h: &Header, l: &Limits) -> Result<(), BadField> {
    string(|| format!("{field}.frame_id"), &h.frame_id, l)
}

/// Checks a `ContactObservation`: every array within `max_array_length` and every name within
/// `max_string_length`; no joint or sensor named twice; as many `joint_positions` as
/// `joint_names` and as many `touched` flags and `forces` as `sensor_names`; every number
/// finite; `outcome` one of the `OUTCOME_*` constants.
///
/// # Errors
/// The first [`BadField`] found, in that order.
pub fn check_contact(m: &ContactObservation, l: &Limits) -> Result<(), BadField> {
    header("header", &m.header, l)?;
    array(|| "joint_positions".into(), &m.joint_positions, l)?;
    array(|| "touched".into(), &m.touched, l)?;
    array(|| "forces".into(), &m.forces, l)?;
    array(|| "finger_angles".into(), &m.finger_angles, l)?;
    names("joint_names", &m.joint_names, l)?;
    names("sensor_names", &m.sensor_names, l)?;
    lengths(
        "joint_names",
        m.joint_names.len(),
        "joint_positions",
        m.joint_positions.len(),
    )?;
    lengths(
        "sensor_names",
        m.sensor_names.len(),
        "touched flags",
        m.touched.len(),
    )?;
    lengths(
        "sensor_names",
        m.sensor_names.len(),
        "forces",
        m.forces.len(),
    )?;
    finite("joint_positions", &m.joint_positions, Some(&m.joint_names))?;
    finite("forces", &m.forces, Some(&m.sensor_names))?;
    finite("finger_angles", &m.finger_angles, None)?;
    if m.outcome > ContactObservation::OUTCOME_INFEASIBLE {
        return Err(BadField::Code {
            field: "outcome".into(),
            value: u64::from(m.outcome),
            allowed: "0..=3 (OUTCOME_CONTACT, _COMPLETED, _FAILED, _INFEASIBLE)",
        });
    }
    Ok(())
}

/// Checks a `TrajectoryCommand`: the strings (`wrt_name`, frame ids, joint names) within
/// `max_string_length`; `trajectory.joint_names`, `trajectory.points` and each point's arrays
/// within `max_array_length`; no joint named twice; each point with one position per joint name
/// (velocities, accelerations and efforts, when given, too); every number finite, the estimated
/// pose included. An empty trajectory passes: only the arm needs via-points.
///
/// # Errors
/// The first [`BadField`] found.
pub fn check_command(m: &TrajectoryCommand, l: &Limits) -> Result<(), BadField> {
    header("header", &m.header, l)?;
    string(|| "wrt_name".into(), &m.wrt_name, l)?;
    let t = &m.trajectory;
    header("trajectory.header", &t.header, l)?;
    array(|| "trajectory.points".into(), &t.points, l)?;
    names("trajectory.joint_names", &t.joint_names, l)?;
    let p = &m.estimated_pose;
    scalar("estimated_pose.x", p.x)?;
    scalar("estimated_pose.y", p.y)?;
    scalar("estimated_pose.theta", p.theta)?;
    let n = t.joint_names.len();
    for (k, point) in t.points.iter().enumerate() {
        for (name, values, optional) in [
            ("positions", &point.positions, false),
            ("velocities", &point.velocities, true),
            ("accelerations", &point.accelerations, true),
            ("effort", &point.effort, true),
        ] {
            let field = || format!("trajectory.points[{k}].{name}");
            array(field, values, l)?;
            if !(optional && values.is_empty()) && values.len() != n {
                return Err(BadField::Lengths {
                    field: "trajectory.joint_names".into(),
                    len: n,
                    other: field(),
                    other_len: values.len(),
                });
            }
            finite(&field(), values, Some(&t.joint_names))?;
        }
    }
    Ok(())
}

/// Checks a vision estimate's sizes (the frame id); its numbers are checked where the prior is
/// made (`prior_from_estimate`), since finiteness there goes with positive definiteness.
///
/// # Errors
/// [`BadField::StringTooLong`] for the frame id.
pub fn check_estimate(m: &PoseWithCovarianceStamped, l: &Limits) -> Result<(), BadField> {
    header("header", &m.header, l)
}

/// Checks a `Belief` on a grid of `cells` cells: the frame id within `max_string_length`,
/// `cell_indices` and `probabilities` no longer than the grid and as long as each other. Their
/// values (ascending, inside the grid, finite masses summing to 1) are checked where the belief
/// is rebuilt (`Belief::from_masses`).
///
/// # Errors
/// The first [`BadField`] found.
pub fn check_belief(m: &Belief, cells: usize, l: &Limits) -> Result<(), BadField> {
    header("header", &m.header, l)?;
    for (field, len) in [
        ("cell_indices", m.cell_indices.len()),
        ("probabilities", m.probabilities.len()),
    ] {
        if len > cells {
            return Err(BadField::MoreThanCells {
                field: field.into(),
                len,
                cells,
            });
        }
    }
    lengths(
        "cell_indices",
        m.cell_indices.len(),
        "probabilities",
        m.probabilities.len(),
    )?;
    for (field, v) in [
        ("most_likely_probability", m.most_likely_probability),
        ("entropy", m.entropy),
        ("goal_probability", m.goal_probability),
        ("failed_probability", m.failed_probability),
    ] {
        scalar(field, v)?;
    }
    Ok(())
}

/// Checks the names of a name array (already free of duplicates) against what the node knows:
/// every name is in `known` and, with `exact`, every one of `known` is there.
///
/// # Errors
/// [`BadField::Unknown`] or [`BadField::Missing`] naming `field`.
pub fn check_names(
    field: &str,
    got: &[String],
    known: &[&str],
    exact: bool,
) -> Result<(), BadField> {
    let expected = || known.join(", ");
    if let Some(name) = got.iter().find(|g| !known.contains(&g.as_str())) {
        return Err(BadField::Unknown {
            field: field.to_owned(),
            name: name.clone(),
            expected: expected(),
        });
    }
    if exact && let Some(name) = known.iter().find(|k| !got.iter().any(|g| g == *k)) {
        return Err(BadField::Missing {
            field: field.to_owned(),
            name: (*name).to_owned(),
            expected: expected(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use wrt_msgs::trajectory_msgs::JointTrajectoryPoint;

    fn contact() -> ContactObservation {
        ContactObservation {
            joint_names: vec!["a".into(), "b".into()],
            joint_positions: vec![0.1, 0.2],
            sensor_names: vec!["tip".into()],
            touched: vec![true],
            forces: vec![1.0],
            ..ContactObservation::default()
        }
    }

    /// The bug behind bench_load's "rclpy missed /wrt/belief answers" under load: the estimator
    /// fell more than queue_depth contacts behind, KEEP_LAST dropped the oldest, and nothing
    /// said so. The numbers of one publisher show exactly which were dropped.
    #[test]
    fn contacts_dropped_beyond_the_queue_depth_are_counted() {
        let mut gaps = SampleGaps::default();
        // bench_load's pattern: taken 1, then 28 (2..27 dropped), then 92, 93.
        assert_eq!(gaps.taken(1u8, 1), 0);
        assert_eq!(gaps.taken(1, 28), 26);
        assert_eq!(gaps.taken(1, 92), 63);
        assert_eq!(gaps.taken(1, 93), 0);
        // Each publisher has its own numbers; a late first sample is no loss.
        assert_eq!(gaps.taken(2, 500), 0);
        assert_eq!(gaps.taken(2, 502), 1);
        assert_eq!(gaps.taken(1, 94), 0);
        // A repeated or older number loses nothing and does not move the mark back.
        assert_eq!(gaps.taken(1, 94), 0);
        assert_eq!(gaps.taken(1, 10), 0);
        assert_eq!(gaps.taken(1, 96), 1);
        let w = lost(
            "/wrt/contact_observation",
            26,
            100,
            "their observations are not in the belief",
        );
        assert!(
            w.contains("lost 26 message(s) on /wrt/contact_observation")
                && w.contains("queue_depth (100)"),
            "{w}"
        );
    }

    #[test]
    fn sample_gaps_follow_a_bounded_number_of_publishers() {
        let mut gaps = SampleGaps::default();
        for p in 0..MAX_TRACKED_PUBLISHERS {
            assert_eq!(gaps.taken(p, 1), 0);
        }
        assert_eq!(gaps.last.len(), MAX_TRACKED_PUBLISHERS);
        // One more starts over: bounded, and the next gap of a new start is counted again.
        assert_eq!(gaps.taken(MAX_TRACKED_PUBLISHERS, 1), 0);
        assert_eq!(gaps.last.len(), 1);
        assert_eq!(gaps.taken(0, 5), 0);
        assert_eq!(gaps.taken(0, 7), 1);
    }

    #[test]
    fn a_good_contact_passes_and_each_fault_names_its_field() {
        let l = Limits::default();
        check_contact(&contact(), &l).unwrap();
        type Spoil = Box<dyn Fn(&mut ContactObservation)>;
        let cases: Vec<(Spoil, &str)> = vec![
            (
                Box::new(|m| m.joint_names[1] = "a".into()),
                "joint_names has duplicate \"a\"",
            ),
            (
                Box::new(|m| {
                    m.sensor_names.push("tip".into());
                    m.touched.push(false);
                    m.forces.push(0.0);
                }),
                "sensor_names has duplicate \"tip\"",
            ),
            (
                Box::new(|m| m.forces = vec![0.0; 1001]),
                "forces has 1001 elements, more than max_array_length = 1000",
            ),
            (
                Box::new(|m| m.joint_names[0] = "x".repeat(300)),
                "joint_names[0] is 300 bytes long, more than max_string_length = 256",
            ),
            (
                Box::new(|m| m.header.frame_id = "f".repeat(257)),
                "header.frame_id is 257 bytes long",
            ),
            (Box::new(|m| m.outcome = 4), "outcome 4 is not one of 0..=3"),
            (
                Box::new(|m| m.joint_positions[1] = f64::NEG_INFINITY),
                "joint_positions[1] (b) is -inf",
            ),
            (
                Box::new(|m| m.touched.clear()),
                "1 sensor_names but 0 touched flags",
            ),
        ];
        for (edit, needle) in cases {
            let mut m = contact();
            edit(&mut m);
            let e = check_contact(&m, &l).unwrap_err().to_string();
            assert!(e.contains(needle), "{e} lacks {needle}");
        }
    }

    #[test]
    fn limits_are_the_parameters_not_constants() {
        let tight = Limits {
            max_array_length: 1,
            max_string_length: 1,
        };
        let e = check_contact(&contact(), &tight).unwrap_err();
        assert!(matches!(e, BadField::TooManyElements { max: 1, .. }), "{e}");
        let mut m = contact();
        m.joint_names.truncate(1);
        m.joint_positions.truncate(1);
        m.sensor_names[0] = "ab".into();
        let e = check_contact(&m, &tight).unwrap_err().to_string();
        assert!(e.starts_with("sensor_names[0] is 2 bytes"), "{e}");
    }

    #[test]
    fn commands_are_checked_point_by_point() {
        let l = Limits::default();
        let point = |p: Vec<f64>| JointTrajectoryPoint {
            positions: p,
            ..JointTrajectoryPoint::default()
        };
        let mut m = TrajectoryCommand::default();
        check_command(&m, &l).unwrap();
        m.trajectory.joint_names = vec!["a".into(), "b".into()];
        m.trajectory.points = vec![point(vec![0.0, 1.0]), point(vec![0.0, 1.0])];
        check_command(&m, &l).unwrap();
        let mut bad = m.clone();
        bad.trajectory.points[1].velocities = vec![1.0];
        let e = check_command(&bad, &l).unwrap_err().to_string();
        assert_eq!(
            e,
            "2 trajectory.joint_names but 1 trajectory.points[1].velocities"
        );
        let mut bad = m.clone();
        bad.trajectory.points[1].positions[1] = f64::NAN;
        let e = check_command(&bad, &l).unwrap_err().to_string();
        assert_eq!(e, "trajectory.points[1].positions[1] (b) is NaN");
        let mut bad = m.clone();
        bad.trajectory.joint_names[1] = "a".into();
        let e = check_command(&bad, &l).unwrap_err().to_string();
        assert_eq!(e, "trajectory.joint_names has duplicate \"a\"");
        let mut bad = m.clone();
        bad.estimated_pose.theta = f64::INFINITY;
        let e = check_command(&bad, &l).unwrap_err().to_string();
        assert_eq!(e, "estimated_pose.theta is inf");
        let mut bad = m.clone();
        bad.trajectory.points = vec![point(vec![0.0, 1.0]); 1001];
        let e = check_command(&bad, &l).unwrap_err().to_string();
        assert!(e.starts_with("trajectory.points has 1001 elements"), "{e}");
        let mut bad = m;
        bad.wrt_name = "w".repeat(10_000);
        let e = check_command(&bad, &l).unwrap_err().to_string();
        assert!(e.starts_with("wrt_name is 10000 bytes long"), "{e}");
    }

    #[test]
    fn beliefs_are_bounded_by_their_grid() {
        let l = Limits::default();
        let mut m = Belief {
            cell_indices: vec![0, 1],
            probabilities: vec![0.5, 0.5],
            ..Belief::default()
        };
        check_belief(&m, 2, &l).unwrap();
        let e = check_belief(&m, 1, &l).unwrap_err().to_string();
        assert_eq!(
            e,
            "cell_indices has 2 elements, more than the grid's 1 cells"
        );
        m.probabilities.pop();
        let e = check_belief(&m, 2, &l).unwrap_err().to_string();
        assert_eq!(e, "2 cell_indices but 1 probabilities");
        m.probabilities.push(0.5);
        m.entropy = f64::NAN;
        let e = check_belief(&m, 2, &l).unwrap_err().to_string();
        assert_eq!(e, "entropy is NaN");
    }

    #[test]
    fn names_are_checked_against_what_the_node_knows() {
        let got = vec!["a".to_owned(), "c".to_owned()];
        check_names("joint_names", &got, &["a", "c", "d"], false).unwrap();
        let e = check_names("joint_names", &got, &["a", "c", "d"], true).unwrap_err();
        assert_eq!(
            e.to_string(),
            "joint_names has no \"d\" (expected exactly a, c, d)"
        );
        let e = check_names("sensor_names", &got, &["a"], false).unwrap_err();
        assert_eq!(
            e.to_string(),
            "sensor_names has \"c\", which is not one of a"
        );
        assert_eq!(
            refused("/t", "command 3", &e),
            "refused /t (command 3): sensor_names has \"c\", which is not one of a"
        );
    }
}
