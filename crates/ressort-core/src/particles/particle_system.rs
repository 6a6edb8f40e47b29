//! A living particle system: the emitter's spec, its particles (structure of arrays, stable 64-bit ids)
//! and the simulation that moves them.
//!
//! One substep of length `h` from `t` (`World::step_frame` calls the phases in this order, system by
//! system, parents before children):
//! ```text
//! emit       own births (burst, rate) at the shape moved to t; children at the parent's events of this
//!            substep; ids counted up from 0; dropped when max_particles are alive
//! integrate  the world's integrator on ẋ = v, v̇ = Σ a_f (restarted when the count changed)
//! collide    colliders' response with the emitter's restitution and friction, or death
//! retire     those whose death time (birth + lifetime) has come, or that died on a collider, are removed by swap-remove
//!            from the highest slot down, after their death events are recorded in slot order
//! ```
//! Every random draw is made on one thread in this order, so a bake is the same for any thread count.

use super::dynamics::ParticleDynamics;
use super::emitter::{EmitterSpec, ParentEvent, RateMode};
use super::fused_step::{FusedStep, SweepResult};
use super::rng::Rng;
use crate::collide::{Collider, ColliderShape};
use crate::error::StepError;
use crate::integrate::StepReport;
use crate::math::{lowest_height, DVec3, Real};
use crate::simulation::{Simulation, SimulationCheckpoint};
use crate::state::State;

/// Most particles a system reserves room for when it is made.
const RESERVED_PARTICLES: usize = 1 << 20;

/// Particles from which the fused kernel runs on every thread.
const FUSED_PARALLEL_MIN: usize = 8192;

/// Where something happened to a particle, for child systems: its place (on a collider's surface for a
/// contact) and its velocity as it arrived.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleEvent {
    pub position: DVec3,
    pub velocity: DVec3,
}

/// Counts since the start.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ParticleTotals {
    pub born: u64,
    pub died: u64,
    /// Births refused because `max_particles` were alive.
    pub dropped: u64,
}

/// The collision response of one particle against every collider, with the emitter's coefficients: the
/// phase `collide`, and the fused kernel's general path (kept out of its loop: most particles touch nothing).
pub(super) struct ParticleContacts<'a> {
    colliders: &'a [Collider],
    spec: &'a EmitterSpec,
    h: Real,
}

impl ParticleContacts<'_> {
    /// Every collider's response to one particle, recording the contacts; whether it dies of one. `from` is
    /// where the particle was at the start of the step, when known: one that went through a face of a mesh
    /// collider is caught too.
    #[cold]
    #[inline(never)]
    pub(super) fn respond(
        &self,
        x: &mut DVec3,
        v: &mut DVec3,
        from: Option<DVec3>,
        hits: &mut Vec<ParticleEvent>,
    ) -> bool {
        let mut doomed = false;
        for c in self.colliders {
            if !c.is_inside(*x, 0.0) && !from.is_some_and(|from| c.went_through(from, *x)) {
                continue;
            }
            let velocity = *v;
            if self.spec.die_on_collision {
                doomed = true;
            } else {
                let mu = self.spec.friction.unwrap_or(c.friction);
                let e = self.spec.restitution.unwrap_or(c.restitution);
                c.respond_from(x, v, from, 0.0, mu, e, self.h);
            }
            hits.push(ParticleEvent { position: c.closest_point(*x), velocity });
        }
        doomed
    }
}

/// Everything needed to continue a particle system bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub struct ParticleSystemCheckpoint {
    pub simulation: SimulationCheckpoint,
    pub mass: Vec<Real>,
    pub ids: Vec<u64>,
    /// Birth and death times [s].
    pub birth: Vec<Real>,
    pub death: Vec<Real>,
    pub rng: [u64; 4],
    /// Accumulate mode: births owed; Poisson mode: time to the next birth [s].
    pub accumulator: Real,
    pub trail_accumulator: Real,
    pub next_id: u64,
    pub burst_done: bool,
    pub totals: ParticleTotals,
}

/// Per-particle attributes of the current state, in slot order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParticleAttributes {
    pub ids: Vec<u64>,
    /// [s]
    pub age: Vec<Real>,
    /// [m]
    pub size: Vec<Real>,
    pub color: Vec<[Real; 4]>,
}

