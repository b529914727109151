//! The nominal observations a predicted belief reads, indexed by reading, so that an observation
//! visits only the readings within the sensor model's cutoff of it: what the information gain
//! ([`super::info_gain`]) and the goal-directed gain ([`super::goal_info_gain`]) share.
//!
//! The readings are sorted on the first value in units of its sigma. An observation can only
//! reach readings whose Mahalanobis distance is within the cutoff, and that distance is at least
//! the first value's: they lie in a window of this order, and skipping the rest is exact, since
//! their likelihood is zero. Within the window, [`Near`] buckets on further values.

use crate::belief::{Observation, PreparedSensorModel, SensorModel};

/// `(key, item)` for each `(item, observation)`, sorted on the key: the observation's first
/// value in units of its sigma ([`Readings`]'s order).
pub(super) fn by_reading<'o>(
    sensor: &SensorModel,
    items: impl Iterator<Item = (usize, &'o Observation)>,
) -> Vec<(f64, usize)> {
    let mut order: Vec<(f64, usize)> = items.map(|(c, o)| (key(sensor, o), c)).collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    order
}

fn key(sensor: &SensorModel, o: &Observation) -> f64 {
    match (o.values().first(), sensor.sigma.first()) {
        (Some(v), Some(s)) => v / s,
        _ => 0.0,
    }
}

/// Readings in the order [`by_reading`] gives, in flat arrays, with their buckets.
pub(super) struct Readings {
    keys: Vec<f64>,
    values: Vec<f64>,
    touched: Vec<u32>,
    dims: usize,
    first_sigma: Option<f64>,
    reach: f64,
    prepared: PreparedSensorModel,
    near: Near,
}

impl Readings {
    /// Indexes `observations`, whose keys (in [`by_reading`]'s order) are `keys`.
    pub(super) fn new<'o>(
        sensor: &SensorModel,
        observations: impl Iterator<Item = &'o Observation>,
        keys: impl Iterator<Item = f64>,
    ) -> Readings {
        let dims = sensor.sigma.len();
        let keys: Vec<f64> = keys.collect();
        let mut values = Vec::with_capacity(keys.len() * dims);
        let mut touched = Vec::with_capacity(keys.len());
        for o in observations {
            values.extend_from_slice(o.values());
            touched.push(o.touched());
        }
        // A hair wider than the cutoff: the window must hold every reading the exact test keeps,
        // and `v/s - u/s` rounds differently from `(v - u)/s`.
        let reach = if dims == 0 {
            f64::INFINITY
        } else {
            sensor.cutoff * (1.0 + 1e-9) + 1e-9
        };
        let near = Near::new(&values, &touched, dims, &sensor.sigma, reach);
        Readings {
            keys,
            values,
            touched,
            dims,
            first_sigma: sensor.sigma.first().copied(),
            reach,
            prepared: sensor.prepare(),
            near,
        }
    }

    /// Calls `each(j, ln P(observed | reading j))` for every reading `j` with a non-zero
    /// likelihood, in a fixed order (bucket by bucket, each in reading order); `scratch` holds
    /// the candidates between calls.
    pub(super) fn for_each_within(
        &self,
        observed: &Observation,
        scratch: &mut Vec<u32>,
        mut each: impl FnMut(usize, f64),
    ) {
        let dims = self.dims;
        let (lo, hi) = self.window(observed);
        // The arm's readings have six values, the probe's one: with the width known at compile
        // time the distance loop is unrolled, the same operations in the same order.
        match (dims, observed.values().len() == dims) {
            (1, true) => self.visit::<1>(observed, lo..hi, &mut each),
            (6, true) => self.visit::<6>(observed, lo..hi, &mut each),
            _ => {
                for j in self.near.candidates(observed.values(), lo..hi, scratch) {
                    let ll = self.prepared.log_likelihood_parts(
                        observed.values(),
                        observed.touched(),
                        &self.values[j * dims..(j + 1) * dims],
                        self.touched[j],
                    );
                    if ll != f64::NEG_INFINITY {
                        each(j, ll);
                    }
                }
            }
        }
    }

    /// How many readings [`Readings::for_each_within`] tests for `observed` (its candidates).
    pub(super) fn candidates(&self, observed: &Observation, scratch: &mut Vec<u32>) -> usize {
        let (lo, hi) = self.window(observed);
        self.near
            .candidates(observed.values(), lo..hi, scratch)
            .count()
    }

    /// The readings whose first value lies within the cutoff of `observed`'s, as a range in
    /// reading order.
    fn window(&self, observed: &Observation) -> (usize, usize) {
        let kk = match (observed.values().first(), self.first_sigma) {
            (Some(v), Some(s)) => v / s,
            _ => 0.0,
        };
        let lo = self.keys.partition_point(|&v| v < kk - self.reach);
        let hi = self.keys.partition_point(|&v| v <= kk + self.reach);
        (lo, hi)
    }

    /// [`Readings::for_each_within`]'s loop for readings of `D` values (the caller checked the
    /// observation's width), over the same candidates in the same order as
    /// [`Near::candidates`], each bucket's readings read from its own contiguous copy: an
    /// observation's candidates lie scattered over the readings, and are read in order there.
    #[inline(always)]
    fn visit<const D: usize>(
        &self,
        observed: &Observation,
        window: std::ops::Range<usize>,
        each: &mut impl FnMut(usize, f64),
    ) {
        let Ok(values) = <&[f64; D]>::try_from(observed.values()) else {
            return;
        };
        if self.near.dims.is_empty() {
            let (from, to) = (window.start, window.end);
            self.scan(
                values,
                observed.touched(),
                window,
                &self.values[from * D..to * D],
                &self.touched[from..to],
                each,
            );
            return;
        }
        for b in self.near.neighbours(observed.values()) {
            // A bucket's members are in reading order, so those in the window are a run.
            let m = &b.members;
            let from = m.partition_point(|&j| (j as usize) < window.start);
            let to = m.partition_point(|&j| (j as usize) < window.end);
            self.scan(
                values,
                observed.touched(),
                m[from..to].iter().map(|&j| j as usize),
                &b.values[from * D..to * D],
                &b.touched[from..to],
                each,
            );
        }
    }

    /// Calls `each(j, ln P(observed | reading j))` for the readings `members` whose values are
    /// `readings` (`D` each) and flags `marks`, side by side, where the likelihood is not zero.
    #[inline(always)]
    fn scan<const D: usize>(
        &self,
        values: &[f64; D],
        touched: u32,
        members: impl Iterator<Item = usize>,
        readings: &[f64],
        marks: &[u32],
        each: &mut impl FnMut(usize, f64),
    ) {
        let (chunks, _) = readings.as_chunks::<D>();
        for ((j, reading), &mark) in members.zip(chunks).zip(marks) {
            let ll = self
                .prepared
                .log_likelihood_fixed(values, touched, reading, mark);
            if ll != f64::NEG_INFINITY {
                each(j, ll);
            }
        }
    }
}

