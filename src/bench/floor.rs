//! The least the estimator's outputs must compute for a belief while keeping their numbers, as
//! kernels that do nothing else, so that a report can say how far the outputs are from it:
//!
//! - the entropy `H(b)` takes the natural logarithm of every mass: the standard library's, the
//!   one [`Belief::entropy`](crate::belief::Belief::entropy) uses wherever `H(b)` is needed,
//!   decisions included ([`logs`]);
//! - the pose's moments are two sums over the masses, each in cell order, the second after the
//!   first (the covariance is about the mean): two [`in_order_sum`]s;
//! - the belief message carries every cell and mass: a copy of them.
//!
//! Everything else (the most likely cell, the goal's probability, the markers, the other
//! messages' encoding) counts as free here, so the floor is a lower bound.

/// `sum ln m` over `mass`, in order: the logarithms the entropy needs, and one dependent sum.
pub fn logs(mass: &[f64]) -> f64 {
    let mut s = 0.0;
    for &m in mass {
        s += m.ln();
    }
    s
}

/// `sum m` over `mass`, in order: one chain of dependent additions, the least a sum that keeps
/// its order can take.
pub fn in_order_sum(mass: &[f64]) -> f64 {
    let mut s = 0.0;
    for &m in mass {
        s += m;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kernels_compute_what_they_say() {
        let m = [0.5, 0.25, 0.25];
        assert_eq!(in_order_sum(&m), 1.0);
        assert_eq!(logs(&m), 0.5f64.ln() + 0.25f64.ln() + 0.25f64.ln());
        assert_eq!(logs(&[]), 0.0);
    }
}