/// One particle system of a world.
pub struct ParticleSystem {
    pub name: String,
    spec: EmitterSpec,
    simulation: Simulation,
    ids: Vec<u64>,
    /// Birth time of each particle, and the time it dies (birth + lifetime) [s]: ages need no update per step.
    birth: Vec<Real>,
    death: Vec<Real>,
    /// Slots that touched a collider this substep with `die_on_collision`.
    doomed: Vec<bool>,
    rng: Rng,
    accumulator: Real,
    trail_accumulator: Real,
    next_id: u64,
    burst_done: bool,
    totals: ParticleTotals,
    /// Events of the last substep, read by child systems.
    deaths: Vec<ParticleEvent>,
    collisions: Vec<ParticleEvent>,
    /// The lowest height of the living particles, when the fused kernel found it and nothing moved since.
    lowest: Option<Real>,
    /// Whether [`ParticleSystem::run_fused`] may run (on unless turned off, e.g. to compare with the phases).
    fused: bool,
    /// Where the particles were at the start of the last `integrate`, when asked to keep it (colliders other
    /// than planes push a point out the way it came, and meshes catch one that went through a face).
    start: Vec<DVec3>,
}

impl ParticleSystem {
    /// `simulation` must run a [`ParticleDynamics`] with no particles; `seed` and `stream` choose the
    /// random sequence (the scene seed and the system's index).
    pub fn new(name: String, spec: EmitterSpec, simulation: Simulation, seed: u64, stream: u64) -> Self {
        let mut rng = Rng::seeded(seed, stream);
        let accumulator = match spec.rate_mode {
            RateMode::Poisson if spec.rate > 0.0 => rng.exponential(spec.rate),
            _ => 0.0,
        };
        // Room for the particles the system may hold (up to a million up front), so births do not move the
        // arrays while the system grows.
        let room = spec.max_particles.min(RESERVED_PARTICLES);
        let mut simulation = simulation;
        simulation.modify_system::<ParticleDynamics>(|state, dynamics| {
            state.points.x.reserve(room);
            state.points.v.reserve(room);
            dynamics.mass.reserve(room);
        });
        Self {
            name,
            spec,
            simulation,
            ids: Vec::with_capacity(room),
            birth: Vec::with_capacity(room),
            death: Vec::with_capacity(room),
            doomed: Vec::with_capacity(room),
            rng,
            accumulator,
            trail_accumulator: 0.0,
            next_id: 0,
            burst_done: false,
            totals: ParticleTotals::default(),
            deaths: Vec::new(),
            collisions: Vec::new(),
            lowest: None,
            fused: true,
            start: Vec::new(),
        }
    }

    /// The lowest y of the living particles [m] (∞ with none).
    pub fn lowest_height(&self) -> Real {
        self.lowest.unwrap_or_else(|| lowest_height(&self.state().points.x))
    }

    /// Drops what the integrator derived from the state (at a frame boundary, so a resumed run continues
    /// like an uninterrupted one).
    pub fn invalidate_derived(&mut self) {
        self.simulation.invalidate_derived();
    }

    /// Turns the fused symplectic kernel on or off (the results are the same; only the speed differs).
    pub fn set_fused(&mut self, on: bool) {
        self.fused = on;
    }

    pub fn spec(&self) -> &EmitterSpec {
        &self.spec
    }

    pub fn simulation(&self) -> &Simulation {
        &self.simulation
    }

    pub fn state(&self) -> &State {
        self.simulation.state()
    }

