//! Success rates with 95 % confidence intervals, per controller and level.

use super::TrialRecord;
use crate::policy::ControllerKind;
use serde::Serialize;

/// z for a two-sided 95 % interval.
const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval for `successes` out of `n` at 95 %: better behaved than the normal
/// approximation near 0 and 1, which is where the interesting controllers live.
pub fn wilson_interval(successes: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (successes as f64, n as f64);
    let p = k / n;
    let z2 = Z95 * Z95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The results of one controller at one level.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Controller.
    pub controller: ControllerKind,
    /// Level index.
    pub level: usize,
    /// Trials.
    pub trials: usize,
    /// Successful trials.
    pub successes: usize,
    /// Trials whose true pose lies off the belief grid (counted in `trials` like the others).
    pub off_grid: usize,
    /// Successful trials among those off the grid.
    pub off_grid_successes: usize,
    /// Success rate.
    pub rate: f64,
    /// 95 % Wilson interval of the rate.
    pub ci: (f64, f64),
    /// Mean number of trajectories executed.
    pub mean_executions: f64,
    /// Mean number of information trajectories executed.
    pub mean_information_actions: f64,
}

/// Summaries in (controller, level) order of first appearance.
pub fn summarise(records: &[TrialRecord]) -> Vec<Summary> {
    let mut keys: Vec<(ControllerKind, usize)> = Vec::new();
    for r in records {
        if !keys.contains(&(r.controller, r.level)) {
            keys.push((r.controller, r.level));
        }
    }
    keys.sort_by_key(|&(c, l)| (c as usize, l));
    keys.into_iter()
        .map(|(controller, level)| {
            let rs: Vec<&TrialRecord> = records
                .iter()
                .filter(|r| r.controller == controller && r.level == level)
                .collect();
            let n = rs.len();
            let successes = rs.iter().filter(|r| r.success).count();
            let off_grid = rs.iter().filter(|r| !r.on_grid).count();
            let off_grid_successes = rs.iter().filter(|r| !r.on_grid && r.success).count();
            let mean = |f: fn(&TrialRecord) -> usize| {
                rs.iter().map(|r| f(r) as f64).sum::<f64>() / n as f64
            };
            Summary {
                controller,
                level,
                trials: n,
                successes,
                off_grid,
                off_grid_successes,
                rate: successes as f64 / n as f64,
                ci: wilson_interval(successes, n),
                mean_executions: mean(|r| r.executions),
                mean_information_actions: mean(|r| r.information_actions),
            }
        })
        .collect()
}

/// The wall times of one controller's decisions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DecisionTimes {
    /// Controller.
    pub controller: ControllerKind,
    /// Decisions timed, over every level and trial.
    pub decisions: usize,
    /// Median decision time, seconds.
    pub median: f64,
    /// 99th percentile decision time, seconds.
    pub p99: f64,
}

/// The decision times of every controller that made a decision, in controller order; quantiles
/// by nearest rank.
pub fn decision_times(records: &[TrialRecord]) -> Vec<DecisionTimes> {
    let mut controllers: Vec<ControllerKind> = Vec::new();
    for r in records {
        if !controllers.contains(&r.controller) {
            controllers.push(r.controller);
        }
    }
    controllers.sort_by_key(|&c| c as usize);
    controllers
        .into_iter()
        .filter_map(|controller| {
            let times = sorted_decision_seconds(records, controller);
            Some(DecisionTimes {
                controller,
                decisions: times.len(),
                median: nearest_rank(&times, 0.5)?,
                p99: nearest_rank(&times, 0.99)?,
            })
        })
        .collect()
}

/// Every decision time of `controller`'s trials, sorted.
pub fn sorted_decision_seconds(records: &[TrialRecord], controller: ControllerKind) -> Vec<f64> {
    let mut d: Vec<f64> = records
        .iter()
        .filter(|r| r.controller == controller)
        .flat_map(|r| r.decide_seconds.iter().copied())
        .collect();
    d.sort_by(f64::total_cmp);
    d
}

/// The `p` quantile (in [0, 1]) of sorted `v`, by nearest rank; `None` when `v` is empty.
pub fn nearest_rank(v: &[f64], p: f64) -> Option<f64> {
    let last = v.len().checked_sub(1)?;
    v.get((last as f64 * p.clamp(0.0, 1.0)).round() as usize)
        .copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_published_values() {
        // 81 of 263 (Wilson 1927 style worked example): 0.2553 .. 0.3662 at 95 %
        let (lo, hi) = wilson_interval(81, 263);
        assert!(
            (lo - 0.2553).abs() < 5e-4 && (hi - 0.3662).abs() < 5e-4,
            "{lo} {hi}"
        );
        let (lo, hi) = wilson_interval(0, 100);
        assert!(lo.abs() < 1e-12 && (hi - 0.0370).abs() < 5e-4, "{lo} {hi}");
        let (lo, hi) = wilson_interval(100, 100);
        assert!(
            (hi - 1.0).abs() < 1e-12 && (lo - 0.9630).abs() < 5e-4,
            "{lo} {hi}"
        );
    }
}
