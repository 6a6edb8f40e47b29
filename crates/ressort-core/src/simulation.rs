//! The driver: one system, one integrator, its state, accumulated statistics and blow-up checks.
//!
//! `World` (scene files, many objects, colliders, frames) builds on this; scripts use it directly.

use std::sync::Arc;

use crate::error::StepError;
use crate::integrate::{
    build_integrator, Contact, Integrator, IntegratorKind, IntegratorOptions, OptionError, StepLogEntry, StepReport,
};
use crate::math::{DVec3, Real};
use crate::stability::StabilityAdvice;
use crate::state::State;
use crate::system::{Energy, System};

/// Why a simulation could not be built.
#[derive(Debug)]
pub enum SimulationError {
    /// An integrator option or the step is invalid.
    Option(OptionError),
    /// The state does not match the system.
    StateMismatch { system: usize, state: usize },
    /// The state and the system have different numbers of rigid bodies.
    BodyCountMismatch { system: usize, state: usize },
    /// The thread pool could not be started.
    Threads(String),
}

impl std::fmt::Display for SimulationError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Option(e) => e.fmt(f),
            Self::StateMismatch { system, state } => {
                write!(f, "the state has {state} points but the system has {system}")
            }
            Self::BodyCountMismatch { system, state } => {
                write!(f, "the state has {state} rigid bodies but the system has {system}")
            }
            Self::Threads(e) => write!(f, "threads: {e}"),
        }
    }
}

impl std::error::Error for SimulationError {}

impl From<OptionError> for SimulationError {
    fn from(e: OptionError) -> Self {
        Self::Option(e)
    }
}

/// The runaway-energy check runs once every this many accepted steps (non-finite values are caught at every
/// step): evaluating the energy costs about as much as a force evaluation, and a blow-up grows
/// geometrically, so it is caught a few steps later at a fraction of the cost. Counted on the accepted
/// steps, which a checkpoint carries, so a resumed run checks at the same steps.
const ENERGY_CHECK_INTERVAL: u64 = 8;

/// A snapshot of a run: state, statistics and the integrator's carried values.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationCheckpoint {
    pub state: State,
    pub stats: StepReport,
    pub integrator: Vec<Real>,
}

/// Energy may not grow by more than this factor of the system's energy scale (see [`energy_scale`]), plus
/// the work its surroundings may do ([`Simulation::allow_energy_gain`]), before a run is declared unstable: a
/// passive system never gains energy, and a sound step keeps its energy error a small part of that scale.
const RUNAWAY_ENERGY_FACTOR: Real = 10.0;

/// And this much per kilogram of mass (the energy of a 10 m fall), for what the scale cannot see: work done
/// through pins that move, a state set from outside.
const RUNAWAY_ENERGY_PER_KG: Real = 100.0;

/// The initial energy of `state` and the most the runaway check allows: ten times the system's energy scale,
/// 100 J per kilogram, and the work its surroundings may do.
fn energy_limit(system: &dyn System, state: &State, surroundings_work: Real) -> Option<(Real, Real)> {
    system.energy(state).map(|e| {
        let bodies = system.rigid_bodies().map_or(0.0, |b| b.dynamic_mass());
        let mass: Real = system.particle_mass().map_or(0.0, |m| m.iter().sum::<Real>()) + bodies;
        let allowed = RUNAWAY_ENERGY_FACTOR * energy_scale(system, state, e) + RUNAWAY_ENERGY_PER_KG * mass;
        (e.total(), e.total() + allowed + surroundings_work)
    })
}