    pub fn len(&self) -> usize {
        self.ids.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    pub fn totals(&self) -> ParticleTotals {
        self.totals
    }

    pub fn ids(&self) -> &[u64] {
        &self.ids
    }

    /// Ages at the current time [s].
    pub fn ages(&self) -> Vec<Real> {
        let now = self.state().time;
        self.birth.iter().map(|b| now - b).collect()
    }

    /// Lifetimes drawn at birth [s] (death − birth, to rounding).
    pub fn lifetimes(&self) -> Vec<Real> {
        self.birth.iter().zip(&self.death).map(|(b, d)| d - b).collect()
    }

    /// Ids, ages, and the size and colour ramps at each particle's normalised age.
    pub fn attributes(&self) -> ParticleAttributes {
        let age = self.ages();
        let life = |i: usize| {
            let lifetime = self.death[i] - self.birth[i];
            if lifetime > 0.0 {
                age[i] / lifetime
            } else {
                1.0
            }
        };
        let life: Vec<Real> = (0..self.len()).map(life).collect();
        ParticleAttributes {
            ids: self.ids.clone(),
            size: life.iter().map(|&s| self.spec.size.at(s)[0]).collect(),
            color: life.iter().map(|&s| self.spec.color.at(s)).collect(),
            age,
        }
    }

    /// The phase `emit` for the substep starting at `t` of length `h`; `parent` is the parent system when
    /// the spec has one.
    pub fn emit(&mut self, t: Real, h: Real, parent: Option<&ParticleSystem>) {
        self.lowest = None;
        // Only the births there is room for are drawn (so a huge rate costs no time): the rest are dropped.
        let room = self.spec.max_particles.saturating_sub(self.ids.len());
        let mut births: Vec<(DVec3, DVec3)> = Vec::new(); // (position, velocity)
        let offered = match (self.spec.parent, parent) {
            (Some(link), Some(parent)) => self.child_births(link.event, parent, h, room, &mut births),
            _ => self.own_births(t, h, room, &mut births),
        };
        let kept = births.len();
        self.totals.dropped += (offered - kept) as u64;
        if kept == 0 {
            return;
        }
        let Self { spec, rng, ids, birth, death, doomed, next_id, totals, .. } = self;
        totals.born += kept as u64;
        let new_lifetimes: Vec<Real> = (0..kept).map(|_| spec.sample_lifetime(rng)).collect();
        for l in new_lifetimes {
            ids.push(*next_id);
            *next_id += 1;
            birth.push(t);
            death.push(t + l);
            doomed.push(false);
        }
        let mass = spec.mass;
        self.simulation.modify_system::<ParticleDynamics>(|state, dynamics| {
            for &(x, v) in &births {
                state.points.x.push(x);
                state.points.v.push(v);
                dynamics.mass.push(mass);
            }
        });
    }

    /// Draws at most `room` of this substep's own births into `births`; returns how many were due.
    fn own_births(&mut self, t: Real, h: Real, room: usize, births: &mut Vec<(DVec3, DVec3)>) -> usize {
        let spec = &self.spec;
        let mut count = 0;
        if !self.burst_done {
            count += spec.burst;
            self.burst_done = true;
        }
        if spec.rate > 0.0 {
            match spec.rate_mode {
                RateMode::Accumulate => {
                    self.accumulator += spec.rate * h;
                    let n = self.accumulator.floor();
                    self.accumulator -= n;
                    count += n as usize;
                }
                RateMode::Poisson => {
                    while self.accumulator < h {
                        count += 1;
                        self.accumulator += self.rng.exponential(spec.rate);
                    }
                    self.accumulator -= h;
                }
            }
        }
        let (translation, emitter_velocity) = spec.motion_at(t);
        let center = spec.shape.center() + translation;
        for _ in 0..count.min(room) {
            let mut place = spec.shape.sample(&mut self.rng, spec.needs_normal());
            place.position += translation;
            let v = spec.sample_velocity(&place, center, &mut self.rng) + spec.inherit_velocity * emitter_velocity;
            births.push((place.position, v));
        }
        count
    }

    /// Draws at most `room` births at the parent's events into `births`; returns how many were due.
    fn child_births(
        &mut self,
        event: ParentEvent,
        parent: &ParticleSystem,
        h: Real,
        room: usize,
        births: &mut Vec<(DVec3, DVec3)>,
    ) -> usize {
        let spec = &self.spec;
        let born_at = |e: &ParticleEvent, rng: &mut Rng, births: &mut Vec<(DVec3, DVec3)>| {
            let mut place = spec.shape.sample(rng, spec.needs_normal());
            place.position += e.position;
            let v = spec.sample_velocity(&place, e.position, rng) + spec.inherit_velocity * e.velocity;
            births.push((place.position, v));
        };
        match event {
            ParentEvent::Death { count } | ParentEvent::Collision { count } => {
                let events =
                    if matches!(event, ParentEvent::Death { .. }) { &parent.deaths } else { &parent.collisions };
                'events: for e in events {
                    for _ in 0..count {
                        if births.len() == room {
                            break 'events;
                        }
                        born_at(e, &mut self.rng, births);
                    }
                }
                events.len() * count
            }
            ParentEvent::Life { rate } => {
                // ⌊a + rate·h·N⌋ births over the N living parents, each at a parent drawn uniformly.
                let n = parent.len();
                self.trail_accumulator += rate * h * n as Real;
                let count = self.trail_accumulator.floor();
                self.trail_accumulator -= count;
                let state = parent.state();
                for _ in 0..(count as usize).min(room) {
                    let k = ((self.rng.uniform() * n as Real) as usize).min(n - 1);
                    let e = ParticleEvent { position: state.points.x[k], velocity: state.points.v[k] };
                    born_at(&e, &mut self.rng, births);
                }
                count as usize
            }
        }
    }

