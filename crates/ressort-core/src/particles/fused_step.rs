//! The fused symplectic step of a particle system: `integrate`, `collide` and `retire` in one sweep over
//! the particles, for symplectic Euler under one constant acceleration `g`:
//!
//! ```text
//! v ← v + h g,   x ← x + h v          (lecture §2, symplectic Euler)
//! each collider's response            when the particle is inside a collider or went through one
//! death                               when t ≥ birth + lifetime, or on contact with die_on_collision
//! ```
//!
//! The sweep runs in blocks of [`BLOCK`] particles, three passes per block so the common case runs several
//! lanes at a time:
//! 1. the update on flat coordinates (the same two roundings per coordinate as the `DVec3` form);
//! 2. a flag per particle, "may need attention" (its death time has come, or it is below a static plane
//!    `n·x < offset`, or there are other colliders), and the lowest height of the unflagged ones;
//! 3. the flagged ones, in slot order, take the general path: every collider's response and the death test.
//!
//! The arithmetic and the order of the events are those of the separate phases, so the results are bitwise
//! the same.

use std::sync::Mutex;

use rayon::ThreadPool;

use super::particle_system::{ParticleContacts, ParticleEvent};
use crate::math::{DVec3, Real};
use crate::state::flat_mut;

/// Particles per block: a block's positions, velocities and flags stay in L1 between the passes.
const BLOCK: usize = 512;

/// Particles a thread takes at a time when several sweep together: whole blocks.
const CLAIM: usize = 4 * BLOCK;

/// One fused step of length `step`, ending at time `t`.
pub(super) struct FusedStep<'a> {
    step: Real,
    t: Real,
    /// `h g` once per point of a block, flat: `[h gx, h gy, h gz, h gx, …]`.
    hg: Vec<Real>,
    /// Static planes `(n, offset)`, tested inline.
    planes: &'a [(DVec3, Real)],
    /// Whether there are colliders other than static planes (then every particle takes the general path).
    others: bool,
    contacts: &'a ParticleContacts<'a>,
}

/// What a sweep found: the slots that died (ascending), the contacts, the lowest living height.
pub(super) struct SweepResult {
    pub dead: Vec<usize>,
    pub hits: Vec<ParticleEvent>,
    pub lowest: Real,
}

impl<'a> FusedStep<'a> {
    /// A step of `step` ending at `t` under the acceleration `g`, with the static planes of the colliders
    /// (`others`: whether there are other colliders too).
    pub fn new(
        step: Real,
        t: Real,
        g: DVec3,
        planes: &'a [(DVec3, Real)],
        others: bool,
        contacts: &'a ParticleContacts<'a>,
    ) -> Self {
        let hg = step * g;
        let hg = (0..3 * BLOCK).map(|j| hg[j % 3]).collect();
        Self { step, t, hg, planes, others, contacts }
    }

    /// Sweeps the particles of slots `offset..offset + x.len()`.
    pub fn sweep(&self, offset: usize, x: &mut [DVec3], v: &mut [DVec3], death: &[Real]) -> SweepResult {
        let mut result = SweepResult { dead: Vec::new(), hits: Vec::new(), lowest: Real::INFINITY };
        let mut flags = [0u8; BLOCK];
        // Where the particles started the step, for colliders other than planes (a plane does not use it).
        let mut start = [DVec3::ZERO; BLOCK];
        for (b, ((x, v), death)) in x.chunks_mut(BLOCK).zip(v.chunks_mut(BLOCK)).zip(death.chunks(BLOCK)).enumerate() {
            if self.others {
                start[..x.len()].copy_from_slice(x);
            }
            self.update(x, v);
            let flags = &mut flags[..x.len()];
            let lowest = self.flag(x, death, flags);
            result.lowest = if lowest < result.lowest { lowest } else { result.lowest };
            for i in Self::flagged(flags) {
                let from = self.others.then_some(start[i]);
                self.general_path(offset + b * BLOCK + i, &mut x[i], &mut v[i], from, death[i], &mut result);
            }
        }
        result
    }

    /// Sweeps the particles on the calling thread and the threads of `pool` together. The runs of [`CLAIM`]
    /// particles are shared out in as many contiguous home ranges as there are threads; each thread sweeps
    /// its own range from the front, so it finds its particles in its cache from the step before, then
    /// takes runs from the back of the range with the most left, so a thread that wakes late takes less.
    /// What a sweep finds depends only on its blocks, and runs are whole blocks: the results, put back in
    /// slot order, do not depend on the number of threads or on who swept what.
    pub fn sweep_on_threads(
        &self,
        pool: &ThreadPool,
        x: &mut [DVec3],
        v: &mut [DVec3],
        death: &[Real],
    ) -> Vec<SweepResult> {
        let mut runs: Vec<_> = x
            .chunks_mut(CLAIM)
            .zip(v.chunks_mut(CLAIM))
            .zip(death.chunks(CLAIM))
            .enumerate()
            .map(|(k, ((x, v), death))| Some((k * CLAIM, x, v, death)))
            .collect();
        let threads = pool.current_num_threads();
        let claims = Mutex::new((Claims::new(runs.len(), threads), &mut runs));
        let swept = Mutex::new(Vec::new());
        let take_runs = |home: usize| {
            let mut mine = Vec::new();
            loop {
                let run = {
                    let mut guard = claims.lock().unwrap_or_else(|p| p.into_inner());
                    let (claims, runs) = &mut *guard;
                    let Some(k) = claims.next(home) else { break };
                    runs[k].take()
                };
                if let Some((offset, x, v, death)) = run {
                    mine.push((offset, self.sweep(offset, x, v, death)));
                }
            }
            swept.lock().unwrap_or_else(|p| p.into_inner()).extend(mine);
        };
        pool.in_place_scope(|scope| {
            for home in 1..threads {
                let take_runs = &take_runs;
                scope.spawn(move |_| take_runs(home));
            }
            take_runs(0);
        });
        let mut swept = swept.into_inner().unwrap_or_else(|p| p.into_inner());
        swept.sort_unstable_by_key(|(offset, _)| *offset);
        swept.into_iter().map(|(_, result)| result).collect()
    }

