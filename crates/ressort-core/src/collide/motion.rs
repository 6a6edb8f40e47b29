//! The keyframed motion of a collider: a translation `T(t)` and a rotation `R(t)` about a pivot `c`, which
//! carry a point `p` of the shape as given to
//!
//! ```text
//! x = R(t) (p − c) + c + T(t),      R = Rz(γ) Ry(β) Rx(α)  for the angles [α, β, γ] at t
//! ```
//! Both are keyframed linearly between keys (each Euler angle on its own, as animation packages do) and held
//! before the first key and after the last. Over a step from `t₀` to `t₁` the material point of the collider
//! found at `x` at `t₁` came from `x₀ = pose(t₀)(pose(t₁)⁻¹(x))`: the surface's velocity there is
//! `(x − x₀)/(t₁ − t₀)`, exact for the step (a rotation's chord, not its tangent).

use glam::DQuat;

use crate::keyframes::Keyframes;
use crate::math::{rotation_from_degrees, DVec3, Real};

/// A rigid placement of a shape: `x = rotation (p − pivot) + pivot + translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub rotation: DQuat,
    pub translation: DVec3,
    pub pivot: DVec3,
}

impl Pose {
    pub const IDENTITY: Self = Self { rotation: DQuat::IDENTITY, translation: DVec3::ZERO, pivot: DVec3::ZERO };

    /// Where the shape's point `p` is.
    pub fn to_world(&self, p: DVec3) -> DVec3 {
        self.rotation * (p - self.pivot) + self.pivot + self.translation
    }

    /// The shape's point found at `x`.
    pub fn to_shape(&self, x: DVec3) -> DVec3 {
        self.rotation.inverse() * (x - self.pivot - self.translation) + self.pivot
    }
}

/// Keyframed translation and rotation (degrees, `[α, β, γ]` for `Rz(γ) Ry(β) Rx(α)`) about `pivot`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ColliderMotion {
    pub translation: Keyframes,
    pub rotation_deg: Keyframes,
    pub pivot: DVec3,
}

impl ColliderMotion {
    pub fn is_static(&self) -> bool {
        self.translation.is_empty() && self.rotation_deg.is_empty()
    }

    /// The pose at time `t`.
    pub fn pose(&self, t: Real) -> Pose {
        Pose {
            rotation: rotation_from_degrees(self.rotation_deg.at(t).0),
            translation: self.translation.at(t).0,
            pivot: self.pivot,
        }
    }

    /// The translation's rate at `t` (the surface velocity of a step of no length, when only translated).
    pub fn translation_rate(&self, t: Real) -> DVec3 {
        self.translation.at(t).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quarter_turn_about_a_pivot_moves_points_around_it_and_back() {
        let motion = ColliderMotion {
            translation: Keyframes::new(vec![(0.0, DVec3::ZERO), (1.0, DVec3::new(0.0, 1.0, 0.0))]),
            rotation_deg: Keyframes::new(vec![(0.0, DVec3::ZERO), (1.0, DVec3::new(0.0, 90.0, 0.0))]),
            pivot: DVec3::new(1.0, 0.0, 0.0),
        };
        let pose = motion.pose(1.0);
        // (2, 0, 0) is 1 m from the pivot along x; a quarter turn about y takes x to −z: (1, 1, −1).
        let x = pose.to_world(DVec3::new(2.0, 0.0, 0.0));
        assert!((x - DVec3::new(1.0, 1.0, -1.0)).length() < 1e-12, "{x}");
        assert!((pose.to_shape(x) - DVec3::new(2.0, 0.0, 0.0)).length() < 1e-12);
        // Halfway: 45° and half the lift.
        let half = motion.pose(0.5).to_world(DVec3::new(2.0, 0.0, 0.0));
        let s = 0.5_f64.sqrt();
        assert!((half - DVec3::new(1.0 + s, 0.5, -s)).length() < 1e-12, "{half}");
        assert!(ColliderMotion::default().is_static() && !motion.is_static());
    }
}
