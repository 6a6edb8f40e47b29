//! A static half-space collider `n·x ≥ offset` with restitution and Coulomb friction.
//!
//! Applied after each integrator call (contacts are frozen during the call, which keeps the right-hand
//! side smooth across Runge–Kutta stages). For a point that ended inside (`φ = n·x − offset < 0`):
//!
//! ```text
//! x ← x − φ n                                 projected onto the surface
//! v_n = v·n < 0:  v ← v_t + (−e v_n) n        restitution e on the approaching normal velocity
//!                 v_t ← v_t · max(0, 1 − μ (1 + e)|v_n| / |v_t|)
//! ```
//! The friction line is Coulomb's law for the impulse `(1 + e) m |v_n|` of the normal response: it removes
//! at most `μ` times that impulse from the tangential momentum, and sticks the point when that is enough.

use crate::math::{DVec3, Real};
use crate::state::State;

/// A plane collider.
#[derive(Clone, Debug, PartialEq)]
pub struct PlaneCollider {
    pub name: String,
    /// Unit outward normal.
    pub normal: DVec3,
    /// `n·x = offset` on the surface [m].
    pub offset: Real,
    /// Coulomb coefficient μ ≥ 0.
    pub friction: Real,
    /// Restitution e ∈ [0, 1].
    pub restitution: Real,
}

impl PlaneCollider {
    /// Pushes every free point that is inside back to the surface and applies the velocity response.
    /// Returns whether any point was touched.
    pub fn project(&self, state: &mut State, pinned: &[bool]) -> bool {
        let mut touched = false;
        let (n, e, mu) = (self.normal, self.restitution, self.friction);
        for (i, (x, v)) in state.particle_x.iter_mut().zip(state.particle_v.iter_mut()).enumerate() {
            let phi = n.dot(*x) - self.offset;
            if phi >= 0.0 || pinned.get(i).copied().unwrap_or(false) {
                continue;
            }
            touched = true;
            *x -= phi * n;
            let vn = v.dot(n);
            if vn < 0.0 {
                let vt = *v - vn * n;
                let speed_t = vt.length();
                let keep = if speed_t > 0.0 { (1.0 - mu * (1.0 + e) * (-vn) / speed_t).max(0.0) } else { 0.0 };
                *v = vt * keep - e * vn * n;
            }
        }
        touched
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ground(friction: Real, restitution: Real) -> PlaneCollider {
        PlaneCollider { name: "ground".into(), normal: DVec3::Y, offset: 0.0, friction, restitution }
    }

    #[test]
    fn a_point_inside_is_projected_and_bounces_with_restitution() {
        let mut s = State::new(vec![DVec3::new(0.0, -0.1, 0.0)], vec![DVec3::new(0.0, -2.0, 0.0)]);
        assert!(ground(0.0, 0.5).project(&mut s, &[false]));
        assert_eq!(s.particle_x[0], DVec3::ZERO);
        assert_eq!(s.particle_v[0], DVec3::new(0.0, 1.0, 0.0));
    }

    #[test]
    fn friction_removes_at_most_mu_times_the_normal_impulse_and_sticks_below_it() {
        let mut s = State::new(vec![DVec3::new(0.0, -0.01, 0.0)], vec![DVec3::new(3.0, -1.0, 0.0)]);
        ground(0.5, 0.0).project(&mut s, &[false]);
        assert!((s.particle_v[0] - DVec3::new(2.5, 0.0, 0.0)).length() < 1e-15);
        let mut s = State::new(vec![DVec3::new(0.0, -0.01, 0.0)], vec![DVec3::new(0.3, -1.0, 0.0)]);
        ground(0.5, 0.0).project(&mut s, &[false]);
        assert_eq!(s.particle_v[0], DVec3::ZERO);
    }

    #[test]
    fn points_outside_and_pinned_points_are_left_alone() {
        let mut s = State::new(vec![DVec3::new(0.0, 0.1, 0.0), DVec3::new(0.0, -1.0, 0.0)], vec![DVec3::NEG_Y; 2]);
        let before = s.clone();
        assert!(!ground(0.5, 0.5).project(&mut s, &[false, true]));
        assert_eq!(s, before);
    }
}
