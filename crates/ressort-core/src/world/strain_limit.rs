//! Strain limiting (Provot 1995, "Deformation constraints in a mass-spring model to describe rigid cloth
//! behavior"): after a step, every spring of a cloth longer than `max_stretch` times its rest length is
//! shortened back to it, its two ends moved along the spring in inverse proportion to their masses (a pinned
//! end does not move), and, if the ends are still moving apart, that relative velocity along the spring is
//! taken out by an inelastic impulse (so the next step does not stretch it again). Provot adds the moves to
//! the velocities (`Δv = Δx/Δt`), which gives a spring at rest an approaching speed and can raise the
//! energy; the impulse only removes energy: `ΔE = −½ v_r² / (w_a + w_b)`.
//!
//! ```text
//! d = x_b − x_a,  ℓ = |d| > ℓ_max = s·ℓ₀:   c = (ℓ − ℓ_max)/ℓ · d / (w_a + w_b),  w = 1/m (0 when pinned)
//!   x_a += w_a c,  x_b −= w_b c
//!   n = d/ℓ,  v_r = (v_b − v_a)·n > 0:   j = v_r / (w_a + w_b),  v_a += w_a j n,  v_b −= w_b j n
//! ```
//! Springs are taken in order, several passes (a correction can stretch a neighbour), until a pass changes
//! nothing or `PASSES` have run: Gauss–Seidel in a fixed order, so the result does not depend on threads.
//! Without it an explicit or linearised implicit step at a frame-rate step lets a falling cloth stretch like
//! rubber where it hits an obstacle (a 48 × 48 tablecloth onto a box at 30 fps: 4.9× its rest length).

use crate::math::{DVec3, Real};

use super::object::SpringTopology;

/// Most passes over a cloth's springs in one step.
const PASSES: usize = 10;

/// What a strain limit needs to know of the points: their masses and which are held.
pub(super) struct PointWeights<'a> {
    pub masses: &'a [Real],
    pub pinned: &'a [bool],
}

impl PointWeights<'_> {
    fn inverse_mass(&self, i: usize) -> Real {
        if self.pinned.get(i).copied().unwrap_or(false) {
            0.0
        } else {
            self.masses.get(i).map_or(0.0, |m| 1.0 / m)
        }
    }
}

/// Shortens every spring of `springs` (indices from `first`) longer than `max_stretch` times its rest length;
/// returns whether anything moved.
pub(super) fn limit_strain(
    (x, v): (&mut [DVec3], &mut [DVec3]),
    springs: &SpringTopology,
    first: usize,
    weights: &PointWeights<'_>,
    max_stretch: Real,
) -> bool {
    let mut moved = false;
    for _ in 0..PASSES {
        let mut pass = false;
        for (&[i, j], &rest) in springs.ends.iter().zip(&springs.rest_lengths) {
            let (a, b) = (first + i, first + j);
            let d = x[b] - x[a];
            let (length, longest) = (d.length(), max_stretch * rest);
            if length <= longest {
                continue;
            }
            let (wa, wb) = (weights.inverse_mass(a), weights.inverse_mass(b));
            if wa + wb == 0.0 {
                continue;
            }
            let c = (length - longest) / length * d / (wa + wb);
            x[a] += wa * c;
            x[b] -= wb * c;
            let n = d / length;
            let separating = (v[b] - v[a]).dot(n);
            if separating > 0.0 {
                let j = separating / (wa + wb) * n;
                v[a] += wa * j;
                v[b] -= wb * j;
            }
            pass = true;
        }
        moved |= pass;
        if !pass {
            break;
        }
    }
    moved
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain of three points, the middle one pinned, both springs stretched to twice their rest length and
    /// at rest: each free end comes back to `1.1 ℓ₀` along its spring and stays at rest.
    #[test]
    fn stretched_springs_come_back_to_the_limit_and_pinned_points_stay() {
        let springs = SpringTopology { ends: vec![[0, 1], [1, 2]], rest_lengths: vec![1.0, 1.0] };
        let mut x = vec![DVec3::new(-2.0, 0.0, 0.0), DVec3::ZERO, DVec3::new(0.0, 2.0, 0.0)];
        let mut v = vec![DVec3::ZERO; 3];
        let weights = PointWeights { masses: &[1.0, 5.0, 2.0], pinned: &[false, true, false] };
        assert!(limit_strain((&mut x, &mut v), &springs, 0, &weights, 1.1));
        assert_eq!(x[1], DVec3::ZERO);
        assert!((x[0] - DVec3::new(-1.1, 0.0, 0.0)).length() < 1e-12, "{}", x[0]);
        assert!((x[2] - DVec3::new(0.0, 1.1, 0.0)).length() < 1e-12, "{}", x[2]);
        assert_eq!(v, vec![DVec3::ZERO; 3], "no speed is given to a spring at rest");
        assert!(!limit_strain((&mut x, &mut v), &springs, 0, &weights, 1.1), "nothing left to do");
    }

    /// Two free ends flying apart: they come back to the limit in inverse proportion to their masses, and the
    /// impulse takes out their separating speed only. The centre of mass and the momentum stay, the sideways
    /// speed stays, the kinetic energy drops by `½ v_r² / (w_a + w_b)`.
    #[test]
    fn free_ends_keep_their_centre_of_mass_and_momentum_and_lose_energy() {
        let springs = SpringTopology { ends: vec![[0, 1]], rest_lengths: vec![1.0] };
        let mut x = vec![DVec3::ZERO, DVec3::new(3.0, 0.0, 0.0)];
        let mut v = vec![DVec3::new(-1.0, 1.0, 0.0), DVec3::new(2.0, 0.0, 0.0)];
        let masses = [1.0, 3.0];
        let weights = PointWeights { masses: &masses, pinned: &[false, false] };
        let centre = |x: &[DVec3]| (masses[0] * x[0] + masses[1] * x[1]) / 4.0;
        let momentum = |v: &[DVec3]| masses[0] * v[0] + masses[1] * v[1];
        let kinetic = |v: &[DVec3]| 0.5 * (masses[0] * v[0].length_squared() + masses[1] * v[1].length_squared());
        let (c0, p0, k0) = (centre(&x), momentum(&v), kinetic(&v));
        limit_strain((&mut x, &mut v), &springs, 0, &weights, 1.2);
        assert!(((x[1] - x[0]).length() - 1.2).abs() < 1e-12);
        assert!((centre(&x) - c0).length() < 1e-12);
        assert!((momentum(&v) - p0).length() < 1e-12);
        assert!((v[1] - v[0]).x.abs() < 1e-12, "no separating speed left: {:?}", v);
        assert_eq!((v[0].y, v[1].y), (1.0, 0.0), "the sideways speed stays");
        let lost = 0.5 * 3.0f64.powi(2) / (1.0 + 1.0 / 3.0);
        assert!((k0 - kinetic(&v) - lost).abs() < 1e-12, "{} J lost", k0 - kinetic(&v));
    }
}
