//! The rigid-body block, the lecture's state of a solid (`SEED.md` §1): per body the centre of mass `x`, the
//! orientation as a unit quaternion `q`, the linear momentum `P` and the angular momentum `L` (world frame).
//!
//! Its rate is `(ẋ, q̇, Ṗ, L̇) = (P/M, ½ (0, ω) ⊗ q, F, τ)`. A combination `u ← u₀ + h Σ wᵢ kᵢ` is the plain sum
//! on every part followed by renormalising `q`, which keeps each Runge–Kutta scheme's order on the sphere of
//! unit quaternions (a projection after each stage, never a re-orthogonalised matrix).

use crate::math::{DQuat, DVec3, Real};

use super::block::{decode_reals, encode_reals, Block};
use super::combine::{add_scaled, combine, max_abs_difference, MAX_TERMS};
use super::{ElementKind, NonFiniteAt};

/// Centres of mass [m], orientations, linear [kg·m/s] and angular [kg·m²/s] momenta of rigid bodies.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bodies {
    pub x: Vec<DVec3>,
    pub q: Vec<DQuat>,
    pub p: Vec<DVec3>,
    pub l: Vec<DVec3>,
}

/// `ẋ` [m/s], `q̇` [1/s], `Ṗ` [N], `L̇` [N·m] of rigid bodies.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BodyRates {
    pub dx: Vec<DVec3>,
    pub dq: Vec<DQuat>,
    pub dp: Vec<DVec3>,
    pub dl: Vec<DVec3>,
}

fn reals<T: bytemuck::Pod>(values: &[T]) -> &[Real] {
    bytemuck::cast_slice(values)
}

fn reals_mut<T: bytemuck::Pod>(values: &mut [T]) -> &mut [Real] {
    bytemuck::cast_slice_mut(values)
}

/// Puts every orientation back on the unit sphere (one of length 0, which no finite step from a unit
/// quaternion produces, is left as it is).
pub fn normalize_orientations(q: &mut [DQuat]) {
    for q in q {
        let length = q.length();
        if length > 0.0 {
            *q /= length;
        }
    }
}

/// `out ← base + h Σ wₜ kₜ` for one part, `part` picking it out of each rate.
fn combine_part<T: bytemuck::Pod + Default>(
    out: &mut Vec<T>,
    base: &[T],
    h: Real,
    weights: &[Real],
    rates: &[&BodyRates],
    part: impl Fn(&BodyRates) -> &[T],
) {
    out.resize(base.len(), T::default());
    let mut k = [&[][..]; MAX_TERMS];
    for (slot, rate) in k.iter_mut().zip(rates) {
        *slot = reals(part(rate));
    }
    combine(reals_mut(out), reals(base), h, weights, &k[..rates.len().min(MAX_TERMS)]);
}

const QUANTITIES: [&str; 4] = ["position", "orientation", "momentum", "angular momentum"];
const RATE_QUANTITIES: [&str; 4] = ["velocity", "orientation rate", "force", "torque"];

