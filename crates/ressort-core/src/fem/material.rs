//! Hyperelastic materials as functions of the deformation gradient `F` (Sifakis & Barbič 2012, §3–5):
//! the energy density `Ψ(F)` [J/m³], the first Piola–Kirchhoff stress `P = ∂Ψ/∂F` [Pa] and its
//! differential `dP = (∂P/∂F) : dF`, from which the element Hessians are built.
//!
//! With Lamé parameters `μ = E / (2 (1 + ν))`, `λ = E ν / ((1 + ν)(1 − 2ν))`, `J = det F`, `I_C = tr FᵀF`:
//!
//! ```text
//! linear        ε = ½ (F + Fᵀ) − I      Ψ = μ ε:ε + ½ λ tr²ε        P = 2μ ε + λ tr ε I
//! corotational  F = R S (signed polar)   Ψ = μ ‖F − R‖² + ½ λ tr²(S − I)     P = 2μ (F − R) + λ tr(S − I) R
//! stvk          E = ½ (FᵀF − I)          Ψ = μ E:E + ½ λ tr²E        P = F (2μ E + λ tr E I)
//! neo_hookean   Ψ = ½ μ (I_C − 3) − μ log J + ½ λ log² J             P = μ (F − F⁻ᵀ) + λ log J F⁻ᵀ
//! stable_neo_hookean (Smith, de Goes & Kim 2018, with the log barrier of their §3.4):
//!               Ψ = ½ μ' (I_C − 3) + ½ λ' (J − α)² − ½ μ' log(I_C + 1) − Ψ(I)
//!               P = μ' (1 − 1/(I_C + 1)) F + λ' (J − α) cof F,   α = 1 + 3μ'/(4λ')
//!               μ' = 4/3 μ, λ' = λ + 5/6 μ  (so the small-strain response is the linear one)
//! ```
//!
//! `stvk` is the lecture's Green strain (SEED §1). The corotational and stable Neo-Hookean models are
//! defined for inverted elements (`J < 0`) and push them back; `neo_hookean`'s `log J` is not (its energy is
//! infinite there), and `stvk` softens under strong compression; `linear` is not rotation invariant (a
//! rotated element feels a spurious force).

use crate::fem::linalg::{
    axial, cofactor, cofactor_differential, cross_matrix, double_dot, linear_map_matrix, signed_polar, SignedPolar,
};
use crate::fem::linalg::{symmetric, symmetric_eigen, trace};
use crate::math::{outer, DMat3, DVec3, Real};

/// A constitutive model, by the scene format's names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MaterialModel {
    Linear,
    Corotational,
    Stvk,
    NeoHookean,
    StableNeoHookean,
}

impl MaterialModel {
    /// Every model, in the order the docs list them.
    pub const ALL: [MaterialModel; 5] =
        [Self::Linear, Self::Corotational, Self::Stvk, Self::NeoHookean, Self::StableNeoHookean];

    /// The scene format's name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Corotational => "corotational",
            Self::Stvk => "stvk",
            Self::NeoHookean => "neo_hookean",
            Self::StableNeoHookean => "stable_neo_hookean",
        }
    }
}

/// Why a material could not be made.
#[derive(Clone, Debug, PartialEq)]
pub enum MaterialError {
    YoungsModulus(Real),
    PoissonRatio(Real),
}

impl std::fmt::Display for MaterialError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::YoungsModulus(e) => write!(f, "youngs_modulus = {e}: must be finite and > 0 Pa"),
            Self::PoissonRatio(nu) => {
                write!(
                    f,
                    "poisson_ratio = {nu}: must be in (-1, 0.5) (0.5 is perfectly incompressible, which tets lock at)"
                )
            }
        }
    }
}

impl std::error::Error for MaterialError {}

/// A material: its model and Lamé parameters μ, λ [Pa].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub model: MaterialModel,
    /// Shear modulus μ [Pa].
    pub mu: Real,
    /// Lamé's first parameter λ [Pa].
    pub lambda: Real,
}

