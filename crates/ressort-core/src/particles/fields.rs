//! Force fields that act on particle systems, as accelerations `a(x, v, t)` (forces per unit mass, so a
//! field moves light and heavy particles alike unless it says otherwise), with exact Jacobians
//! `∂a/∂x`, `∂a/∂v` for implicit Euler and potentials for the conservative ones.

use super::curl_noise::CurlNoise;
use crate::math::{DMat3, DVec3, Real};
use crate::model::Turbulence;

/// A field acting on every particle of the systems it is given to.
#[derive(Clone, Debug, PartialEq)]
pub enum ParticleField {
    /// `a = g`; potential `−g·x` per unit mass.
    Gravity(DVec3),
    /// Air: `a = −c (v − w(x, t))` with `w = w₀ + τ u(x − w₀ t, t)` (curl noise carried along by the wind,
    /// τ [m/s] the turbulence intensity; the same wind cloths feel, [`Turbulence`]). Still-air drag is `w₀ = 0`
    /// without turbulence.
    Air { coefficient: Real, wind: DVec3, turbulence: Option<Turbulence> },
    /// `a = s u(x, t)`: turbulence as an acceleration [m/s²] (curl noise, divergence-free).
    Turbulence { strength: Real, noise: CurlNoise },
    /// Softened inverse square towards a centre: `a = s (c − x) / (|c − x|² + ε²)^{3/2}`, potential
    /// `−s / √(|c − x|² + ε²)` per unit mass; `s` [m³/s²] (a negative `s` repels).
    Attractor { center: DVec3, strength: Real, softening: Real },
    /// Swirl around an axis: `a = s (â × r) / √(|r|² + ε²)` with `r` the offset from the axis; about `s`
    /// [m/s²] tangentially away from the axis, zero on it.
    Vortex { center: DVec3, axis: DVec3, strength: Real, softening: Real },
}

impl ParticleField {
    /// `a(x, v, t)`.
    pub fn acceleration(&self, x: DVec3, v: DVec3, t: Real) -> DVec3 {
        match self {
            Self::Gravity(g) => *g,
            Self::Air { coefficient, wind, turbulence } => {
                let w = match turbulence {
                    Some(turbulence) => *wind + turbulence.velocity(x, t),
                    None => *wind,
                };
                -*coefficient * (v - w)
            }
            Self::Turbulence { strength, noise } => *strength * noise.velocity(x, t),
            Self::Attractor { center, strength, softening } => {
                let d = *center - x;
                let r2 = d.length_squared() + softening * softening;
                *strength * d / (r2 * r2.sqrt())
            }
            Self::Vortex { center, axis, strength, softening } => {
                let offset = x - *center;
                let r = offset - axis.dot(offset) * *axis;
                *strength * axis.cross(r) / (r.length_squared() + softening * softening).sqrt()
            }
        }
    }

    /// `(∂a/∂x, ∂a/∂v)`.
    pub fn jacobian(&self, x: DVec3, _v: DVec3, t: Real) -> (DMat3, DMat3) {
        match self {
            Self::Gravity(_) => (DMat3::ZERO, DMat3::ZERO),
            Self::Air { coefficient, turbulence, .. } => {
                let dx = turbulence.as_ref().map_or(DMat3::ZERO, |k| *coefficient * k.gradient(x, t));
                (dx, DMat3::from_diagonal(DVec3::splat(-*coefficient)))
            }
            Self::Turbulence { strength, noise } => (*strength * noise.gradient(x, t), DMat3::ZERO),
            Self::Attractor { center, strength, softening } => {
                // a = s d ρ^{-3}, ρ² = |d|² + ε², d = c − x:  ∂a/∂x = s (3 d dᵀ ρ^{-5} − I ρ^{-3}).
                let d = *center - x;
                let rho2 = d.length_squared() + softening * softening;
                let rho3 = rho2 * rho2.sqrt();
                let outer = DMat3::from_cols(d * d.x, d * d.y, d * d.z);
                (*strength * (3.0 / (rho3 * rho2) * outer - DMat3::IDENTITY / rho3), DMat3::ZERO)
            }
            Self::Vortex { center, axis, strength, softening } => {
                // r = P (x − c) with P = I − â âᵀ; a = s (â × r) / q, q = √(|r|² + ε²):
                // ∂a/∂x = s ([â]× P / q − (â × r) rᵀ P / q³), and rᵀ P = rᵀ.
                let offset = x - *center;
                let projector = DMat3::IDENTITY - DMat3::from_cols(*axis * axis.x, *axis * axis.y, *axis * axis.z);
                let r = projector * offset;
                let q = (r.length_squared() + softening * softening).sqrt();
                let cross = DMat3::from_cols(axis.cross(DVec3::X), axis.cross(DVec3::Y), axis.cross(DVec3::Z));
                let a = axis.cross(r);
                let outer = DMat3::from_cols(a * r.x, a * r.y, a * r.z);
                (*strength * (cross * projector / q - outer / (q * q * q)), DMat3::ZERO)
            }
        }
    }

