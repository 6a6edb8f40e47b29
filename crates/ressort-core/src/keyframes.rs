//! Piecewise-linear keyframes of a vector over time: emitter and pin motion.

use crate::math::{DVec3, Real};

/// Keys `(tᵢ, vᵢ)` with increasing times; linear between keys, held before the first and after the last.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Keyframes {
    keys: Vec<(Real, DVec3)>,
}

impl Keyframes {
    /// From keys in increasing time (the scene validator checks the order).
    pub fn new(keys: Vec<(Real, DVec3)>) -> Self {
        debug_assert!(keys.windows(2).all(|w| w[0].0 < w[1].0));
        Self { keys }
    }

    /// The fastest rate of change between two keys, `max |vᵢ₊₁ − vᵢ| / (tᵢ₊₁ − tᵢ)` (0 for fewer than two).
    pub fn max_rate(&self) -> Real {
        self.keys.windows(2).map(|w| (w[1].1 - w[0].1).length() / (w[1].0 - w[0].0)).fold(0.0, Real::max)
    }

    /// The keys `(tᵢ, vᵢ)`.
    pub fn keys(&self) -> &[(Real, DVec3)] {
        &self.keys
    }

    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// The value and its rate of change at `t`: `vᵢ + (t − tᵢ) (vᵢ₊₁ − vᵢ)/(tᵢ₊₁ − tᵢ)` on the key interval
    /// holding `t` (zero vector and rate with no keys; rate 0 outside the keys).
    pub fn at(&self, t: Real) -> (DVec3, DVec3) {
        let keys = &self.keys;
        let next = keys.partition_point(|&(time, _)| time <= t);
        match (next, keys.len()) {
            (_, 0) => (DVec3::ZERO, DVec3::ZERO),
            (0, _) => (keys[0].1, DVec3::ZERO),
            (k, n) if k == n => (keys[n - 1].1, DVec3::ZERO),
            (k, _) => {
                let ((t0, a), (t1, b)) = (keys[k - 1], keys[k]);
                let rate = (b - a) / (t1 - t0);
                (a + (t - t0) * rate, rate)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_interpolate_between_keys_and_hold_outside() {
        let k = Keyframes::new(vec![(1.0, DVec3::ZERO), (3.0, DVec3::new(2.0, 0.0, -4.0))]);
        assert_eq!(k.at(2.0), (DVec3::new(1.0, 0.0, -2.0), DVec3::new(1.0, 0.0, -2.0)));
        assert_eq!(k.at(0.0), (DVec3::ZERO, DVec3::ZERO));
        assert_eq!(k.at(5.0), (DVec3::new(2.0, 0.0, -4.0), DVec3::ZERO));
        assert_eq!(Keyframes::default().at(1.0), (DVec3::ZERO, DVec3::ZERO));
    }
}