impl Material {
    /// A material from Young's modulus `E` [Pa] and Poisson's ratio `ν`.
    pub fn from_youngs(model: MaterialModel, youngs_modulus: Real, poisson_ratio: Real) -> Result<Self, MaterialError> {
        if !(youngs_modulus.is_finite() && youngs_modulus > 0.0) {
            return Err(MaterialError::YoungsModulus(youngs_modulus));
        }
        if !(poisson_ratio.is_finite() && poisson_ratio > -1.0 && poisson_ratio < 0.5) {
            return Err(MaterialError::PoissonRatio(poisson_ratio));
        }
        let (e, nu) = (youngs_modulus, poisson_ratio);
        Ok(Self { model, mu: e / (2.0 * (1.0 + nu)), lambda: e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)) })
    }

    /// The P-wave modulus `λ + 2μ` [Pa]: the speed of sound is `√((λ + 2μ)/ρ)`.
    pub fn p_wave_modulus(&self) -> Real {
        self.lambda + 2.0 * self.mu
    }

    /// The model evaluated at `f`, with what its energy, stress and differential share computed once.
    #[inline(always)]
    pub fn at(&self, f: DMat3) -> MaterialPoint {
        let cache = match self.model {
            MaterialModel::Linear => Cache::Linear,
            MaterialModel::Stvk => Cache::Green(green_strain(f)),
            MaterialModel::Corotational => Cache::Polar(signed_polar(f)),
            MaterialModel::NeoHookean => {
                let j = f.determinant();
                Cache::Inverse { j, inverse_transpose: cofactor(f) / j }
            }
            MaterialModel::StableNeoHookean => Cache::Cofactor { j: f.determinant(), cofactor: cofactor(f) },
        };
        MaterialPoint { material: *self, f, cache }
    }

    /// `μ'`, `λ'` and `α` of the stable Neo-Hookean model.
    fn stable_parameters(&self) -> (Real, Real, Real) {
        let mu = 4.0 / 3.0 * self.mu;
        let lambda = self.lambda + 5.0 / 6.0 * self.mu;
        (mu, lambda, 1.0 + 0.75 * mu / lambda)
    }
}

#[derive(Clone, Copy, Debug)]
enum Cache {
    Linear,
    Green(DMat3),
    Polar(SignedPolar),
    Inverse { j: Real, inverse_transpose: DMat3 },
    Cofactor { j: Real, cofactor: DMat3 },
}

/// A material at one deformation gradient.
#[derive(Clone, Copy, Debug)]
pub struct MaterialPoint {
    material: Material,
    f: DMat3,
    cache: Cache,
}

impl MaterialPoint {
    /// `Ψ(F)` [J/m³], zero at `F = I` (∞ for `neo_hookean` at `J ≤ 0`).
    pub fn energy_density(&self) -> Real {
        let Material { mu, lambda, .. } = self.material;
        let f = self.f;
        match self.cache {
            Cache::Linear => {
                let strain = linear_strain(f);
                let trace = trace(strain);
                mu * double_dot(strain, strain) + 0.5 * lambda * trace * trace
            }
            Cache::Green(green) => {
                let trace = trace(green);
                mu * double_dot(green, green) + 0.5 * lambda * trace * trace
            }
            Cache::Polar(polar) => {
                let shear = f - polar.rotation;
                let volume = polar.sigma.x + polar.sigma.y + polar.sigma.z - 3.0;
                mu * double_dot(shear, shear) + 0.5 * lambda * volume * volume
            }
            Cache::Inverse { j, .. } => {
                if j <= 0.0 {
                    return Real::INFINITY;
                }
                let log_j = j.ln();
                0.5 * mu * (double_dot(f, f) - 3.0) - mu * log_j + 0.5 * lambda * log_j * log_j
            }
            Cache::Cofactor { j, .. } => {
                let (mu, lambda, alpha) = self.material.stable_parameters();
                let ic = double_dot(f, f);
                let at_rest = 0.5 * lambda * (1.0 - alpha).powi(2) - 0.5 * mu * (4.0 as Real).ln();
                0.5 * mu * (ic - 3.0) + 0.5 * lambda * (j - alpha).powi(2) - 0.5 * mu * (ic + 1.0).ln() - at_rest
            }
        }
    }

