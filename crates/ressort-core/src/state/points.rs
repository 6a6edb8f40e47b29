//! The point-mass block: a position and a velocity per point, as one flat array each.

use crate::math::{DVec3, Real};

use super::block::{decode_reals, encode_reals, Block};
use super::combine::{add_scaled, combine, max_abs_difference};
use super::{flat, flat_mut, NonFiniteAt};

/// Positions [m] and velocities [m/s] of point masses.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Points {
    pub x: Vec<DVec3>,
    pub v: Vec<DVec3>,
}

/// `dx/dt` [m/s] and `dv/dt` [m/s²] of points.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointRates {
    pub dx: Vec<DVec3>,
    pub dv: Vec<DVec3>,
}

fn first_non_finite(values: &[DVec3]) -> Option<usize> {
    values.iter().position(|v| !v.is_finite())
}

impl Block for Points {
    type Rate = PointRates;
    const PARTS: usize = 2;

    fn element_count(&self) -> usize {
        self.x.len()
    }

    fn reserve_rate(rate: &mut PointRates, n: usize) {
        if rate.dx.len() != n || rate.dv.len() != n {
            rate.dx.resize(n, DVec3::ZERO);
            rate.dv.resize(n, DVec3::ZERO);
        }
    }

    fn rate_len(rate: &PointRates) -> usize {
        rate.dx.len()
    }

    fn parts<'a>(&'a self, f: &mut dyn FnMut(&'a [Real])) {
        f(flat(&self.x));
        f(flat(&self.v));
    }

    fn rate_parts<'a>(rate: &'a PointRates, f: &mut dyn FnMut(&'a [Real])) {
        f(flat(&rate.dx));
        f(flat(&rate.dv));
    }

    fn combine(&mut self, base: &Points, h: Real, weights: &[Real], rates: &[&PointRates]) {
        let n = base.element_count();
        self.x.resize(n, DVec3::ZERO);
        self.v.resize(n, DVec3::ZERO);
        let mut k = [&[][..]; super::combine::MAX_TERMS];
        for (slot, rate) in k.iter_mut().zip(rates) {
            *slot = flat(&rate.dx);
        }
        combine(flat_mut(&mut self.x), flat(&base.x), h, weights, &k[..rates.len().min(k.len())]);
        for (slot, rate) in k.iter_mut().zip(rates) {
            *slot = flat(&rate.dv);
        }
        combine(flat_mut(&mut self.v), flat(&base.v), h, weights, &k[..rates.len().min(k.len())]);
    }

    fn advance(&mut self, h: Real, rate: &PointRates) {
        self.drift(h, rate);
        self.kick(h, rate);
    }

    fn kick(&mut self, h: Real, rate: &PointRates) {
        add_scaled(flat_mut(&mut self.v), h, flat(&rate.dv));
    }

    fn drift(&mut self, h: Real, rate: &PointRates) {
        add_scaled(flat_mut(&mut self.x), h, flat(&rate.dx));
    }

    fn max_abs_difference(a: &Points, b: &Points) -> Real {
        max_abs_difference(flat(&a.x), flat(&b.x)).max(max_abs_difference(flat(&a.v), flat(&b.v)))
    }

    fn find_non_finite(&self) -> Option<NonFiniteAt> {
        first_non_finite(&self.x)
            .map(|particle| NonFiniteAt::point(particle, "position"))
            .or_else(|| first_non_finite(&self.v).map(|particle| NonFiniteAt::point(particle, "velocity")))
    }

    fn find_beyond(&self, bound: Real) -> Option<NonFiniteAt> {
        let beyond = |values: &[DVec3]| values.iter().position(|v| v.abs().max_element() > bound);
        beyond(&self.x)
            .map(|particle| NonFiniteAt::point(particle, "position"))
            .or_else(|| beyond(&self.v).map(|particle| NonFiniteAt::point(particle, "velocity")))
    }

    fn rate_non_finite(rate: &PointRates) -> Option<NonFiniteAt> {
        first_non_finite(&rate.dx)
            .map(|particle| NonFiniteAt::point(particle, "position rate"))
            .or_else(|| first_non_finite(&rate.dv).map(|particle| NonFiniteAt::point(particle, "acceleration")))
    }

    fn hash_into(&self, feed: &mut dyn FnMut(Real)) {
        for &c in flat(&self.x).iter().chain(flat(&self.v)) {
            feed(c);
        }
    }

    fn encode(&self, words: &mut Vec<Real>) {
        encode_reals(words, flat(&self.x));
        encode_reals(words, flat(&self.v));
    }

    fn decode(words: &mut std::slice::Iter<'_, Real>) -> Option<Points> {
        let points = |flat: Vec<Real>| {
            (flat.len() % 3 == 0).then(|| flat.chunks_exact(3).map(DVec3::from_slice).collect::<Vec<_>>())
        };
        let x = points(decode_reals(words)?)?;
        let v = points(decode_reals(words)?)?;
        (x.len() == v.len()).then_some(Points { x, v })
    }
}