/// The energy a system can trade in its motion, from its initial state, independent of where the origin of
/// the potential is: the kinetic energy plus the work the initial forces on the free points can do over the
/// system's extent (at least 1 m, so a single falling point has a scale: its weight times a metre),
/// `E_s = KE₀ + Σ|f_i(x₀, v₀)| · max(L, 1 m)`, rigid bodies' weights among the forces and their centres in
/// the extent. Gravity contributes `m g L`, a stretched spring at least its elastic energy. Systems that are
/// not mechanical fall back to `|KE₀| + |PE₀|`.
fn energy_scale(system: &dyn System, state: &State, e: Energy) -> Real {
    let Some(m) = system.mechanical() else { return e.kinetic.abs() + e.potential.abs() };
    let x = state.dof_positions();
    let mut f = vec![DVec3::ZERO; x.len()];
    m.total_forces(state, &mut f);
    let free = |i: &usize| !m.is_pinned(*i);
    let mut load: Real = (0..x.len()).filter(free).map(|i| f[i].length()).sum();
    let mut centres = Vec::new();
    if let Some(bodies) = system.rigid_bodies() {
        for (i, body) in bodies.bodies.iter().enumerate().filter(|(_, b)| b.is_dynamic()) {
            load += (body.mass * body.gravity_scale * bodies.gravity).length();
            centres.push(state.bodies.x[i]);
        }
    }
    let extent = crate::math::extent((0..x.len()).filter(free).map(|i| x[i]).chain(centres));
    e.kinetic.abs() + load * extent.max(1.0)
}

/// A position [m] or velocity [m/s] of a point beyond this has run away, whatever the energy says
/// (particle systems gain energy with every birth, and a field can feed one without bound): a thousand
/// times the largest coordinate a scene may have, and past what a float32 frame holds to the metre.
pub const RUNAWAY_MAGNITUDE: Real = 1e9;

/// A system advanced in time by one integrator.
pub struct Simulation {
    system: Box<dyn System>,
    kind: IntegratorKind,
    integrator: Box<dyn Integrator>,
    state: State,
    initial_state: State,
    /// The state before the current integrator call, restored when the call fails.
    last_good: State,
    /// The state at the last passing runaway check ([`Simulation::verify`], or every
    /// `ENERGY_CHECK_INTERVAL` accepted steps): a runaway found later goes back to it, not to a state that
    /// was already running away but not yet checked.
    verified: State,
    dt: Real,
    stats: StepReport,
    check_energy: bool,
    /// The initial energy and the most the runaway check allows.
    energy_limit: Option<(Real, Real)>,
    /// What [`Simulation::allow_energy_gain`] added to the limit.
    surroundings_work: Real,
    /// Whether the integrator chooses its own steps (rk45 with `adaptive = false` does not).
    adaptive: bool,
    /// Threads for systems large enough to run kernels in parallel; small systems step on the caller's
    /// thread (a hand-off to a pool costs microseconds per step). Results are identical either way.
    pool: Option<Arc<rayon::ThreadPool>>,
}

/// Systems with fewer points step on the caller's thread: every parallel kernel has a threshold above
/// this, so they would run serially anyway.
const POOL_MIN_PARTICLES: usize = 1024;