    /// The first Piola–Kirchhoff stress `P = ∂Ψ/∂F` [Pa].
    #[inline(always)]
    pub fn stress(&self) -> DMat3 {
        let Material { mu, lambda, .. } = self.material;
        let f = self.f;
        match self.cache {
            Cache::Linear => {
                let strain = linear_strain(f);
                strain * (2.0 * mu) + DMat3::IDENTITY * (lambda * trace(strain))
            }
            Cache::Green(green) => f * stvk_second_piola(mu, lambda, green),
            Cache::Polar(polar) => {
                let volume = polar.sigma.x + polar.sigma.y + polar.sigma.z - 3.0;
                (f - polar.rotation) * (2.0 * mu) + polar.rotation * (lambda * volume)
            }
            Cache::Inverse { j, inverse_transpose } => {
                (f - inverse_transpose) * mu + inverse_transpose * (lambda * j.ln())
            }
            Cache::Cofactor { j, cofactor } => {
                let (mu, lambda, alpha) = self.material.stable_parameters();
                let ic = double_dot(f, f);
                f * (mu * (1.0 - 1.0 / (ic + 1.0))) + cofactor * (lambda * (j - alpha))
            }
        }
    }

    /// `dP = (∂P/∂F) : dF`, the exact differential of [`MaterialPoint::stress`].
    pub fn stress_differential(&self, df: DMat3) -> DMat3 {
        let Material { mu, lambda, .. } = self.material;
        let f = self.f;
        match self.cache {
            Cache::Linear => (df + df.transpose()) * mu + DMat3::IDENTITY * (lambda * trace(df)),
            Cache::Green(green) => {
                let d_green = symmetric(f.transpose() * df);
                df * stvk_second_piola(mu, lambda, green) + f * stvk_second_piola(mu, lambda, d_green)
            }
            Cache::Polar(polar) => {
                // dR = R [w]×, with (tr S I − S) w = axial(Rᵀ dF − dFᵀ R), solved in S's eigenbasis.
                let r = polar.rotation;
                let rhs = 2.0 * axial(r.transpose() * df);
                let s = polar.sigma;
                let in_basis = polar.v.transpose() * rhs;
                let pair = |a: Real, b: Real| {
                    let sum = a + b;
                    if sum.abs() > 1e-12 {
                        1.0 / sum
                    } else {
                        0.0
                    }
                };
                let w_basis =
                    DVec3::new(in_basis.x * pair(s.y, s.z), in_basis.y * pair(s.x, s.z), in_basis.z * pair(s.x, s.y));
                let dr = r * cross_matrix(polar.v * w_basis);
                let volume = s.x + s.y + s.z - 3.0;
                (df - dr) * (2.0 * mu) + r * (lambda * trace(r.transpose() * df)) + dr * (lambda * volume)
            }
            Cache::Inverse { j, inverse_transpose: g } => {
                // d(F⁻ᵀ) = −F⁻ᵀ dFᵀ F⁻ᵀ, d(log J) = tr(F⁻¹ dF) = F⁻ᵀ : dF.
                df * mu + g * df.transpose() * g * (mu - lambda * j.ln()) + g * (lambda * double_dot(g, df))
            }
            Cache::Cofactor { j, cofactor } => {
                let (mu, lambda, alpha) = self.material.stable_parameters();
                let ic = double_dot(f, f);
                df * (mu * (1.0 - 1.0 / (ic + 1.0)))
                    + f * (2.0 * mu * double_dot(f, df) / (ic + 1.0).powi(2))
                    + cofactor * (lambda * double_dot(cofactor, df))
                    + cofactor_differential(f, df) * (lambda * (j - alpha))
            }
        }
    }

