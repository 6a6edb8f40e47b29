//! Seeded, divergence-free turbulence: a sum of random Fourier modes (Kraichnan 1970's synthetic
//! turbulence), the curl of a random vector potential.
//!
//! ```text
//! u(x, t) = √(2/M) Σₖ bₖ cos(κₖ · x / L + ωₖ t + φₖ),    bₖ ⟂ κₖ, |bₖ| = 1
//! ```
//! Each mode is `∇ × (aₖ sin(κₖ·x/L + …))` up to scale with `bₖ = κ̂ₖ × aₖ`, so `∇ · u = −Σ (bₖ·κₖ/L) sin(…) = 0`
//! exactly, and the mean of `|u|²` over space is 1 (each `cos²` averages ½). `L` sets the size of the eddies,
//! `ωₖ = 2π f (½ + uₖ)` how fast they change.

use super::rng::Rng;
use super::shape::orthonormal_basis;
use crate::math::{DMat3, DVec3, Real};

/// Modes summed; enough for a field without visible periodicity at the scale of a scene.
const MODES: usize = 16;

/// A divergence-free random velocity field of unit RMS magnitude.
#[derive(Clone, Debug, PartialEq)]
pub struct CurlNoise {
    /// Wave vectors divided by the length scale [1/m].
    wave: [DVec3; MODES],
    /// Unit amplitudes ⟂ wave, times √(2/M).
    amplitude: [DVec3; MODES],
    /// [rad/s].
    frequency: [Real; MODES],
    phase: [Real; MODES],
}

impl CurlNoise {
    /// A field with eddies of size `length_scale` [m] changing at about `frequency` [Hz], drawn from `seed`.
    pub fn new(seed: u64, length_scale: Real, frequency: Real) -> Self {
        let mut rng = Rng::seeded(seed, 0xC0A1);
        let norm = (2.0 / MODES as Real).sqrt();
        let mut wave = [DVec3::ZERO; MODES];
        let mut amplitude = [DVec3::ZERO; MODES];
        let mut omega = [0.0; MODES];
        let mut phase = [0.0; MODES];
        for k in 0..MODES {
            let direction = rng.unit_vector();
            // |κ| between 2π·0.5 and 2π·1.5: wavelengths from 2L/3 to 2L around L.
            let magnitude = std::f64::consts::TAU * (0.5 + rng.uniform());
            wave[k] = direction * magnitude / length_scale;
            let (t, b) = orthonormal_basis(direction);
            let angle = std::f64::consts::TAU * rng.uniform();
            amplitude[k] = norm * (angle.cos() * t + angle.sin() * b);
            omega[k] = std::f64::consts::TAU * frequency * (0.5 + rng.uniform());
            phase[k] = std::f64::consts::TAU * rng.uniform();
        }
        Self { wave, amplitude, frequency: omega, phase }
    }

    /// `u(x, t)` [unit RMS].
    pub fn velocity(&self, x: DVec3, t: Real) -> DVec3 {
        (0..MODES)
            .map(|k| self.amplitude[k] * (self.wave[k].dot(x) + self.frequency[k] * t + self.phase[k]).cos())
            .sum()
    }

    /// `∂u/∂x` (column j holds `∂u/∂xⱼ`): `−Σ bₖ κₖᵀ sin(…)`.
    pub fn gradient(&self, x: DVec3, t: Real) -> DMat3 {
        let mut g = DMat3::ZERO;
        for k in 0..MODES {
            let s = (self.wave[k].dot(x) + self.frequency[k] * t + self.phase[k]).sin();
            let b = -s * self.amplitude[k];
            g += DMat3::from_cols(b * self.wave[k].x, b * self.wave[k].y, b * self.wave[k].z);
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_field_is_divergence_free_with_unit_rms_and_its_gradient_matches_finite_differences() {
        let noise = CurlNoise::new(5, 0.5, 1.0);
        let mut rng = Rng::seeded(9, 0);
        let (mut sum_sq, n) = (0.0, 4000);
        for _ in 0..n {
            let x = 4.0 * rng.unit_vector() * rng.uniform();
            let t = rng.uniform();
            sum_sq += noise.velocity(x, t).length_squared();
            let g = noise.gradient(x, t);
            assert!((g.x_axis.x + g.y_axis.y + g.z_axis.z).abs() < 1e-12, "divergence");
            let h = 1e-6;
            for (j, e) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().enumerate() {
                let fd = (noise.velocity(x + h * e, t) - noise.velocity(x - h * e, t)) / (2.0 * h);
                assert!((fd - g.col(j)).length() < 1e-6 * (1.0 + fd.length()), "column {j}");
            }
        }
        let rms = (sum_sq / n as Real).sqrt();
        assert!((rms - 1.0).abs() < 0.15, "{rms}");
    }

    #[test]
    fn seeds_give_different_fields() {
        let x = DVec3::new(0.3, 0.2, 0.1);
        assert_eq!(CurlNoise::new(1, 1.0, 1.0).velocity(x, 0.0), CurlNoise::new(1, 1.0, 1.0).velocity(x, 0.0));
        assert_ne!(CurlNoise::new(1, 1.0, 1.0).velocity(x, 0.0), CurlNoise::new(2, 1.0, 1.0).velocity(x, 0.0));
    }
}
