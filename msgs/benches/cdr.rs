//! CDR encoding and decoding of the messages wrt publishes at rate: a sparse belief, a joint
//! state, and a belief visualisation.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use wrt_msgs::msg::Belief;
use wrt_msgs::sensor_msgs::JointState;
use wrt_msgs::visualization_msgs::{Marker, MarkerArray};
use wrt_msgs::{from_cdr, sample::sample, to_cdr};

/// A belief with mass on 4096 cells: the sparse support of a mid-run belief on a 21x41x17 grid.
fn belief() -> Belief {
    let n = 4096u32;
    Belief {
        cell_indices: (0..n).map(|i| i * 3).collect(),
        probabilities: (0..n).map(|_| 1.0 / f64::from(n)).collect(),
        ..sample()
    }
}

/// One sphere-list marker per theta layer (17), 256 points each.
fn markers() -> MarkerArray {
    let m: Marker = sample();
    MarkerArray {
        markers: (0..17)
            .map(|i| Marker {
                id: i,
                points: (0..256).map(|_| m.points[0].clone()).collect(),
                ..m.clone()
            })
            .collect(),
    }
}

fn bench(c: &mut Criterion) {
    let b = belief();
    let j: JointState = sample();
    let ma = markers();
    let bb = to_cdr(&b).unwrap();
    let jb = to_cdr(&j).unwrap();
    let mb = to_cdr(&ma).unwrap();
    let mut g = c.benchmark_group("cdr");
    g.bench_function("encode_belief_4096", |x| {
        x.iter(|| to_cdr(black_box(&b)).unwrap())
    });
    g.bench_function("decode_belief_4096", |x| {
        x.iter(|| from_cdr::<Belief>(black_box(&bb)).unwrap())
    });
    g.bench_function("encode_joint_state", |x| {
        x.iter(|| to_cdr(black_box(&j)).unwrap())
    });
    g.bench_function("decode_joint_state", |x| {
        x.iter(|| from_cdr::<JointState>(black_box(&jb)).unwrap())
    });
    g.bench_function("encode_marker_array_17x256", |x| {
        x.iter(|| to_cdr(black_box(&ma)).unwrap())
    });
    g.bench_function("decode_marker_array_17x256", |x| {
        x.iter(|| from_cdr::<MarkerArray>(black_box(&mb)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
