//! The wrt_selector's work per message on the demo grid (41 x 41 x 21 cells): reading the prior's
//! `Belief` message and making the first decision of `robust-ig` (information gain of every
//! probe placed at w*), and the same for `robust` (the nominal goal probe only).

#![warn(missing_docs)]

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use wrt::belief::Delta;
use wrt::policy::SelectionParams;
use wrt::policy::{ControllerParams, Mode};
use wrt::world::Pose2;
use wrt_msgs::builtin_interfaces::Time;
use wrt_nodes::estimator::{Backend, Estimator, OutputSettings};
use wrt_nodes::replay::demo::pose_estimate;
use wrt_nodes::selector::{Selector, SelectorSettings};

fn bench(c: &mut Criterion) {
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../config/demo.toml"));
    let Backend::Probe {
        models,
        grid,
        prune_below,
    } = Backend::load("probe", path).unwrap()
    else {
        unreachable!("model probe loads the probe backend")
    };
    let mut est = Estimator::new(models.clone(), grid.clone(), prune_below, 10);
    let m = pose_estimate(Pose2::new(0.6, 0.0, 0.0), [0.03, 0.03, 0.157]);
    est.on_initial_estimate(&m).unwrap();
    let settings = OutputSettings {
        frame_id: "table".into(),
        max_markers: 0,
        marker_diameter: 0.01,
        marker_theta_height: 0.0,
    };
    let belief = est.outputs(Time::default(), &settings).unwrap().belief;
    for (name, mode) in [
        ("robust_ig", Mode::Information),
        ("goal_directed", Mode::GoalDirected),
        ("robust", Mode::Nominal),
    ] {
        let s = SelectorSettings {
            mode,
            controller: ControllerParams {
                selection: SelectionParams {
                    delta: Delta::new(0.1).unwrap(),
                    failure_penalty: 1.0,
                    goals_inform: false,
                },
                max_attempts: 10,
            },
            frame_id: "table".into(),
        };
        c.bench_function(&format!("selector/first_decision_{name}"), |b| {
            b.iter(|| {
                let mut sel = Selector::new(&models, grid.clone(), prune_below, s.clone(), 1);
                sel.on_belief(black_box(&belief), Time::default()).unwrap();
                sel.start(Time::default()).unwrap()
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
