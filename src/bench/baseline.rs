//! The baseline the belief update is measured against: the least any update must do, one
//! Gaussian likelihood per cell multiplied into its mass and summed, written as a C programmer
//! would for speed and built with the same compiler settings as the library.
//!
//! It is a yardstick, not a model: it knows one continuous reading per cell, no sensor flags, no
//! cell integration, no pruning, and sums in any order. Two forms, one with the standard
//! library's `exp` per cell and one with an `exp` of four lanes that the compiler vectorises (a
//! polynomial, accurate to a few units in the last place), so that a report can say how far the
//! exact update is from each.

/// One workload of the baseline: a dense belief and one prediction per cell.
#[derive(Debug, Clone)]
pub struct GaussianPass {
    /// The predicted reading of each cell.
    pub predicted: Vec<f64>,
    /// The masses, one per cell.
    pub mass: Vec<f64>,
    /// The observed reading.
    pub observed: f64,
    /// The sensor's standard deviation.
    pub sigma: f64,
}

impl GaussianPass {
    /// `sum_i mass_i N(observed; predicted_i, sigma)` (unnormalised), with the standard library's
    /// `exp`, writing the weighted masses into `out`.
    pub fn scalar(&self, out: &mut [f64]) -> f64 {
        let k = -0.5 / (self.sigma * self.sigma);
        let mut total = 0.0;
        for ((o, &p), &m) in out.iter_mut().zip(&self.predicted).zip(&self.mass) {
            let d = self.observed - p;
            *o = m * (k * d * d).exp();
            total += *o;
        }
        total
    }

    /// [`GaussianPass::scalar`] four cells at a time with [`exp_lanes`], summed in four lanes.
    pub fn vectorised(&self, out: &mut [f64]) -> f64 {
        let k = -0.5 / (self.sigma * self.sigma);
        let mut lanes = [0.0; 4];
        let mut outs = out.chunks_exact_mut(4);
        let mut preds = self.predicted.chunks_exact(4);
        let mut masses = self.mass.chunks_exact(4);
        for ((o, p), m) in (&mut outs).zip(&mut preds).zip(&mut masses) {
            let x: [f64; 4] = std::array::from_fn(|j| {
                let d = self.observed - p[j];
                k * d * d
            });
            let e = exp_lanes(x);
            for j in 0..4 {
                o[j] = m[j] * e[j];
                lanes[j] += o[j];
            }
        }
        let mut total = lanes.iter().sum::<f64>();
        for ((o, &p), &m) in outs
            .into_remainder()
            .iter_mut()
            .zip(preds.remainder())
            .zip(masses.remainder())
        {
            let d = self.observed - p;
            *o = m * (k * d * d).exp();
            total += *o;
        }
        total
    }
}

/// `exp` of four non-positive arguments at once, each to within a few units in the last place
/// (arguments below -708 give 0), the way vector maths libraries compute it: `x = (n + k / 64)
/// ln 2 + r` with `|r| <= ln 2 / 128`, `2^(k / 64)` from a table and `e^r` by its Taylor series to
/// the 5th power (remainder below 4e-17 relative).
#[inline(always)]
pub fn exp_lanes(x: [f64; 4]) -> [f64; 4] {
    const STEPS: f64 = TABLE_LEN as f64;
    // ln 2 split in two (fdlibm's): the high part has trailing zero bits, so `m * LN2_HI` is
    // exact for the multiples of ln 2 / 64 that occur.
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000) / STEPS;
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76) / STEPS;
    const INV_LN2: f64 = std::f64::consts::LOG2_E * STEPS;
    // Adding 1.5 * 2^52 rounds to an integer in the low bits of the mantissa, without the
    // `round` call that SSE2 (the default x86-64 target) has no instruction for.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let table = &*POW2_TABLE;
    let mut e = [0.0; 4];
    // Each step is written lane by lane, so that the compiler makes vector operations of it.
    for j in 0..4 {
        let x = x[j].max(-708.0);
        let shifted = x * INV_LN2 + SHIFTER;
        let m = shifted - SHIFTER;
        let r = (x - m * LN2_HI) - m * LN2_LO;
        let bits = shifted.to_bits().wrapping_sub(SHIFTER.to_bits());
        let k = (bits & (TABLE_LEN as u64 - 1)) as usize;
        let n = (bits as i64) >> TABLE_BITS;
        let r2 = r * r;
        let p = (1.0 + r) + r2 * ((0.5 + r * (1.0 / 6.0)) + r2 * (1.0 / 24.0 + r * (1.0 / 120.0)));
        e[j] = p * table[k] * f64::from_bits(((n + 1023) as u64) << 52);
    }
    e
}

const TABLE_BITS: u32 = 6;
const TABLE_LEN: usize = 1 << TABLE_BITS;

/// `2^(k / 64)` for `k` in 0..64.
static POW2_TABLE: std::sync::LazyLock<[f64; TABLE_LEN]> =
    std::sync::LazyLock::new(|| std::array::from_fn(|k| (k as f64 / TABLE_LEN as f64).exp2()));

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_lanes_is_exp_to_a_few_ulps() {
        let mut worst = 0.0f64;
        for i in 0..200_000 {
            let x = -(i as f64) * 0.003_5;
            let want = x.exp();
            let got = exp_lanes([x, x, x, x])[0];
            if want > f64::MIN_POSITIVE {
                worst = worst.max(((got - want) / want).abs());
            } else {
                assert!(got.abs() < 1e-300, "exp({x}) = {got}");
            }
        }
        assert!(worst < 8.0 * f64::EPSILON, "worst relative error {worst:e}");
    }

    #[test]
    fn both_passes_give_the_same_weighted_masses() {
        let n = 1_003;
        let pass = GaussianPass {
            predicted: (0..n).map(|i| i as f64 * 1e-4).collect(),
            mass: (0..n).map(|i| 1.0 + (i % 7) as f64).collect(),
            observed: 0.05,
            sigma: 0.005,
        };
        let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
        let (ta, tb) = (pass.scalar(&mut a), pass.vectorised(&mut b));
        assert!(ta > 1.0);
        assert!(((ta - tb) / ta).abs() < 1e-13, "{ta} against {tb}");
        for (x, y) in a.iter().zip(&b) {
            assert!(
                (x - y).abs() <= 8.0 * f64::EPSILON * x.abs(),
                "{x} against {y}"
            );
        }
    }
}