/// The most readings [`Near`] buckets on.
const NEAR_DIMS: usize = 3;

/// The classes an observation may reach, found through buckets: the readings after the first
/// (which the window already bounds) of widest spread, in units of their sigma, at most
/// [`NEAR_DIMS`] of them and only those spread wider than the cutoff, cut into cells one cutoff
/// wide, so a class within the cutoff of an observation lies in its bucket or one beside it on
/// each axis. A window on the first reading alone admits every class that differs only in the
/// others (a trajectory ending where it always does, its fingers closed differently), and pairs
/// of classes, most of them out of reach, then dominate the cost.
struct Near {
    dims: Vec<(usize, f64)>,
    reach: f64,
    buckets: std::collections::HashMap<[i64; NEAR_DIMS], Bucket>,
}

/// The classes of one bucket of [`Near`], in class order, with copies of their readings
/// (`dims` values each) and touch flags side by side.
#[derive(Default)]
struct Bucket {
    members: Vec<u32>,
    values: Vec<f64>,
    touched: Vec<u32>,
}

impl Near {
    /// Buckets the classes whose readings are `values` (`dims` per class, flat) and whose touch
    /// flags are `touched`.
    fn new(values: &[f64], touched: &[u32], dims: usize, sigma: &[f64], reach: f64) -> Near {
        let n = values.len().checked_div(dims).unwrap_or(0);
        let mut spread: Vec<(usize, f64)> = (1..dims)
            .map(|d| {
                let z = (0..n).map(|j| values[j * dims + d] / sigma[d]);
                let (lo, hi) = z.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
                (d, hi - lo)
            })
            .collect();
        spread.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        let dims_used: Vec<(usize, f64)> = spread
            .iter()
            .take(NEAR_DIMS)
            .filter(|d| d.1 > reach)
            .map(|d| (d.0, sigma[d.0]))
            .collect();
        let mut near = Near {
            dims: dims_used,
            reach,
            buckets: Default::default(),
        };
        if near.dims.is_empty() {
            return near;
        }
        for j in 0..n {
            let reading = &values[j * dims..(j + 1) * dims];
            let b = near.buckets.entry(near.bucket(reading)).or_default();
            b.members.push(j as u32);
            b.values.extend_from_slice(reading);
            b.touched.push(touched[j]);
        }
        near
    }

    fn bucket(&self, v: &[f64]) -> [i64; NEAR_DIMS] {
        let mut b = [0; NEAR_DIMS];
        for (slot, &(d, sigma)) in b.iter_mut().zip(&self.dims) {
            *slot = (v[d] / sigma / self.reach).floor() as i64;
        }
        b
    }

    /// The classes of `window` (the window on the first reading) that share a bucket or lie in
    /// one beside that of `observed`: bucket by bucket in a fixed order, each in class order,
    /// listed in `out`; the window itself, in class order, when no reading is bucketed.
    fn candidates<'o>(
        &self,
        observed: &[f64],
        window: std::ops::Range<usize>,
        out: &'o mut Vec<u32>,
    ) -> Candidates<'o> {
        out.clear();
        if self.dims.is_empty() {
            return Candidates::Window(window);
        }
        for b in self.neighbours(observed) {
            out.extend(
                b.members
                    .iter()
                    .filter(|&&j| window.contains(&(j as usize))),
            );
        }
        Candidates::Listed(out.iter())
    }

    /// The buckets that hold `observed`'s bucket or lie beside it, in a fixed order (none when
    /// no reading is bucketed).
    fn neighbours(&self, observed: &[f64]) -> impl Iterator<Item = &Bucket> {
        let centre = self.bucket(observed);
        let used = self.dims.len();
        let count = if used == 0 {
            0
        } else {
            3usize.pow(used as u32)
        };
        (0..count).filter_map(move |i| {
            let mut b = centre;
            let mut rest = i;
            for slot in b.iter_mut().take(used) {
                *slot += (rest % 3) as i64 - 1;
                rest /= 3;
            }
            self.buckets.get(&b)
        })
    }
}

/// What [`Near::candidates`] gives: class indices.
enum Candidates<'o> {
    Window(std::ops::Range<usize>),
    Listed(std::slice::Iter<'o, u32>),
}

impl Iterator for Candidates<'_> {
    type Item = usize;

    fn next(&mut self) -> Option<usize> {
        match self {
            Candidates::Window(r) => r.next(),
            Candidates::Listed(l) => l.next().map(|&j| j as usize),
        }
    }
}
