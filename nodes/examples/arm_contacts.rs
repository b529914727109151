//! Writes what an executive and sim_arm would send the belief_estimator on the arm backend, for
//! `tests/ros/bench_estimator_latency.py --model arm`: the initial estimate of the experiment's
//! widest prior (5 cm, 30 degrees) at the nominal pose, and for each true pose of a fixed list
//! spread over that prior, each feasible WRT of the library placed at the prior's mean with the
//! contact it makes there (noise-free), as one JSON object of CDR bytes in hex on stdout:
//!
//! ```text
//! cargo run --release -p wrt_nodes --example arm_contacts -- pitcher > /tmp/arm_contacts.json
//! ```
//!
//! The files are the shipped ones, or those of `WRT_CONFIG_DIR`; only the simulator runs (no
//! tables are needed).

#![warn(missing_docs)]

use anyhow::Context as _;
use wrt::experiment::ArmFiles;
use wrt::sim::Simulator;
use wrt::world::Pose2;
use wrt_nodes::sim_arm::simulated_exchange;

/// True poses as offsets (m, m, rad) from the nominal pose, within two standard deviations of
/// the widest prior.
const TRUTHS: [(f64, f64, f64); 6] = [
    (0.004, 0.022, -0.305),
    (-0.03, 0.01, 0.2),
    (0.02, -0.04, 0.45),
    (0.0, 0.0, 0.0),
    (-0.045, -0.02, -0.5),
    (0.035, 0.03, 0.1),
];

fn main() -> anyhow::Result<()> {
    let object = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "pitcher".to_owned());
    let parts = ArmFiles::shipped(&object)
        .load()
        .with_context(|| format!("the files of {object}"))?;
    let sim = Simulator::wam_bh8();
    let e = parts.nominal();
    let widest = parts
        .experiment
        .levels
        .last()
        .context("the experiment has no levels")?;
    let estimate =
        wrt_nodes::replay::demo::pose_estimate(e, [widest.std_xy, widest.std_xy, widest.std_theta]);
    let hex = |b: Vec<u8>| b.iter().map(|x| format!("{x:02x}")).collect::<String>();
    let mut batches = Vec::new();
    let mut id = 0;
    for (dx, dy, dt) in TRUTHS {
        let truth = Pose2::new(e.x + dx, e.y + dy, e.theta + dt);
        let mut pairs = Vec::new();
        for wrt in &parts.library.wrts {
            let Some((command, contact)) =
                simulated_exchange(&sim, &parts.scene, wrt, &e, &truth, id + 1)?
            else {
                continue;
            };
            id += 1;
            pairs.push(serde_json::json!({
                "wrt": wrt.name,
                "command": hex(wrt_msgs::to_cdr(&command)?),
                "contact": hex(wrt_msgs::to_cdr(&contact)?),
            }));
        }
        batches
            .push(serde_json::json!({ "truth": [truth.x, truth.y, truth.theta], "pairs": pairs }));
    }
    let out = serde_json::json!({
        "object": object,
        "estimate": hex(wrt_msgs::to_cdr(&estimate)?),
        "batches": batches,
    });
    println!("{out}");
    Ok(())
}