    /// `∂P/∂F` as a 9×9 matrix on column-major `vec F` (see [`linear_map_matrix`]).
    pub fn tangent(&self) -> [[Real; 9]; 9] {
        linear_map_matrix(|df| self.stress_differential(df))
    }

    /// The positive semi-definite part of [`MaterialPoint::tangent`]: its eigenvalues clamped at zero.
    ///
    /// An isotropic energy is a function `Ψ̂(σ)` of the signed singular values of `F = U Σ Vᵀ`, and its
    /// tangent's eigenvectors are known in closed form (Teran, Sifakis, Irving & Fedkiw 2005, §4): three in
    /// the scaling directions `U diag(qₖ) Vᵀ` with `qₖ, λₖ` the eigenpairs of the 3×3 Hessian `∂²Ψ̂/∂σ²`,
    /// and for each pair `i < j` the twist `U (Eᵢⱼ − Eⱼᵢ) Vᵀ / √2` with `(ψᵢ + ψⱼ)/(σᵢ + σⱼ)` and the flip
    /// `U (Eᵢⱼ + Eⱼᵢ) Vᵀ / √2` with `(ψᵢ − ψⱼ)/(σᵢ − σⱼ)` (`ψ = ∂Ψ̂/∂σ`; its limit `ψᵢᵢ − ψᵢⱼ` for equal σ).
    /// Clamping these nine eigenvalues costs a 3×3 eigensolve. The linear model's tangent is positive
    /// semi-definite as it is.
    pub fn definite_tangent(&self) -> [[Real; 9]; 9] {
        let Some(polar) = self.principal_frame() else { return self.tangent() };
        let (sigma, v) = (polar.sigma, polar.v);
        let u = polar.rotation * v;
        let (gradient, hessian) = self.principal_derivatives(sigma);
        let (values, q) =
            symmetric_eigen([hessian.x_axis.to_array(), hessian.y_axis.to_array(), hessian.z_axis.to_array()]);
        let mut out = [[0.0; 9]; 9];
        let mut add = |value: Real, direction: DMat3| {
            if value <= 0.0 {
                return;
            }
            let d = direction.to_cols_array();
            for r in 0..9 {
                let scaled = value * d[r];
                for c in 0..9 {
                    out[r][c] += scaled * d[c];
                }
            }
        };
        for k in 0..3 {
            let diagonal = DVec3::new(q[0][k], q[1][k], q[2][k]);
            add(values[k], u * DMat3::from_diagonal(diagonal) * v.transpose());
        }
        let (s, g) = (sigma.to_array(), gradient.to_array());
        let h = hessian.to_cols_array_2d();
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            let mut e_ij = [[0.0; 3]; 3];
            e_ij[j][i] = std::f64::consts::FRAC_1_SQRT_2; // column j, row i: entry (i, j)
            let e_ij = DMat3::from_cols_array_2d(&e_ij);
            let twist = e_ij - e_ij.transpose();
            let flip = e_ij + e_ij.transpose();
            let sum = s[i] + s[j];
            let twist_value = if sum.abs() > 1e-10 { (g[i] + g[j]) / sum } else { h[i][i] + h[i][j] };
            let difference = s[i] - s[j];
            let flip_value = if difference.abs() > 1e-6 * (s[i].abs() + s[j].abs()).max(1e-12) {
                (g[i] - g[j]) / difference
            } else {
                h[i][i] - h[i][j]
            };
            add(twist_value, u * twist * v.transpose());
            add(flip_value, u * flip * v.transpose());
        }
        out
    }

    /// The signed polar decomposition of `F` for the isotropic models (`None` for the linear one).
    fn principal_frame(&self) -> Option<SignedPolar> {
        match self.cache {
            Cache::Linear => None,
            Cache::Polar(polar) => Some(polar),
            _ => Some(signed_polar(self.f)),
        }
    }

    /// `∂Ψ̂/∂σ` and `∂²Ψ̂/∂σ²` of the model written in the signed singular values `σ` of `F`.
    fn principal_derivatives(&self, s: DVec3) -> (DVec3, DMat3) {
        let Material { mu, lambda, .. } = self.material;
        let ones = DMat3::from_cols(DVec3::ONE, DVec3::ONE, DVec3::ONE);
        // J = σ₁σ₂σ₃ with ∂J/∂σ = (σ₂σ₃, σ₁σ₃, σ₁σ₂) and ∂²J/∂σᵢ∂σⱼ = σₖ (i ≠ j ≠ k), 0 on the diagonal.
        let j = s.x * s.y * s.z;
        let dj = DVec3::new(s.y * s.z, s.x * s.z, s.x * s.y);
        let ddj = DMat3::from_cols(DVec3::new(0.0, s.z, s.y), DVec3::new(s.z, 0.0, s.x), DVec3::new(s.y, s.x, 0.0));
        match self.material.model {
            MaterialModel::Linear => unreachable!("the linear model needs no projection"),
            // Ψ̂ = μ Σ (σᵢ − 1)² + ½ λ (Σσᵢ − 3)².
            MaterialModel::Corotational => {
                let volume = s.x + s.y + s.z - 3.0;
                (
                    2.0 * mu * (s - DVec3::ONE) + DVec3::splat(lambda * volume),
                    DMat3::IDENTITY * (2.0 * mu) + ones * lambda,
                )
            }
            // Ψ̂ = μ Σ eᵢ² + ½ λ (Σeᵢ)², eᵢ = ½ (σᵢ² − 1).
            MaterialModel::Stvk => {
                let e = 0.5 * (s * s - DVec3::ONE);
                let trace = e.x + e.y + e.z;
                let de = 2.0 * mu * e + DVec3::splat(lambda * trace); // ∂Ψ̂/∂eᵢ
                let gradient = de * s;
                let hessian = DMat3::from_diagonal(de + 2.0 * mu * s * s) + lambda * outer(s, s);
                (gradient, hessian)
            }
            // Ψ̂ = ½ μ (Σσᵢ² − 3) − μ log J + ½ λ log² J.
            MaterialModel::NeoHookean => {
                let log_j = j.ln();
                let inverse = DVec3::ONE / s;
                let gradient = mu * s + (lambda * log_j - mu) * inverse;
                let hessian = DMat3::from_diagonal(DVec3::splat(mu) - (lambda * log_j - mu) * inverse * inverse)
                    + lambda * outer(inverse, inverse);
                (gradient, hessian)
            }
            // Ψ̂ = ½ μ' (I_C − 3) + ½ λ' (J − α)² − ½ μ' log(I_C + 1), I_C = Σσᵢ².
            MaterialModel::StableNeoHookean => {
                let (mu, lambda, alpha) = self.material.stable_parameters();
                let ic = s.length_squared();
                let soft = mu * (1.0 - 1.0 / (ic + 1.0));
                let gradient = soft * s + lambda * (j - alpha) * dj;
                let hessian = DMat3::IDENTITY * soft
                    + outer(s, s) * (2.0 * mu / (ic + 1.0).powi(2))
                    + outer(dj, dj) * lambda
                    + ddj * (lambda * (j - alpha));
                (gradient, hessian)
            }
        }
    }
}

/// `ε = ½ (F + Fᵀ) − I`.
fn linear_strain(f: DMat3) -> DMat3 {
    symmetric(f) - DMat3::IDENTITY
}

/// `E = ½ (FᵀF − I)`, the Green strain (lecture §1).
fn green_strain(f: DMat3) -> DMat3 {
    (f.transpose() * f - DMat3::IDENTITY) * 0.5
}

/// `S = 2μ E + λ tr E I`, StVK's second Piola–Kirchhoff stress (linear in `E`, so also its differential).
fn stvk_second_piola(mu: Real, lambda: Real, e: DMat3) -> DMat3 {
    e * (2.0 * mu) + DMat3::IDENTITY * (lambda * trace(e))
}
