//! The per-step table `wrt_replay` prints.

use super::{ReplayRow, Verdict, cell_text};

/// The table's header line; [`row`] lines line up under it.
pub const TABLE_HEADER: &str =
    " step  log time (s)  kind      command  ML cell rec  ML cell rep   max |dp|  verdict";

/// One step as a table line; `start` is the log time (ns) the time column counts from (the
/// bag's first message).
///
/// # Example
/// ```
/// use wrt_nodes::replay::{ReplayRow, RowKind, Verdict, row};
/// let s = ReplayRow {
///     index: 3, log_time: Some(2_500_000_000), kind: RowKind::Contact, command_id: Some(1),
///     recorded_cell: Some(17), replayed_cell: Some(17), max_dp: Some(0.0), verdict: Verdict::Match,
/// };
/// let line = row(&s, 1_000_000_000);
/// assert!(line.contains("1.500000") && line.contains("contact") && line.ends_with("ok"));
/// ```
pub fn row(step: &ReplayRow, start: u64) -> String {
    let time = step.log_time.map_or_else(
        || "-".to_owned(),
        |t| format!("{:.6}", t.saturating_sub(start) as f64 * 1e-9),
    );
    let command = step
        .command_id
        .map_or_else(|| "-".to_owned(), |c| c.to_string());
    let dp = step
        .max_dp
        .map_or_else(|| "-".to_owned(), |d| format!("{d:.3e}"));
    format!(
        "{:>5}  {:>12}  {:<8}  {:>7}  {:>11}  {:>11}  {:>9}  {}",
        step.index,
        time,
        step.kind.name(),
        command,
        cell_text(step.recorded_cell),
        cell_text(step.replayed_cell),
        dp,
        verdict_text(&step.verdict)
    )
}

fn verdict_text(v: &Verdict) -> String {
    match v {
        Verdict::Match => "ok".into(),
        Verdict::Stored => "stored".into(),
        Verdict::Refused(why) => format!("refused ({why})"),
        Verdict::NotRun => "not run".into(),
        Verdict::Skipped => "skipped (logged before the first initial estimate)".into(),
        Verdict::Mismatch(what) => format!("MISMATCH: {what}"),
    }
}