    /// Pass 1: `v ← v + h g`, `x ← x + h v`, coordinate by coordinate over the flat arrays (with `h g`
    /// repeated per point, the loop is plain streams).
    fn update(&self, x: &mut [DVec3], v: &mut [DVec3]) {
        let step = self.step;
        let (x, v) = (flat_mut(x), flat_mut(v));
        let hg = &self.hg[..x.len()];
        let v = &mut v[..x.len()];
        for j in 0..x.len() {
            v[j] += hg[j];
            x[j] += step * v[j];
        }
    }

    /// Pass 2: flags (1) the particles that may need attention and returns the lowest height of the others.
    fn flag(&self, x: &[DVec3], death: &[Real], flags: &mut [u8]) -> Real {
        let t = self.t;
        for (flag, &death) in flags.iter_mut().zip(death) {
            *flag = u8::from(self.others || t >= death);
        }
        for &(n, offset) in self.planes {
            // `n·x − offset − 0 < 0` of `Collider::is_inside`, with the same arithmetic.
            for (flag, x) in flags.iter_mut().zip(x) {
                *flag |= u8::from(n.dot(*x) < offset);
            }
        }
        // Eight running minima, combined at the end: a minimum does not depend on the order (but for the
        // sign of a zero, and the lanes are fixed by the block).
        let mut lowest = [Real::INFINITY; 8];
        let mut lanes = x.chunks_exact(8).zip(flags.chunks_exact(8));
        for (x, flags) in &mut lanes {
            for k in 0..8 {
                let y = if flags[k] == 0 { x[k].y } else { Real::INFINITY };
                lowest[k] = if y < lowest[k] { y } else { lowest[k] };
            }
        }
        let whole = x.len() - x.len() % 8;
        for (x, _) in x[whole..].iter().zip(&flags[whole..]).filter(|(_, f)| **f == 0) {
            lowest[0] = if x.y < lowest[0] { x.y } else { lowest[0] };
        }
        lowest.iter().fold(Real::INFINITY, |m, &y| if y < m { y } else { m })
    }

    /// The slots of `flags` that are set, in order, skipping eight unset flags at a time.
    fn flagged(flags: &[u8]) -> impl Iterator<Item = usize> + '_ {
        flags
            .chunks(8)
            .enumerate()
            .filter(|(_, eight)| eight.iter().fold(0, |a, f| a | f) != 0)
            .flat_map(|(c, eight)| eight.iter().enumerate().filter(|(_, f)| **f != 0).map(move |(k, _)| c * 8 + k))
    }

    /// Pass 3, for one flagged particle of slot `slot` that started the step at `from` (when a collider
    /// uses it): the colliders' response and the death test.
    #[inline(never)]
    fn general_path(
        &self,
        slot: usize,
        x: &mut DVec3,
        v: &mut DVec3,
        from: Option<DVec3>,
        death: Real,
        result: &mut SweepResult,
    ) {
        let near = self.others || self.planes.iter().any(|&(n, o)| n.dot(*x) < o);
        let doomed = near && self.contacts.respond(x, v, from, &mut result.hits);
        if self.t >= death || doomed {
            result.dead.push(slot);
        } else if x.y < result.lowest {
            result.lowest = x.y;
        }
    }
}

/// The runs not yet swept, as one contiguous range `next..end` of run indices per thread.
struct Claims(Vec<(usize, usize)>);

impl Claims {
    /// `runs` runs shared out in `threads` contiguous home ranges.
    fn new(runs: usize, threads: usize) -> Self {
        Self((0..threads).map(|i| (i * runs / threads, (i + 1) * runs / threads)).collect())
    }

    /// The next run for thread `home`: the front of its own range, or else the back of the range with the
    /// most left; `None` when every run is taken.
    fn next(&mut self, home: usize) -> Option<usize> {
        let own = &mut self.0[home];
        if own.0 < own.1 {
            own.0 += 1;
            return Some(own.0 - 1);
        }
        let fullest = self.0.iter_mut().max_by_key(|(next, end)| *end - *next)?;
        (fullest.0 < fullest.1).then(|| {
            fullest.1 -= 1;
            fullest.1
        })
    }
}

#[cfg(test)]
mod tests {
    use super::Claims;

    #[test]
    fn every_run_is_claimed_once_own_runs_first_then_the_fullest_range_from_its_back() {
        // 10 runs on 3 threads: homes 0..3, 3..6, 6..10.
        let mut claims = Claims::new(10, 3);
        assert_eq!(claims.next(1), Some(3), "a thread starts at the front of its own range");
        assert_eq!(claims.next(1), Some(4));
        assert_eq!(claims.next(1), Some(5));
        assert_eq!(claims.next(1), Some(9), "then it takes from the back of the range with the most left");
        let mut taken = vec![3, 4, 5, 9];
        for home in [0, 2, 1, 0, 2, 1, 1, 1] {
            taken.extend(claims.next(home));
        }
        assert_eq!(claims.next(0), None, "nothing is left");
        taken.sort_unstable();
        assert_eq!(taken, (0..10).collect::<Vec<_>>(), "each run exactly once");
    }
}
