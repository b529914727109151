//! The text report of an experiment: what `wrt experiment` prints, whether the records come from
//! one run or from merged shards, so that both print the same bytes.

use super::{Level, TrialRecord, decision_times, summarise};
use crate::policy::{ControllerKind, updates_belief};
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
/// mean executions per cell, the true poses off the belief grid (and how those trials ended), the
/// belief mass beyond the tables and the failure causes per controller. No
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
    let cell = |c: ControllerKind, li: usize| {
        summaries
            .iter()
            .find(|s| s.controller == c && s.level == li)
    };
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
            match cell(*c, li) {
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
    // Every controller of a level runs the same true poses: the first one's cells give the counts.
    if let Some(&first) = controllers.first() {
        let counts: Vec<String> = levels
            .iter()
            .enumerate()
            .map(|(li, l)| {
                let n = cell(first, li).map_or(0, |s| s.off_grid);
                format!("{} {n}", l.label())
            })
            .collect();
        let _ = writeln!(
            out,
            "true poses off the belief grid (run and scored like the others): {} of {trials} per level",
            counts.join(", "),
        );
    }
    if summaries.iter().any(|s| s.off_grid > 0) {
        for &c in controllers {
            let cells: Vec<String> = (0..levels.len())
                .map(|li| {
                    cell(c, li).map_or("-".to_owned(), |s| {
                        format!("{}/{}", s.off_grid_successes, s.off_grid)
                    })
                })
                .collect();
            let _ = writeln!(
                out,
                "{:<14} successes off the grid: {}",
                c.name(),
                cells.join(", ")
            );
        }
    }
    for line in uncovered_summary(controllers, records) {
        let _ = writeln!(out, "{line}");
    }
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

/// Per controller that updates a belief with its readings ([`updates_belief`]: the robust ones
/// and the lookahead): how many of its decisions placed a trajectory where some of the belief's
/// mass lay beyond the trajectory's table, and how much mass that was. The others never update
/// a belief, so what their prior holds beyond the tables changes nothing.
fn uncovered_summary(controllers: &[ControllerKind], records: &[TrialRecord]) -> Vec<String> {
    let mut lines = Vec::new();
    for &c in controllers.iter().filter(|&&c| updates_belief(c)) {
        let u: Vec<f64> = records
            .iter()
            .filter(|r| r.controller == c)
            .flat_map(|r| r.uncovered.iter().copied())
            .collect();
        if u.is_empty() {
            continue;
        }
        let touched = u.iter().filter(|&&m| m > 0.0).count();
        let max = u.iter().copied().fold(0.0, f64::max);
        let mean = u.iter().sum::<f64>() / u.len() as f64;
        lines.push(format!(
            "{:<14} mass beyond the tables: {touched} of {} decisions, mean {mean:.2e}, max {max:.2e}",
            c.name(),
            u.len()
        ));
    }
    lines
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
