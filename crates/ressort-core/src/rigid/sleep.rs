//! Islands and sleeping: bodies that have been at rest for a while stop costing anything.
//!
//! After each substep's solve the dynamic bodies are grouped into islands, the sets connected through
//! contacts that carry an impulse and through joints (union–find, in index order). An island whose every
//! body has moved slower than the tolerances (`|v| < 5 cm/s`, `|ω| < 0.1 rad/s`, Box2D's and Jolt's order of
//! magnitude) for `time_to_sleep` (0.5 s) falls asleep as one: its momenta are set to zero and, while it
//! sleeps, the free motion leaves it where it is (the World puts it back), the contact finder skips its pairs
//! with other sleeping bodies and with colliders, and the solver sees it as fixed. An island that touches a
//! moving kinematic body never falls asleep.
//!
//! It wakes, whole, when an awake body or a moving kinematic body comes within contact reach of one of its
//! bodies (the contacts are then found again with it awake, so it meets the ground in the same substep), when
//! a point touches one of them (`world/body_points.rs`), or when one of its joints breaks. The state of every body (asleep, its time at rest, its island) is part of
//! the checkpoint: a resumed run sleeps and wakes as an uninterrupted one.

use crate::math::{DVec3, Real};
use crate::state::Bodies;

use super::dynamics::RigidBodies;

/// The tolerances and the time of sleeping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SleepSettings {
    pub enabled: bool,
    /// Slower than this a body counts as at rest [m/s].
    pub linear_tolerance: Real,
    /// [rad/s].
    pub angular_tolerance: Real,
    /// An island at rest this long falls asleep [s].
    pub time_to_sleep: Real,
}

impl Default for SleepSettings {
    fn default() -> Self {
        Self { enabled: true, linear_tolerance: 0.05, angular_tolerance: 0.1, time_to_sleep: 0.5 }
    }
}

/// Each body's island, time at rest and whether it sleeps.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sleep {
    pub settings: SleepSettings,
    island: Vec<usize>,
    rest: Vec<Real>,
    asleep: Vec<bool>,
}

/// The root of `i` in the union–find forest `parent`, with path halving.
fn root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

impl Sleep {
    pub fn new(settings: SleepSettings) -> Self {
        Self { settings, ..Self::default() }
    }

    /// Whether body `i` sleeps.
    pub fn is_asleep(&self, i: usize) -> bool {
        self.asleep.get(i).copied().unwrap_or(false)
    }

    /// Which bodies sleep (empty before the first substep).
    pub fn asleep(&self) -> &[bool] {
        &self.asleep
    }

    /// How many bodies sleep.
    pub fn count(&self) -> usize {
        self.asleep.iter().filter(|&&a| a).count()
    }

    fn fit(&mut self, n: usize) {
        if self.island.len() != n {
            self.island = (0..n).collect();
            self.rest = vec![0.0; n];
            self.asleep = vec![false; n];
        }
    }

    /// Wakes the islands of the sleeping bodies in `pairs` whose other side is awake and dynamic, or a
    /// kinematic body moving faster than the tolerance (`moving[i]`); returns whether any woke.
    pub fn wake_touched(&mut self, bodies: &RigidBodies, moving: &[(DVec3, DVec3)], pairs: &[(usize, usize)]) -> bool {
        self.fit(bodies.len());
        let stirs = |s: &Self, i: usize| {
            if bodies.bodies[i].is_dynamic() {
                !s.asleep[i]
            } else {
                let (v, w) = moving.get(i).copied().unwrap_or_default();
                v.length() > s.settings.linear_tolerance || w.length() > s.settings.angular_tolerance
            }
        };
        let mut islands = Vec::new();
        for &(a, b) in pairs {
            for (sleeper, other) in [(a, b), (b, a)] {
                if self.asleep[sleeper] && stirs(self, other) {
                    islands.push(self.island[sleeper]);
                }
            }
        }
        self.wake_islands(&islands)
    }

    /// Wakes every body of the islands `islands`; returns whether any was asleep.
    pub fn wake_islands(&mut self, islands: &[usize]) -> bool {
        let mut woke = false;
        for i in 0..self.asleep.len() {
            if islands.contains(&self.island[i]) {
                woke |= self.asleep[i];
                self.asleep[i] = false;
                self.rest[i] = 0.0;
            }
        }
        woke
    }

    /// The island of body `i`.
    pub fn island_of(&self, i: usize) -> usize {
        self.island.get(i).copied().unwrap_or(i)
    }

    /// After a substep of `h`: the islands of the dynamic bodies linked by `links` (touching contacts and
    /// joints between two bodies), their time at rest, and those that fall asleep (their momenta zeroed);
    /// `restless` are bodies that touch a moving kinematic body.
    pub fn update(
        &mut self,
        bodies: &RigidBodies,
        state: &mut Bodies,
        links: &[(usize, usize)],
        restless: &[usize],
        h: Real,
    ) {
        let n = bodies.len();
        self.fit(n);
        let mut parent: Vec<usize> = (0..n).collect();
        for &(a, b) in links {
            if bodies.bodies[a].is_dynamic() && bodies.bodies[b].is_dynamic() {
                let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
                parent[ra.max(rb)] = ra.min(rb);
            }
        }
        // Each island is named by its lowest body; it is at rest when every body is.
        let mut quiet = vec![true; n];
        for i in 0..n {
            self.island[i] = root(&mut parent, i);
            if !bodies.bodies[i].is_dynamic() {
                continue;
            }
            let (v, w) = (bodies.velocity(state, i), bodies.angular_velocity(state, i));
            let still = v.length() < self.settings.linear_tolerance && w.length() < self.settings.angular_tolerance;
            if !still || restless.contains(&i) {
                quiet[self.island[i]] = false;
            }
        }
        let mut ready = vec![true; n];
        for i in (0..n).filter(|&i| bodies.bodies[i].is_dynamic()) {
            self.rest[i] = if quiet[self.island[i]] { self.rest[i] + h } else { 0.0 };
            ready[self.island[i]] &= self.rest[i] >= self.settings.time_to_sleep;
        }
        for i in (0..n).filter(|&i| bodies.bodies[i].is_dynamic()) {
            if ready[self.island[i]] && !self.asleep[i] {
                self.asleep[i] = true;
                state.p[i] = DVec3::ZERO;
                state.l[i] = DVec3::ZERO;
            }
        }
    }

    /// Each body's state as checkpoint words: the count, then per body its island, time at rest and flag.
    pub fn checkpoint(&self) -> Vec<Real> {
        let mut words = vec![Real::from_bits(self.asleep.len() as u64)];
        for i in 0..self.asleep.len() {
            words.extend([
                Real::from_bits(self.island[i] as u64),
                self.rest[i],
                Real::from_bits(u64::from(self.asleep[i])),
            ]);
        }
        words
    }

    /// Reads what [`Sleep::checkpoint`] wrote; `None` when the words are inconsistent.
    pub fn restore(&mut self, words: &mut dyn Iterator<Item = Real>) -> Option<()> {
        let n = words.next()?.to_bits() as usize;
        let (mut island, mut rest, mut asleep) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..n.min(1 << 24) {
            island.push(words.next()?.to_bits() as usize);
            rest.push(words.next()?);
            asleep.push(match words.next()?.to_bits() {
                0 => false,
                1 => true,
                _ => return None,
            });
        }
        if island.iter().any(|&k| k >= n) {
            return None;
        }
        (self.island, self.rest, self.asleep) = (island, rest, asleep);
        Some(())
    }
}
