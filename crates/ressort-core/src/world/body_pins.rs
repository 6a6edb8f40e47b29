//! Points held on rigid bodies (a flag on its pole, a cape on a moving body), both ways: after the bodies'
//! contacts and the points' push-out in each substep, each held point is put back at its place on the body
//! and the two exchange the impulse that gives the point the body's velocity there, so the body carries
//! the cloth and the cloth's weight and drag pull on the body.
//!
//! For a point of inverse mass `w` held at the offset `ℓ` in the body's frame (arm `r = R ℓ`, place
//! `c = x_b + r`), with the body's inverse mass `1/M` and world inverse inertia `I⁻¹`:
//!
//! ```text
//! x ← x + s (c − x),  x_b ← x_b − (1 − s)(c − x)     s = w / (w + 1/M): the gap closed as the inverse masses
//! J = −K⁻¹ v_rel,  K = (w + 1/M) 𝟙 − [r]× I⁻¹ [r]×   v_rel = v − (v_b + ω_b × r): the relative velocity
//! v ← v + w J,  P_b ← P_b − J,  L_b ← L_b − r × J    removed, equal and opposite (momentum kept)
//! ```
//! The points are free points of the system (the integrator moves them under their forces); this phase
//! holds them, one after another in index order, so a run is the same on any number of threads. A fixed,
//! kinematic or sleeping body does not give way: its points take its place and its velocity there.

use crate::fem::linalg::cross_matrix;
use crate::math::{DMat3, DVec3, Real};
use crate::rigid::RigidBodies;
use crate::state::{Bodies, Points};

/// A point held on a rigid body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyPin {
    pub point: usize,
    pub body: usize,
    /// Where the point is held, in the body's frame (centre of mass, principal axes) [m].
    pub offset: DVec3,
}

impl BodyPin {
    /// Holds `point`, at `x` now, on `body` where the body now is.
    pub fn at(point: usize, x: DVec3, body: usize, bodies: &Bodies) -> Self {
        let offset = bodies.q[body].inverse() * (x - bodies.x[body]);
        Self { point, body, offset }
    }
}

/// Puts every held point back on its body (module documentation). `masses` are the points', `moving` the
/// kinematic bodies' velocities, `asleep` which bodies sleep.
pub(super) fn hold_points_on_bodies(
    pins: &[BodyPin],
    (points, masses): (&mut Points, &[Real]),
    (bodies, state, moving): (&RigidBodies, &mut Bodies, &[(DVec3, DVec3)]),
    asleep: &[bool],
) {
    for pin in pins {
        let (i, b) = (pin.point, pin.body);
        let body = &bodies.bodies[b];
        let gives_way = body.is_dynamic() && !asleep.get(b).copied().unwrap_or(false);
        let (inverse_mass, inverse_inertia) =
            if gives_way { (body.inverse_mass(), body.world_inverse_inertia(state.q[b])) } else { (0.0, DMat3::ZERO) };
        let w = masses.get(i).map_or(0.0, |m| 1.0 / m);
        if w + inverse_mass <= 0.0 {
            continue;
        }
        let arm = DMat3::from_quat(state.q[b]) * pin.offset;
        let gap = state.x[b] + arm - points.x[i];
        let share = w / (w + inverse_mass);
        points.x[i] += share * gap;
        state.x[b] -= (1.0 - share) * gap;
        let (velocity, angular_velocity) = bodies.velocity_of(state, moving, b);
        let relative = points.v[i] - (velocity + angular_velocity.cross(arm));
        let skew = cross_matrix(arm);
        let k = DMat3::from_diagonal(DVec3::splat(w + inverse_mass)) - skew * inverse_inertia * skew;
        let impulse = -(k.inverse() * relative);
        points.v[i] += w * impulse;
        if gives_way {
            state.p[b] -= impulse;
            state.l[b] -= arm.cross(impulse);
        }
    }
}