    /// The phase `integrate`: up to time `t`, keeping where the particles started when `keep_start` (the
    /// colliders of the `collide` to come use it: [`Collider::uses_step_start`]).
    pub fn integrate(&mut self, t: Real, keep_start: bool) -> Result<StepReport, StepError> {
        self.lowest = None;
        if self.is_empty() {
            self.simulation.modify_system::<ParticleDynamics>(|state, _| state.time = t);
            return Ok(StepReport::default());
        }
        self.start.clear();
        if keep_start {
            self.start.extend_from_slice(&self.simulation.state().points.x);
        }
        self.simulation.advance_to(t)
    }

    /// Checks the particles for a runaway before the frame is reported (see [`Simulation::verify`]).
    pub fn verify(&mut self) -> Result<(), StepError> {
        self.simulation.verify()
    }

    /// The phase `collide`: every collider's response after a step of `h` (or death on contact).
    pub fn collide(&mut self, colliders: &[Collider], h: Real) {
        self.lowest = None;
        self.collisions.clear();
        if colliders.is_empty() || self.is_empty() {
            return;
        }
        let Self { spec, doomed, collisions, start, .. } = self;
        let contacts = ParticleContacts { colliders, spec, h };
        self.simulation.modify_system::<ParticleDynamics>(|state, _| {
            for (i, (x, v)) in state.points.x.iter_mut().zip(state.points.v.iter_mut()).enumerate() {
                if contacts.respond(x, v, start.get(i).copied(), collisions) {
                    doomed[i] = true;
                }
            }
        });
    }

    /// The phase `retire` at the end `t` of the substep: those with `t ≥ birth + lifetime` (or that died on a
    /// collider) are recorded as events and removed.
    pub fn retire(&mut self, t: Real) {
        self.lowest = None;
        let dead: Vec<usize> = (0..self.len()).filter(|&i| t >= self.death[i] || self.doomed[i]).collect();
        self.remove(&dead);
    }

    /// Records the deaths of the slots `dead` (ascending) and removes them, from the highest slot down.
    fn remove(&mut self, dead: &[usize]) {
        self.deaths.clear();
        if dead.is_empty() {
            return;
        }
        self.totals.died += dead.len() as u64;
        let Self { ids, birth, death, doomed, deaths, .. } = self;
        self.simulation.modify_system::<ParticleDynamics>(|state, dynamics| {
            for &i in dead {
                deaths.push(ParticleEvent { position: state.points.x[i], velocity: state.points.v[i] });
            }
            for &i in dead.iter().rev() {
                state.points.x.swap_remove(i);
                state.points.v.swap_remove(i);
                dynamics.mass.swap_remove(i);
                ids.swap_remove(i);
                birth.swap_remove(i);
                death.swap_remove(i);
                doomed.swap_remove(i);
            }
        });
    }

    /// Wakes a thread ahead of the fused kernel when it will run on several (see
    /// [`Simulation::wake_threads`]), so it is running by the time `emit` is done.
    pub fn wake_threads(&self) {
        if self.fused && self.len() >= FUSED_PARALLEL_MIN {
            self.simulation.wake_threads();
        }
    }

