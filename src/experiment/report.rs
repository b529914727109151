//! The text report of an experiment: what `wrt experiment` prints, whether the records come from
//! one run or from merged shards, so that both print the same bytes.

use super::{Level, TrialRecord, decision_times, summarise};
use crate::policy::ControllerKind;
use std::collections::BTreeMap;
use std::fmt::Write;

/// What a report is about: the run's identity, as its header and columns show it.
#[derive(Debug, Clone, Copy)]
pub struct ReportHeader<'a> {
    /// The object.
    pub object: &'a str,
    /// Trials per controller and level.
    pub trials: usize,
    /// Master seed.
    pub seed: u64,
    /// The levels, in column order.
    pub levels: &'a [Level],
    /// The controllers, in row order.
    pub controllers: &'a [ControllerKind],
}

/// The deterministic part of the report: header, success rates with 95 % Wilson intervals and
/// mean executions per cell, the redrawn true poses and the failure causes per controller. No
/// wall time appears in it, so equal records give equal text.
pub fn report_table(header: &ReportHeader<'_>, records: &[TrialRecord]) -> String {
    let ReportHeader {
        object,
        trials,
        seed,
        levels,
        controllers,
    } = *header;
    let summaries = summarise(records);
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(out, "{object}: {trials} trials per cell, seed {seed}");
    let _ = write!(out, "{:<14}", "controller");
    for l in levels {
        let _ = write!(out, " {:>26}", l.label());
    }
    out.push('\n');
    for c in controllers {
        let _ = write!(out, "{:<14}", c.name());
        for li in 0..levels.len() {
            match summaries
                .iter()
                .find(|s| s.controller == *c && s.level == li)
            {
                Some(s) => {
                    let _ = write!(
                        out,
                        " {:>5.1}% [{:>4.1}, {:>5.1}] ex {:>4.2}",
                        100.0 * s.rate,
                        100.0 * s.ci.0,
                        100.0 * s.ci.1,
                        s.mean_executions
                    );
                }
                None => {
                    let _ = write!(out, " {:>26}", "no trials");
                }
            }
        }
        out.push('\n');
    }
    let truncated: u64 = records.iter().map(|r| u64::from(r.truncated_draws)).sum();
    let _ = writeln!(
        out,
        "true-pose draws outside the belief grid (redrawn): {truncated} over {} trials",
        records.len()
    );
    for c in controllers {
        let mut causes: BTreeMap<&str, usize> = BTreeMap::new();
        for r in records.iter().filter(|r| r.controller == *c && !r.success) {
            *causes.entry(r.ending.name()).or_default() += 1;
        }
        let listed: Vec<String> = causes.iter().map(|(k, n)| format!("{k} {n}")).collect();
        if !listed.is_empty() {
            let _ = writeln!(out, "{:<14} failures: {}", c.name(), listed.join(", "));
        }
    }
    out
}

/// The wall-clock part of the report: median and 99th percentile decision time of every
/// controller that decided. Varies from run to run.
pub fn report_decision_times(records: &[TrialRecord]) -> String {
    let mut out = String::new();
    for t in decision_times(records) {
        let _ = writeln!(
            out,
            "{:<14} decision time: median {:.3} ms, p99 {:.3} ms over {} decisions",
            t.controller.name(),
            t.median * 1e3,
            t.p99 * 1e3,
            t.decisions
        );
    }
    out
}