/// The first element of the four parts (each 3 or 4 reals an element) for which `bad` holds.
fn first_where(
    parts: [(&[Real], usize); 4],
    names: [&'static str; 4],
    bad: impl Fn(Real) -> bool,
) -> Option<NonFiniteAt> {
    parts.iter().zip(names).find_map(|(&(values, width), quantity)| {
        values.iter().position(|&c| bad(c)).map(|i| NonFiniteAt {
            particle: i / width,
            quantity,
            kind: ElementKind::Body,
        })
    })
}

impl Bodies {
    fn widths(&self) -> [(&[Real], usize); 4] {
        [(reals(&self.x), 3), (reals(&self.q), 4), (reals(&self.p), 3), (reals(&self.l), 3)]
    }
}

impl Block for Bodies {
    type Rate = BodyRates;
    const PARTS: usize = 4;

    fn element_count(&self) -> usize {
        self.x.len()
    }

    fn reserve_rate(rate: &mut BodyRates, n: usize) {
        if rate.dx.len() != n {
            rate.dx.resize(n, DVec3::ZERO);
            rate.dq.resize(n, DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0));
            rate.dp.resize(n, DVec3::ZERO);
            rate.dl.resize(n, DVec3::ZERO);
        }
    }

    fn rate_len(rate: &BodyRates) -> usize {
        rate.dx.len()
    }

    fn parts<'a>(&'a self, f: &mut dyn FnMut(&'a [Real])) {
        f(reals(&self.x));
        f(reals(&self.q));
        f(reals(&self.p));
        f(reals(&self.l));
    }

    fn rate_parts<'a>(rate: &'a BodyRates, f: &mut dyn FnMut(&'a [Real])) {
        f(reals(&rate.dx));
        f(reals(&rate.dq));
        f(reals(&rate.dp));
        f(reals(&rate.dl));
    }

    fn combine(&mut self, base: &Bodies, h: Real, weights: &[Real], rates: &[&BodyRates]) {
        combine_part(&mut self.x, &base.x, h, weights, rates, |r| &r.dx);
        combine_part(&mut self.q, &base.q, h, weights, rates, |r| &r.dq);
        combine_part(&mut self.p, &base.p, h, weights, rates, |r| &r.dp);
        combine_part(&mut self.l, &base.l, h, weights, rates, |r| &r.dl);
        normalize_orientations(&mut self.q);
    }

    fn advance(&mut self, h: Real, rate: &BodyRates) {
        self.drift(h, rate);
        self.kick(h, rate);
    }

    fn kick(&mut self, h: Real, rate: &BodyRates) {
        add_scaled(reals_mut(&mut self.p), h, reals(&rate.dp));
        add_scaled(reals_mut(&mut self.l), h, reals(&rate.dl));
    }

    fn drift(&mut self, h: Real, rate: &BodyRates) {
        add_scaled(reals_mut(&mut self.x), h, reals(&rate.dx));
        add_scaled(reals_mut(&mut self.q), h, reals(&rate.dq));
        normalize_orientations(&mut self.q);
    }

    fn max_abs_difference(a: &Bodies, b: &Bodies) -> Real {
        let mut e: Real = 0.0;
        let (mut pa, mut pb) = (Vec::new(), Vec::new());
        a.parts(&mut |p| pa.push(p));
        b.parts(&mut |p| pb.push(p));
        for (p, q) in pa.iter().zip(&pb) {
            e = e.max(max_abs_difference(p, q));
        }
        e
    }

    fn find_non_finite(&self) -> Option<NonFiniteAt> {
        first_where(self.widths(), QUANTITIES, |c| !c.is_finite())
    }

    fn find_beyond(&self, bound: Real) -> Option<NonFiniteAt> {
        first_where(self.widths(), QUANTITIES, |c| c.abs() > bound)
    }

    fn rate_non_finite(rate: &BodyRates) -> Option<NonFiniteAt> {
        let parts = [(reals(&rate.dx), 3), (reals(&rate.dq), 4), (reals(&rate.dp), 3), (reals(&rate.dl), 3)];
        first_where(parts, RATE_QUANTITIES, |c| !c.is_finite())
    }

    fn hash_into(&self, feed: &mut dyn FnMut(Real)) {
        self.parts(&mut |part| part.iter().for_each(|&c| feed(c)));
    }

    fn encode(&self, words: &mut Vec<Real>) {
        self.parts(&mut |part| encode_reals(words, part));
    }

    fn decode(words: &mut std::slice::Iter<'_, Real>) -> Option<Bodies> {
        let vectors = |flat: Vec<Real>| {
            (flat.len() % 3 == 0).then(|| flat.chunks_exact(3).map(DVec3::from_slice).collect::<Vec<_>>())
        };
        let x = vectors(decode_reals(words)?)?;
        let q = decode_reals(words)?;
        let q: Vec<DQuat> = (q.len() % 4 == 0).then(|| q.chunks_exact(4).map(DQuat::from_slice).collect::<Vec<_>>())?;
        let p = vectors(decode_reals(words)?)?;
        let l = vectors(decode_reals(words)?)?;
        let n = x.len();
        (q.len() == n && p.len() == n && l.len() == n).then_some(Bodies { x, q, p, l })
    }
}
