//! Forward-mode automatic differentiation with twelve partial derivatives: the Hessian of a stencil's
//! energy over its four points, as the derivative of its analytic gradient (exact to rounding, where a
//! finite difference is exact only to its step).

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A value and its derivatives with respect to twelve inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual12 {
    pub value: f64,
    pub d: [f64; 12],
}

impl Dual12 {
    pub fn constant(value: f64) -> Self {
        Self { value, d: [0.0; 12] }
    }

    /// Input number `k` of the twelve, at `value`.
    pub fn input(value: f64, k: usize) -> Self {
        let mut d = [0.0; 12];
        d[k] = 1.0;
        Self { value, d }
    }

    fn map(self, value: f64, slope: f64) -> Self {
        Self { value, d: self.d.map(|x| slope * x) }
    }

    pub fn sqrt(self) -> Self {
        let r = self.value.sqrt();
        self.map(r, 0.5 / r)
    }

    /// `atan2(y, x)`: `d = (x dy − y dx) / (x² + y²)`.
    pub fn atan2(y: Self, x: Self) -> Self {
        let r2 = x.value * x.value + y.value * y.value;
        let d = std::array::from_fn(|k| (x.value * y.d[k] - y.value * x.d[k]) / r2);
        Self { value: y.value.atan2(x.value), d }
    }
}

impl Add for Dual12 {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self { value: self.value + o.value, d: std::array::from_fn(|k| self.d[k] + o.d[k]) }
    }
}

impl Sub for Dual12 {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self { value: self.value - o.value, d: std::array::from_fn(|k| self.d[k] - o.d[k]) }
    }
}

// The product and quotient rules use the other operations by design.
#[allow(clippy::suspicious_arithmetic_impl)]
impl Mul for Dual12 {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self { value: self.value * o.value, d: std::array::from_fn(|k| self.d[k] * o.value + self.value * o.d[k]) }
    }
}

#[allow(clippy::suspicious_arithmetic_impl)]
impl Div for Dual12 {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let q = self.value / o.value;
        Self { value: q, d: std::array::from_fn(|k| (self.d[k] - q * o.d[k]) / o.value) }
    }
}

impl Neg for Dual12 {
    type Output = Self;
    fn neg(self) -> Self {
        self.map(-self.value, -1.0)
    }
}

/// What the stencil kernels need of a number: plain `f64` for forces, [`Dual12`] for their derivatives.
pub trait Scalar:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    fn from_f64(value: f64) -> Self;
    fn value(self) -> f64;
    fn sqrt(self) -> Self;
    fn atan2(y: Self, x: Self) -> Self;
}

impl Scalar for f64 {
    fn from_f64(value: f64) -> Self {
        value
    }
    fn value(self) -> f64 {
        self
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn atan2(y: Self, x: Self) -> Self {
        f64::atan2(y, x)
    }
}

impl Scalar for Dual12 {
    fn from_f64(value: f64) -> Self {
        Self::constant(value)
    }
    fn value(self) -> f64 {
        self.value
    }
    fn sqrt(self) -> Self {
        Dual12::sqrt(self)
    }
    fn atan2(y: Self, x: Self) -> Self {
        Dual12::atan2(y, x)
    }
}

/// A 3-vector of any [`Scalar`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vec3<T>(pub [T; 3]);

impl<T: Scalar> Vec3<T> {
    pub fn dot(self, o: Self) -> T {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }

    pub fn cross(self, o: Self) -> Self {
        let [a, b, c] = self.0;
        let [x, y, z] = o.0;
        Vec3([b * z - c * y, c * x - a * z, a * y - b * x])
    }

    pub fn scale(self, s: T) -> Self {
        Vec3(self.0.map(|c| c * s))
    }
}

impl<T: Scalar> Add for Vec3<T> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Vec3(std::array::from_fn(|i| self.0[i] + o.0[i]))
    }
}

impl<T: Scalar> Sub for Vec3<T> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Vec3(std::array::from_fn(|i| self.0[i] - o.0[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_of_a_composite_function_match_the_closed_form() {
        // f(a, b) = atan2(a b, sqrt(a² + 1)) / (a − b): its partials by hand at (0.7, −0.4).
        let (a, b) = (Dual12::input(0.7, 0), Dual12::input(-0.4, 1));
        let one = Dual12::constant(1.0);
        let f = Dual12::atan2(a * b, (a * a + one).sqrt()) / (a - b);
        let g = |a: f64, b: f64| f64::atan2(a * b, (a * a + 1.0).sqrt()) / (a - b);
        let h = 1e-6;
        let da = (g(0.7 + h, -0.4) - g(0.7 - h, -0.4)) / (2.0 * h);
        let db = (g(0.7, -0.4 + h) - g(0.7, -0.4 - h)) / (2.0 * h);
        assert!((f.value - g(0.7, -0.4)).abs() < 1e-15);
        assert!((f.d[0] - da).abs() < 1e-8 && (f.d[1] - db).abs() < 1e-8, "{:?} vs {da}, {db}", &f.d[..2]);
        assert!(f.d[2..].iter().all(|&x| x == 0.0));
    }
}
