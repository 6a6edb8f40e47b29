//! Xoshiro256++ (Blackman & Vigna, "Scrambled linear pseudorandom number generators", 2021), seeded
//! through SplitMix64. Its whole state is four words, so a checkpoint holds it exactly and a resumed run
//! draws the same numbers as an uninterrupted one. Every draw of a particle system happens on one thread
//! in birth order, so results never depend on the thread count.

use crate::math::{DVec3, Real};

/// A seeded pseudorandom generator.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rng {
    s: [u64; 4],
}

/// SplitMix64's output function (Steele, Lea & Flood 2014), used to spread a seed over the state.
fn split_mix(z: &mut u64) -> u64 {
    *z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut x = *z;
    x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 31)
}

impl Rng {
    /// A generator for `seed` and `stream` (e.g. the scene seed and the emitter index): different streams
    /// of one seed are independent sequences.
    pub fn seeded(seed: u64, stream: u64) -> Self {
        let mut stream_state = stream.wrapping_mul(0xD1B5_4A32_D192_ED03);
        let mut z = seed ^ split_mix(&mut stream_state);
        Self { s: [split_mix(&mut z), split_mix(&mut z), split_mix(&mut z), split_mix(&mut z)] }
    }

    /// The exact state, for checkpoints.
    pub fn state(&self) -> [u64; 4] {
        self.s
    }

    /// A generator continuing from a state saved by [`Rng::state`].
    pub fn from_state(s: [u64; 4]) -> Self {
        Self { s }
    }

    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in `[0, 1)`, 53 random bits.
    pub fn uniform(&mut self) -> Real {
        (self.next_u64() >> 11) as Real * (1.0 / (1u64 << 53) as Real)
    }

    /// Uniform in `[−spread, spread]`.
    pub fn symmetric(&mut self, spread: Real) -> Real {
        spread * (2.0 * self.uniform() - 1.0)
    }

    /// Exponentially distributed with rate `rate` (mean `1 / rate`): `−ln(1 − u) / rate`.
    pub fn exponential(&mut self, rate: Real) -> Real {
        -(1.0 - self.uniform()).ln() / rate
    }

    /// A uniformly distributed unit vector: `z = 2u₁ − 1`, `φ = 2π u₂` (Archimedes: z is uniform on a sphere).
    pub fn unit_vector(&mut self) -> DVec3 {
        let z = 2.0 * self.uniform() - 1.0;
        let phi = std::f64::consts::TAU * self.uniform();
        let r = (1.0 - z * z).max(0.0).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_numbers_other_stream_other_numbers() {
        let draw = |seed, stream| {
            let mut r = Rng::seeded(seed, stream);
            (0..8).map(|_| r.next_u64()).collect::<Vec<_>>()
        };
        assert_eq!(draw(7, 0), draw(7, 0));
        assert_ne!(draw(7, 0), draw(7, 1));
        assert_ne!(draw(7, 0), draw(8, 0));
    }

    #[test]
    fn uniform_mean_and_variance_match_the_distribution() {
        let mut r = Rng::seeded(1, 0);
        let n = 200_000;
        let u: Vec<Real> = (0..n).map(|_| r.uniform()).collect();
        let mean = u.iter().sum::<Real>() / n as Real;
        let var = u.iter().map(|x| (x - mean).powi(2)).sum::<Real>() / n as Real;
        // Standard errors: 1/sqrt(12 n) ≈ 6.5e-4 for the mean; bounds at about 5σ.
        assert!((mean - 0.5).abs() < 3.5e-3, "{mean}");
        assert!((var - 1.0 / 12.0).abs() < 2e-3, "{var}");
        assert!(u.iter().all(|&x| (0.0..1.0).contains(&x)));
    }

    #[test]
    fn a_restored_state_continues_the_sequence() {
        let mut a = Rng::seeded(3, 2);
        a.next_u64();
        let mut b = Rng::from_state(a.state());
        assert_eq!(a.next_u64(), b.next_u64());
    }
}