    /// Potential energy per unit mass at `x`, for the conservative fields.
    pub fn potential(&self, x: DVec3) -> Real {
        match self {
            Self::Gravity(g) => -g.dot(x),
            Self::Attractor { center, strength, softening } => {
                -*strength / ((*center - x).length_squared() + softening * softening).sqrt()
            }
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fields() -> Vec<ParticleField> {
        vec![
            ParticleField::Gravity(DVec3::new(0.0, -9.81, 0.0)),
            ParticleField::Air {
                coefficient: 0.7,
                wind: DVec3::new(2.0, 0.0, 1.0),
                turbulence: Some(Turbulence {
                    intensity: 0.8,
                    carried_by: DVec3::new(2.0, 0.0, 1.0),
                    noise: CurlNoise::new(3, 0.7, 0.5),
                }),
            },
            ParticleField::Turbulence { strength: 2.0, noise: CurlNoise::new(4, 1.0, 1.0) },
            ParticleField::Attractor { center: DVec3::new(0.1, 0.5, -0.2), strength: 3.0, softening: 0.1 },
            ParticleField::Vortex {
                center: DVec3::new(0.0, 0.0, 0.3),
                axis: DVec3::new(1.0, 2.0, 0.5).normalize(),
                strength: 1.5,
                softening: 0.05,
            },
        ]
    }

    #[test]
    fn jacobians_equal_finite_differences() {
        let (x, v, t) = (DVec3::new(0.4, -0.3, 0.9), DVec3::new(1.0, 0.5, -2.0), 0.37);
        let h = 1e-6;
        for field in fields() {
            let (jx, jv) = field.jacobian(x, v, t);
            for (j, e) in [DVec3::X, DVec3::Y, DVec3::Z].into_iter().enumerate() {
                let fdx = (field.acceleration(x + h * e, v, t) - field.acceleration(x - h * e, v, t)) / (2.0 * h);
                let fdv = (field.acceleration(x, v + h * e, t) - field.acceleration(x, v - h * e, t)) / (2.0 * h);
                assert!((fdx - jx.col(j)).length() < 1e-6 * (1.0 + fdx.length()), "{field:?} ∂a/∂x col {j}");
                assert!((fdv - jv.col(j)).length() < 1e-6 * (1.0 + fdv.length()), "{field:?} ∂a/∂v col {j}");
            }
        }
    }

    #[test]
    fn conservative_fields_are_minus_the_gradient_of_their_potential() {
        let x = DVec3::new(0.4, -0.3, 0.9);
        let h = 1e-6;
        for field in
            fields().into_iter().filter(|f| matches!(f, ParticleField::Gravity(_) | ParticleField::Attractor { .. }))
        {
            let grad = DVec3::new(
                field.potential(x + h * DVec3::X) - field.potential(x - h * DVec3::X),
                field.potential(x + h * DVec3::Y) - field.potential(x - h * DVec3::Y),
                field.potential(x + h * DVec3::Z) - field.potential(x - h * DVec3::Z),
            ) / (2.0 * h);
            let a = field.acceleration(x, DVec3::ZERO, 0.0);
            assert!((a + grad).length() < 1e-6 * (1.0 + a.length()), "{field:?}");
        }
    }

    #[test]
    fn the_vortex_turns_around_its_axis_and_drag_relaxes_to_the_wind() {
        let vortex = ParticleField::Vortex { center: DVec3::ZERO, axis: DVec3::Y, strength: 2.0, softening: 0.0 };
        let a = vortex.acceleration(DVec3::new(1.0, 5.0, 0.0), DVec3::ZERO, 0.0);
        assert!((a - DVec3::new(0.0, 0.0, -2.0)).length() < 1e-15, "{a}");
        let air = ParticleField::Air { coefficient: 2.0, wind: DVec3::X, turbulence: None };
        assert_eq!(air.acceleration(DVec3::ZERO, DVec3::X, 0.0), DVec3::ZERO);
        assert_eq!(air.acceleration(DVec3::ZERO, DVec3::ZERO, 0.0), DVec3::new(2.0, 0.0, 0.0));
    }
}
