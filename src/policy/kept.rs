//! The latest placements a [`WrtModels`](super::WrtModels) implementation keeps: what the same
//! trajectory at the same estimate finds again instead of placing anew.

use crate::world::Pose2;
use std::collections::VecDeque;
use std::sync::Mutex;

/// At most `capacity` values, each for one (trajectory, estimate), the oldest dropped first.
/// Shared across threads; a value is whatever the models would compute again for its key, so a
/// kept one and a fresh one are interchangeable.
#[derive(Debug)]
pub struct KeptPlacements<T> {
    capacity: usize,
    latest: Mutex<VecDeque<(usize, [u64; 3], T)>>,
}

impl<T: Clone> KeptPlacements<T> {
    /// Keeping at most `capacity` (0: none).
    pub fn new(capacity: usize) -> Self {
        KeptPlacements {
            capacity,
            latest: Mutex::new(VecDeque::new()),
        }
    }

    /// How many it keeps at most.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// How many it keeps now.
    pub fn len(&self) -> usize {
        self.lock().len()
    }

    /// Whether it keeps none now.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The value kept for trajectory `wrt` at `e`, else `make()`'s, kept (dropping the oldest
    /// when full). `make` runs without the lock held, so threads placing other trajectories do
    /// not wait for it.
    pub fn get_or_insert_with(&self, wrt: usize, e: &Pose2, make: impl FnOnce() -> T) -> T {
        let key = [e.x.to_bits(), e.y.to_bits(), e.theta.to_bits()];
        if let Some(v) = self.find(wrt, key) {
            return v;
        }
        let v = make();
        if self.capacity > 0 {
            let mut latest = self.lock();
            if !latest.iter().any(|(w, k, _)| *w == wrt && *k == key) {
                if latest.len() == self.capacity {
                    latest.pop_front();
                }
                latest.push_back((wrt, key, v.clone()));
            }
        }
        v
    }

    fn find(&self, wrt: usize, key: [u64; 3]) -> Option<T> {
        self.lock()
            .iter()
            .find(|(w, k, _)| *w == wrt && *k == key)
            .map(|(_, _, v)| v.clone())
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, VecDeque<(usize, [u64; 3], T)>> {
        // A poisoned lock only means another thread panicked while holding it; the list itself
        // is always whole.
        self.latest.lock().unwrap_or_else(|p| p.into_inner())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_latest_up_to_its_capacity_and_none_at_zero() {
        let at = |x: f64| Pose2::new(x, 0.0, 0.0);
        let kept = KeptPlacements::new(2);
        let mut made = 0;
        let mut get = |wrt, x| {
            kept.get_or_insert_with(wrt, &at(x), || {
                made += 1;
                (wrt, x)
            })
        };
        assert_eq!(get(0, 1.0), (0, 1.0));
        assert_eq!(get(0, 1.0), (0, 1.0));
        assert_eq!(
            get(1, 1.0),
            (1, 1.0),
            "another trajectory at the same estimate"
        );
        assert_eq!(get(0, 2.0), (0, 2.0), "the oldest goes");
        assert_eq!(get(0, 1.0), (0, 1.0));
        assert_eq!(made, 4);
        let none = KeptPlacements::new(0);
        none.get_or_insert_with(0, &at(1.0), || ());
        assert!(none.is_empty());
    }
}