impl Simulation {
    /// `dt` is the step of fixed-step schemes, and the output interval of `step()` for adaptive ones.
    /// `threads = 0` uses every core; the result does not depend on it.
    pub fn new(
        system: Box<dyn System>,
        state: State,
        kind: IntegratorKind,
        options: &IntegratorOptions,
        dt: Real,
        threads: usize,
    ) -> Result<Self, SimulationError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(
                OptionError { option: "dt", message: format!("{dt} is not valid; must be finite and > 0 s") }.into()
            );
        }
        if system.particle_count() != state.particle_count() {
            return Err(SimulationError::StateMismatch {
                system: system.particle_count(),
                state: state.particle_count(),
            });
        }
        let bodies = system.rigid_bodies().map_or(0, |b| b.len());
        if bodies != state.body_count() {
            return Err(SimulationError::BodyCountMismatch { system: bodies, state: state.body_count() });
        }
        let integrator = build_integrator(kind, options)?;
        let pool = if system.particle_count() >= POOL_MIN_PARTICLES {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build();
            Some(Arc::new(pool.map_err(|e| SimulationError::Threads(e.to_string()))?))
        } else {
            None
        };
        let adaptive = kind.is_adaptive() && (kind != IntegratorKind::Rk45 || options.adaptive);
        let energy_limit = energy_limit(&*system, &state, 0.0);
        Ok(Self {
            system,
            kind,
            integrator,
            initial_state: state.clone(),
            last_good: state.clone(),
            verified: state.clone(),
            state,
            dt,
            stats: StepReport::default(),
            check_energy: true,
            energy_limit,
            surroundings_work: 0.0,
            adaptive,
            pool,
        })
    }

    /// Raises the energy the runaway check allows by `joules`: the work the system's surroundings may do on
    /// it (wind, pins and colliders that move), which the system's own energy scale does not know.
    pub fn allow_energy_gain(&mut self, joules: Real) {
        let joules = joules.max(0.0);
        self.surroundings_work += joules;
        if let Some((_, limit)) = &mut self.energy_limit {
            *limit += joules;
        }
    }

    /// Starts the run again from `state` (the same layout): the runaway check and the stability advisor then
    /// measure from it, the integrator starts afresh; the time is the state's, the statistics go on.
    pub fn start_from(&mut self, state: State) -> Result<(), SimulationError> {
        if state.particle_count() != self.state.particle_count() {
            return Err(SimulationError::StateMismatch {
                system: self.state.particle_count(),
                state: state.particle_count(),
            });
        }
        self.energy_limit = energy_limit(self.system.as_ref(), &state, self.surroundings_work);
        for copy in [&mut self.initial_state, &mut self.last_good, &mut self.verified] {
            copy.assign(&state);
        }
        self.state = state;
        self.integrator.reset();
        Ok(())
    }

    /// Turns the runaway-energy check off (non-finite values are always caught). For studies that want
    /// to watch an unstable scheme diverge.
    pub fn set_check_energy(&mut self, on: bool) {
        self.check_energy = on;
    }

    /// The integrator's kind.
    pub fn integrator_kind(&self) -> IntegratorKind {
        self.kind
    }

    /// The step (or output interval) [s].
    pub fn dt(&self) -> Real {
        self.dt
    }

    /// Current state: always finite; after a failed step, the last good state.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// The system.
    pub fn system(&self) -> &dyn System {
        self.system.as_ref()
    }

    /// Statistics accumulated since the start.
    pub fn stats(&self) -> &StepReport {
        &self.stats
    }

    /// Internal steps logged by an adaptive integrator.
    pub fn step_log(&self) -> &[StepLogEntry] {
        self.integrator.step_log()
    }

    /// Energy of the current state, when the system defines it.
    pub fn energy(&self) -> Option<Energy> {
        self.system.energy(&self.state)
    }

    /// Advances by `dt` (one step, or the adaptive scheme's own steps over `dt`). From a time on the grid
    /// `k·dt` it lands exactly on `(k + 1)·dt`, so repeated steps do not accumulate rounding in the time.
    pub fn step(&mut self) -> Result<StepReport, StepError> {
        let k = (self.state.time / self.dt).round();
        let on_grid = (self.state.time - k * self.dt).abs() <= 1e-9 * self.dt;
        let target = if on_grid { (k + 1.0) * self.dt } else { self.state.time + self.dt };
        let report = self.advance_by(target - self.state.time)?;
        self.state.time = target; // `t + (target − t)` can differ from `target` in the last bit
        Ok(report)
    }

    /// Advances to time `t` exactly. Fixed-step schemes take steps of `dt`, the last one shortened.
    /// A system without unknowns only moves its clock.
    pub fn advance_to(&mut self, t: Real) -> Result<StepReport, StepError> {
        let mut total = StepReport::default();
        if self.state.scalar_count() == 0 {
            self.state.time = t;
            return Ok(total);
        }
        if self.adaptive {
            let span = t - self.state.time;
            if span > 0.0 {
                total.merge(&self.advance_by(span)?);
                self.state.time = t;
            }
            return Ok(total);
        }
        loop {
            let remaining = t - self.state.time;
            if remaining <= 1e-9 * self.dt {
                break;
            }
            let h = if remaining < self.dt * (1.0 + 1e-6) { remaining } else { self.dt };
            total.merge(&self.advance_by(h)?);
            if t - self.state.time <= 1e-9 * self.dt {
                self.state.time = t; // the last step lands on t exactly, not t ± an ulp
            }
        }
        Ok(total)
    }

    /// One call of the integrator. On failure the state goes back to where the call started (the last
    /// good state), the integrator's caches are dropped, and the error says why.
    fn advance_by(&mut self, h: Real) -> Result<StepReport, StepError> {
        self.last_good.assign(&self.state);
        let Self { system, integrator, state, pool, .. } = self;
        let mut run = || integrator.step(system.as_ref(), state, h);
        let result = match pool {
            Some(pool) => pool.install(run),
            None => run(),
        };
        let outcome = match result {
            Ok(report) => {
                let before = self.stats.steps_accepted / ENERGY_CHECK_INTERVAL;
                self.stats.merge(&report);
                let check_energy = self.stats.steps_accepted / ENERGY_CHECK_INTERVAL != before;
                let checked = self.check(check_energy).map(|()| report);
                if checked.is_ok() && check_energy {
                    self.verified.assign(&self.state);
                }
                checked
            }
            Err(e) => Err(e),
        };
        outcome.map_err(|e| self.fail(e))
    }

    /// After a failure: back to the last state known sound and advice from the stiffness there. A runaway
    /// (or values that became non-finite) goes back to the last verified state, since the states after it
    /// were not checked for energy; an integrator that gave up goes back to where its call started.
    fn fail(&mut self, error: StepError) -> StepError {
        let runaway =
            matches!(error, StepError::Unstable { .. } | StepError::NonFinite { .. } | StepError::Runaway { .. });
        if runaway && self.verified.particle_count() == self.state.particle_count() {
            self.state.assign(&self.verified);
        } else {
            std::mem::swap(&mut self.state, &mut self.last_good);
        }
        self.integrator.reset();
        self.with_advice(error)
    }

    /// Checks the current state for a runaway now (non-finite values, and energy far above anything the
    /// system could have gained), rather than at the next `ENERGY_CHECK_INTERVAL` accepted steps: a world
    /// verifies every frame before it is written, Python every `step` and `advance`. On failure the state
    /// goes back to the last verified one.
    pub fn verify(&mut self) -> Result<(), StepError> {
        match self.check(true) {
            Ok(()) => {
                self.verified.assign(&self.state);
                Ok(())
            }
            Err(e) => Err(self.fail(e)),
        }
    }

    /// The phase that catches blow-ups: non-finite values (every call), or energy far above anything the
    /// system could have gained (when `energy` is asked for).
    fn check(&self, energy: bool) -> Result<(), StepError> {
        if let Some(at) = self.state.find_non_finite() {
            return Err(StepError::NonFinite { time: self.state.time, at, advice: None });
        }
        // Points in metres are held to the bound; a linear system's unknowns may be anything.
        let beyond = self.system.linear().is_none().then(|| self.state.find_beyond(RUNAWAY_MAGNITUDE)).flatten();
        if let Some(at) = beyond {
            return Err(StepError::Runaway { time: self.state.time, at, bound: RUNAWAY_MAGNITUDE, advice: None });
        }
        if let (true, true, Some((initial_energy, limit))) = (energy, self.check_energy, self.energy_limit) {
            if let Some(e) = self.system.energy(&self.state) {
                let energy = e.total();
                if !energy.is_finite() || energy > limit {
                    let particle = (0..self.state.particle_count())
                        .max_by(|&a, &b| {
                            let speed = |i: usize| self.state.dof_velocities()[i].length_squared();
                            speed(a).total_cmp(&speed(b))
                        })
                        .unwrap_or(0);
                    return Err(StepError::Unstable {
                        time: self.state.time,
                        energy,
                        initial_energy,
                        particle,
                        advice: None,
                    });
                }
            }
        }
        Ok(())
    }

    /// Lets `change` edit the state between steps (collision response, pins); when it returns true
    /// (something changed) the integrator drops what it derived from the old state.
    pub fn modify_state(&mut self, change: impl FnOnce(&mut State, &dyn System) -> bool) {
        if change(&mut self.state, self.system.as_ref()) {
            self.integrator.state_changed();
        }
    }

    /// Lets `change` edit the state and the system together, when the system is an `S` (a particle
    /// system's births and deaths resize both). When the number of points changed, the integrator starts
    /// afresh (adaptive schemes choose a new first step); otherwise it re-derives what it carried. Does
    /// nothing for systems of another type.
    pub fn modify_system<S: System>(&mut self, change: impl FnOnce(&mut State, &mut S)) {
        let Some(system) = self.system.as_mut().as_any_mut().downcast_mut::<S>() else { return };
        let before = self.state.particle_count();
        change(&mut self.state, system);
        debug_assert_eq!(self.system.particle_count(), self.state.particle_count());
        if self.state.particle_count() != before {
            self.integrator.reset();
        } else {
            self.integrator.state_changed();
        }
    }

    /// Whether the integrator keeps resting contacts in its solve (see [`Integrator::uses_contacts`]).
    pub fn integrator_uses_contacts(&self) -> bool {
        self.integrator.uses_contacts()
    }

    /// Whether the integrator's step is symplectic Euler's kick then drift (see
    /// [`Integrator::is_kick_drift`]).
    pub fn integrator_is_kick_drift(&self) -> bool {
        self.integrator.is_kick_drift()
    }

    /// Resting contacts for the next steps (an integrator that [uses them](Self::integrator_uses_contacts)
    /// keeps them in its solve).
    pub fn set_contacts(&mut self, contacts: &[Contact]) {
        self.integrator.set_contacts(contacts);
    }

    /// Adds a step taken outside the integrator (a fused particle kernel) to the statistics.
    pub fn record_step(&mut self, report: &StepReport) {
        self.stats.merge(report);
    }

    /// [`Simulation::modify_system`] keeping the count the same, for a kernel that runs on the
    /// simulation's threads: `change` is given the thread pool, when there is one.
    pub fn modify_system_on_threads<S: System>(
        &mut self,
        change: impl FnOnce(&mut State, &mut S, Option<&rayon::ThreadPool>),
    ) {
        let Self { system, state, pool, integrator, .. } = self;
        let Some(system) = system.as_mut().as_any_mut().downcast_mut::<S>() else { return };
        change(state, system, pool.as_deref());
        integrator.state_changed();
    }

    /// The simulation's threads, when it has some (to run a caller's loop of steps on them).
    pub fn thread_pool(&self) -> Option<Arc<rayon::ThreadPool>> {
        self.pool.clone()
    }

    /// Wakes one of the simulation's threads ahead of a parallel kernel, so it is running by the time the
    /// kernel starts: a sleeping thread takes long to wake (tens of microseconds on a virtual machine), as
    /// long as a whole short kernel.
    pub fn wake_threads(&self) {
        if let Some(pool) = &self.pool {
            pool.spawn(|| ());
        }
    }

    /// Runs kernels on `threads` threads (0 = every core) once the system may hold `particles` points,
    /// for systems that start small and grow (particle systems). Results do not depend on it.
    pub fn use_threads_for(&mut self, particles: usize, threads: usize) -> Result<(), SimulationError> {
        if particles >= POOL_MIN_PARTICLES && self.pool.is_none() {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build();
            self.pool = Some(Arc::new(pool.map_err(|e| SimulationError::Threads(e.to_string()))?));
        }
        Ok(())
    }

    /// Tells the integrator the state may have changed outside it (it re-derives, e.g., FSAL stages).
    pub fn invalidate_derived(&mut self) {
        self.integrator.state_changed();
    }

    /// Everything needed to continue this run bit for bit later.
    pub fn checkpoint(&self) -> SimulationCheckpoint {
        SimulationCheckpoint { state: self.state.clone(), stats: self.stats, integrator: self.integrator.checkpoint() }
    }

    /// Continues from a checkpoint of a simulation built the same way.
    pub fn restore(&mut self, checkpoint: &SimulationCheckpoint) -> Result<(), SimulationError> {
        if checkpoint.state.particle_count() != self.state.particle_count() {
            return Err(SimulationError::StateMismatch {
                system: self.state.particle_count(),
                state: checkpoint.state.particle_count(),
            });
        }
        self.state.assign(&checkpoint.state);
        self.verified.assign(&checkpoint.state);
        self.stats = checkpoint.stats;
        self.integrator.reset();
        self.integrator.restore_checkpoint(&checkpoint.integrator);
        Ok(())
    }

    /// The stability bounds at the initial state, when the system is mechanical.
    pub fn stability_advice(&self) -> Option<StabilityAdvice> {
        self.system.mechanical().map(|m| StabilityAdvice::of(m, &self.initial_state))
    }

    /// Advice from the stiffness of the current state (after a failure: the last good state, where
    /// stretched springs may be stiffer than at the start).
    fn with_advice(&self, error: StepError) -> StepError {
        let advice = self.system.mechanical().map(|m| StabilityAdvice::of(m, &self.state));
        match advice {
            Some(advice) => error.with_advice(advice.advise(self.kind, self.dt)),
            None => error.with_advice(format!("try a smaller step than dt = {} s or implicit_euler", self.dt)),
        }
    }
}
