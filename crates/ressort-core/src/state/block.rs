//! What a kind of degree of freedom implements to be part of the [`super::State`].
//!
//! A block stores its unknowns as a few flat parts of coordinates (points: positions, then velocities) and
//! its rate as parts of the same lengths. Every operation an integrator or a solver performs on a state is
//! a block operation, so a block whose update is not a plain sum (a rigid body's unit quaternion,
//! renormalised after each combination) changes its own file and no integrator.

use crate::math::Real;

use super::NonFiniteAt;

/// One kind of degree of freedom.
pub trait Block: Clone + Default + std::fmt::Debug + PartialEq + Send + Sync {
    /// The block's time derivative.
    type Rate: Clone + Default + std::fmt::Debug + PartialEq + Send + Sync;

    /// How many flat parts the block (and its rate) has.
    const PARTS: usize;

    /// Number of elements (points, bodies).
    fn element_count(&self) -> usize;

    /// Makes room for `n` elements in `rate`; entries are left as they are (`eval` overwrites all).
    fn reserve_rate(rate: &mut Self::Rate, n: usize);

    /// Number of elements `rate` holds.
    fn rate_len(rate: &Self::Rate) -> usize;

    /// The parts in layout order, handed to `f` one by one.
    fn parts<'a>(&'a self, f: &mut dyn FnMut(&'a [Real]));

    /// The rate's parts, pairing up with [`Block::parts`].
    fn rate_parts<'a>(rate: &'a Self::Rate, f: &mut dyn FnMut(&'a [Real]));

    /// `self ← base + h Σ wᵢ rateᵢ`.
    fn combine(&mut self, base: &Self, h: Real, weights: &[Real], rates: &[&Self::Rate]);

    /// `self ← self + h·rate` (every part).
    fn advance(&mut self, h: Real, rate: &Self::Rate);

    /// The velocity-like parts only: `v ← v + h·v̇` (symplectic Euler's first half).
    fn kick(&mut self, h: Real, rate: &Self::Rate);

    /// The position-like parts only: `x ← x + h·ẋ` (symplectic Euler's second half).
    fn drift(&mut self, h: Real, rate: &Self::Rate);

    /// `‖a − b‖∞` over every coordinate; infinite when a difference is not finite.
    fn max_abs_difference(a: &Self, b: &Self) -> Real;

    /// First non-finite value.
    fn find_non_finite(&self) -> Option<NonFiniteAt>;

    /// First value whose magnitude exceeds `bound` (a finite state that has run away).
    fn find_beyond(&self, bound: Real) -> Option<NonFiniteAt>;

    /// First non-finite rate.
    fn rate_non_finite(rate: &Self::Rate) -> Option<NonFiniteAt>;

    /// Feeds every coordinate's exact bits to `feed`, in layout order.
    fn hash_into(&self, feed: &mut dyn FnMut(Real));

    /// Appends the block as checkpoint words (lengths by their bits, values exactly).
    fn encode(&self, words: &mut Vec<Real>);

    /// Reads what [`Block::encode`] wrote; `None` when the words are truncated or inconsistent.
    fn decode(words: &mut std::slice::Iter<'_, Real>) -> Option<Self>;
}

/// Appends `values` as a length word (its bits) followed by the values.
pub(crate) fn encode_reals(words: &mut Vec<Real>, values: &[Real]) {
    words.push(Real::from_bits(values.len() as u64));
    words.extend_from_slice(values);
}

/// Reads what [`encode_reals`] wrote.
pub(crate) fn decode_reals(words: &mut std::slice::Iter<'_, Real>) -> Option<Vec<Real>> {
    let n = words.next()?.to_bits() as usize;
    if n > words.len() {
        return None;
    }
    Some(words.by_ref().take(n).copied().collect())
}
