//! A quantity over a particle's life: piecewise-linear keys over the normalised age `s = age / lifetime`
//! in `[0, 1]` (Reeves' colour and size "rates of change", generalised to any number of keys).

use crate::math::Real;

/// Keys `(sᵢ, valueᵢ)` with `0 ≤ s₀ < s₁ < … ≤ 1`; constant before the first and after the last key.
#[derive(Clone, Debug, PartialEq)]
pub struct Ramp<const N: usize> {
    keys: Vec<(Real, [Real; N])>,
}

/// Why keys do not make a ramp.
#[derive(Clone, Debug, PartialEq)]
pub enum RampError {
    NoKeys,
    /// Key `index` has a position outside `[0, 1]` or not after the previous key.
    Position {
        index: usize,
        position: Real,
    },
    /// Key `index` has a non-finite value.
    NonFinite {
        index: usize,
    },
}

impl<const N: usize> Ramp<N> {
    /// The same value all life long.
    pub fn constant(value: [Real; N]) -> Self {
        Self { keys: vec![(0.0, value)] }
    }

    /// From `start` at birth to `end` at death.
    pub fn linear(start: [Real; N], end: [Real; N]) -> Self {
        Self { keys: vec![(0.0, start), (1.0, end)] }
    }

    /// From keys in increasing position.
    pub fn from_keys(keys: Vec<(Real, [Real; N])>) -> Result<Self, RampError> {
        if keys.is_empty() {
            return Err(RampError::NoKeys);
        }
        for (index, &(position, value)) in keys.iter().enumerate() {
            let after_previous = index == 0 || position > keys[index - 1].0;
            if !((0.0..=1.0).contains(&position) && after_previous) {
                return Err(RampError::Position { index, position });
            }
            if !value.iter().all(|v| v.is_finite()) {
                return Err(RampError::NonFinite { index });
            }
        }
        Ok(Self { keys })
    }

    pub fn keys(&self) -> &[(Real, [Real; N])] {
        &self.keys
    }

    /// The value at normalised age `s`: `vᵢ + (s − sᵢ)/(sᵢ₊₁ − sᵢ) · (vᵢ₊₁ − vᵢ)` on the key interval holding `s`.
    pub fn at(&self, s: Real) -> [Real; N] {
        let next = self.keys.partition_point(|&(p, _)| p <= s);
        if next == 0 {
            return self.keys[0].1;
        }
        if next == self.keys.len() {
            return self.keys[next - 1].1;
        }
        let ((s0, a), (s1, b)) = (self.keys[next - 1], self.keys[next]);
        let w = (s - s0) / (s1 - s0);
        std::array::from_fn(|k| a[k] + w * (b[k] - a[k]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ramps_interpolate_and_clamp() {
        let r = Ramp::linear([1.0, 0.0], [0.0, 2.0]);
        assert_eq!(r.at(0.25), [0.75, 0.5]);
        assert_eq!(r.at(-1.0), [1.0, 0.0]);
        assert_eq!(r.at(2.0), [0.0, 2.0]);
    }

    #[test]
    fn multi_key_ramps_pass_through_every_key() {
        let r = Ramp::from_keys(vec![(0.0, [0.0]), (0.5, [10.0]), (1.0, [4.0])]).unwrap();
        assert_eq!(r.at(0.5), [10.0]);
        assert_eq!(r.at(0.75), [7.0]);
        assert_eq!(r.at(0.25), [5.0]);
    }

    #[test]
    fn keys_out_of_order_or_range_are_refused() {
        assert_eq!(
            Ramp::from_keys(vec![(0.5, [0.0]), (0.5, [1.0])]),
            Err(RampError::Position { index: 1, position: 0.5 })
        );
        assert_eq!(Ramp::<1>::from_keys(vec![(1.5, [0.0])]), Err(RampError::Position { index: 0, position: 1.5 }));
        assert_eq!(Ramp::<1>::from_keys(vec![]), Err(RampError::NoKeys));
    }
}