    /// `integrate`, `collide` and `retire` in one sweep over the particles ([`FusedStep`]), when the
    /// integrator is symplectic Euler, the acceleration a constant `g` and the step `h` one integrator step;
    /// bitwise the same results as the separate phases, swept by the calling thread and the pool together
    /// for large systems. Returns `None` (nothing done) when it does not apply.
    pub fn run_fused(&mut self, t: Real, h: Real, colliders: &[Collider]) -> Option<StepReport> {
        let simulation = &self.simulation;
        // The integrator's step is what is left to `t` (the simulation lands on `t` exactly), as in `advance_to`.
        let step = t - simulation.state().time;
        let fusable = self.fused
            && simulation.integrator_is_kick_drift()
            && step > 1e-9 * simulation.dt()
            && step < simulation.dt() * (1.0 + 1e-6)
            && !self.is_empty();
        let g = simulation
            .system()
            .as_any()
            .downcast_ref::<ParticleDynamics>()
            .and_then(ParticleDynamics::constant_acceleration);
        let (true, Some(g)) = (fusable, g) else { return None };
        let spec = &self.spec;
        let death = &self.death;
        // Static planes are tested inline; a particle near any other collider takes the general path.
        let planes: Vec<(DVec3, Real)> = colliders
            .iter()
            .filter_map(|c| match c.shape {
                ColliderShape::Plane { normal, offset } if !c.is_moving() => Some((normal, offset)),
                _ => None,
            })
            .collect();
        let others = planes.len() < colliders.len();
        let contacts = ParticleContacts { colliders, spec, h };
        let fused = FusedStep::new(step, t, g, &planes, others, &contacts);
        let mut found: Vec<SweepResult> = Vec::new();
        self.simulation.modify_system_on_threads::<ParticleDynamics>(|state, _, pool| {
            let (x, v) = (&mut state.points.x[..], &mut state.points.v[..]);
            match pool.filter(|_| x.len() >= FUSED_PARALLEL_MIN) {
                Some(pool) => found = fused.sweep_on_threads(pool, x, v, death),
                None => found.push(fused.sweep(0, x, v, death)),
            }
            state.time = t;
        });
        self.collisions.clear();
        let mut dead = Vec::new();
        let mut lowest = Real::INFINITY;
        for found in found {
            dead.extend(found.dead);
            self.collisions.extend(found.hits);
            lowest = if found.lowest < lowest { found.lowest } else { lowest };
        }
        self.remove(&dead);
        self.lowest = Some(lowest);
        let report = StepReport { steps_accepted: 1, function_evaluations: 1, last_dt: step, ..Default::default() };
        self.simulation.record_step(&report);
        Some(report)
    }

    pub fn checkpoint(&self) -> ParticleSystemCheckpoint {
        ParticleSystemCheckpoint {
            simulation: self.simulation.checkpoint(),
            mass: self.simulation.system().particle_mass().map(<[Real]>::to_vec).unwrap_or_default(),
            ids: self.ids.clone(),
            birth: self.birth.clone(),
            death: self.death.clone(),
            rng: self.rng.state(),
            accumulator: self.accumulator,
            trail_accumulator: self.trail_accumulator,
            next_id: self.next_id,
            burst_done: self.burst_done,
            totals: self.totals,
        }
    }

    /// Continues from a checkpoint of a system built from the same spec.
    pub fn restore(&mut self, c: &ParticleSystemCheckpoint) -> Result<(), crate::SimulationError> {
        self.lowest = None;
        let n = c.ids.len();
        if [c.mass.len(), c.birth.len(), c.death.len(), c.simulation.state.particle_count()].iter().any(|&l| l != n) {
            return Err(crate::SimulationError::StateMismatch {
                system: n,
                state: c.simulation.state.particle_count(),
            });
        }
        self.simulation.modify_system::<ParticleDynamics>(|state, dynamics| {
            state.assign(&c.simulation.state);
            dynamics.mass.clone_from(&c.mass);
        });
        self.simulation.restore(&c.simulation)?;
        self.ids.clone_from(&c.ids);
        self.birth.clone_from(&c.birth);
        self.death.clone_from(&c.death);
        self.doomed = vec![false; n];
        self.rng = Rng::from_state(c.rng);
        self.accumulator = c.accumulator;
        self.trail_accumulator = c.trail_accumulator;
        self.next_id = c.next_id;
        self.burst_done = c.burst_done;
        self.totals = c.totals;
        self.deaths.clear();
        self.collisions.clear();
        Ok(())
    }

    /// The contacts of the last substep, in slot order (where children born on collision start).
    pub fn collision_events(&self) -> &[ParticleEvent] {
        &self.collisions
    }

    /// The slot of the particle with id `id`, if alive.
    pub fn slot_of(&self, id: u64) -> Option<usize> {
        self.ids.iter().position(|&i| i == id)
    }
}

/// A simulation ready for [`ParticleSystem::new`]: no particles yet, the given fields.
pub fn empty_dynamics(fields: Vec<super::fields::ParticleField>) -> (Box<ParticleDynamics>, State) {
    (Box::new(ParticleDynamics { mass: Vec::new(), fields }), State::default())
}
