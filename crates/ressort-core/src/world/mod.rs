//! The World: named objects in one mechanical system, colliders, and the frame loop.
//!
//! One frame of `World::step_frame`, phase by phase (one function each, in this order):
//!
//! ```text
//! for each substep s of the frame (target time t = (frame·S + s + 1) / (fps·S), hit exactly):
//!   prescribed motion   keyframed colliders posed over the substep; animated pins and kinematic bodies
//!                       placed, moving
//!   contacts            resting contacts, for an integrator that keeps them in its solve; the rigid
//!                       bodies' contacts with each other and the colliders, at the substep's start
//!   integrate           simulation.advance_to(t): fixed scheme, one step; adaptive, its own steps;
//!                       non-finite values and runaway energy caught inside → WorldStepError
//!   collision           colliders push points out, with restitution and friction
//!   constraints         the rigid bodies' contact and joint impulses on their free motion (rigid::solver,
//!                       joints breaking above their force); cloths' strain limits (springs beyond
//!                       max_stretch shortened), then collision again, in rounds until no spring is too
//!                       long (at most 8)
//!   prescribed motion   animated pins and kinematic bodies put on their keyframes at t
//!   particle systems    each, parents before children: emit → integrate → collide → retire
//! report                the frame checked for a runaway (energy, non-finite values) before it is reported;
//!                       energy, lowest point, largest spring stretch, largest joint error, the joints
//!                       that broke, the frame's step statistics
//! ```
//! No phase asks which integrator runs: an integrator states what it needs through its own interface
//! ([`crate::Integrator::uses_contacts`], [`crate::Integrator::is_kick_drift`]). Particle systems have
//! simulations of their own (their point count changes every substep); the same integrator and step size
//! move them.

use crate::collide::Collider;
use crate::error::StepError;
use crate::integrate::{Contact, StepReport};
use crate::keyframes::Keyframes;
use crate::math::{lowest_height, DVec3, Real};
use crate::particles::{ParticleSystem, ParticleSystemCheckpoint};
use crate::rigid::{Joint, JointError, JointSet, JointSpec, RigidBodies};
use crate::simulation::{Simulation, SimulationCheckpoint};
use crate::state::State;
use crate::system::Energy;

mod body_pins;
mod body_points;
mod kinematic;
mod object;
mod rigid_contacts;
mod strain_limit;

pub use body_pins::BodyPin;
pub use kinematic::KinematicBody;
pub use object::{
    BodyTopology, ClothTopology, ContactMaterial, EmbeddedSurface, Family, ObjectKind, SoftBodyTopology,
    SpringTopology, WorldObject,
};
pub use rigid_contacts::RigidContacts;

/// The error of particle system `system` at `frame`, `substep`, naming the particle by its id.
fn particle_error(system: &ParticleSystem, frame: usize, substep: usize, error: StepError) -> WorldStepError {
    let element = error.particle().and_then(|slot| system.ids().get(slot)).map(|&id| id as usize);
    WorldStepError { frame, substep, object: Some(system.name.clone()), element, error: Box::new(error) }
}

/// Frame timing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameSettings {
    /// Frames per second.
    pub fps: Real,
    /// Integrator calls per frame.
    pub substeps: usize,
}

/// What one frame did and what it looks like.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameReport {
    /// Index of the frame just completed (the initial state is frame 0).
    pub frame: usize,
    pub time: Real,
    /// Steps of this frame.
    pub steps: StepReport,
    pub energy: Option<Energy>,
    /// Lowest y of any point or rigid body's surface [m].
    pub min_height: Real,
    /// Largest length / rest length over every spring, when there are springs.
    pub max_stretch: Option<Real>,
    /// Living particles of each particle system.
    pub particles_alive: Vec<usize>,
    /// The rigid bodies' contact points in the frame's last substep, and the largest normal impulse among
    /// them [N·s].
    pub rigid_contacts: usize,
    pub max_contact_impulse: Real,
    /// The smallest volume ratio `J` of any soft body's tet (negative: inverted), when there are soft bodies.
    pub min_volume_ratio: Option<Real>,
    /// The joints that broke during the frame, in the order they broke.
    pub broken_joints: Vec<String>,
    /// The rigid bodies' contacts that began or ended during the frame, in the order they did.
    pub contact_events: Vec<ContactEventReport>,
    /// The rigid bodies asleep at the frame's end ([`crate::rigid::sleep`]).
    pub bodies_asleep: usize,
    /// The largest violation of a joint's linear constraints at the frame's end [m], when there are joints
    /// (see [`JointSet::largest_error`]).
    pub max_joint_error: Option<Real>,
}

/// A pair that began to touch (carry a normal impulse) or ceased to, by name: the other side (a body or a
/// collider), then the body.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactEventReport {
    pub began: bool,
    pub names: [String; 2],
    /// The pair's normal impulse in the substep it began [N·s] (0 for an end).
    pub impulse: Real,
}

/// A point this close to its collision distance counts as resting on the collider [m].
const CONTACT_GAP: Real = 1e-6;

/// Most rounds of strain limits and collision projection after a step.
const CONSTRAINT_ROUNDS: usize = 8;

/// Most passes over the colliders in one projection phase.
const COLLISION_PASSES: usize = 8;

/// Everything needed to continue a world bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldCheckpoint {
    pub frame: usize,
    pub simulation: SimulationCheckpoint,
    pub particle_systems: Vec<ParticleSystemCheckpoint>,
    /// The rigid contact solver's warm-start impulses (see [`RigidContacts::checkpoint`]).
    pub rigid_contacts: Vec<Real>,
}

/// A failed frame: where and why.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldStepError {
    /// The frame being computed (the last good frame is `frame − 1`).
    pub frame: usize,
    /// Substep within the frame (0-based).
    pub substep: usize,
    /// Object and object-local point index, when the error is about a point (a rigid body: its object, point
    /// 0).
    pub object: Option<String>,
    pub element: Option<usize>,
    pub error: Box<StepError>,
}

impl std::fmt::Display for WorldStepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "frame {}, substep {}", self.frame, self.substep)?;
        if let (Some(object), Some(element)) = (&self.object, self.element) {
            write!(f, ", object {object:?}, point {element}")?;
        }
        write!(f, ": {}", self.error)
    }
}

impl std::error::Error for WorldStepError {}

/// Objects, colliders and the simulation that moves them.
pub struct World {
    simulation: Simulation,
    objects: Vec<WorldObject>,
    colliders: Vec<Collider>,
    settings: FrameSettings,
    /// Per point: pinned, collision thickness and own friction (from its object).
    contact: ContactProperties,
    particle_systems: Vec<ParticleSystem>,
    animated_pins: Vec<AnimatedPin>,
    /// Points held on rigid bodies, in point order.
    body_pins: Vec<BodyPin>,
    /// What building the world did that its author should know (welded mesh vertices).
    notes: Vec<String>,
    /// The stability advisor's warning before the run, when its step is beyond its scheme's stable step.
    stability_warning: Option<String>,
    /// The rigid bodies' contacts.
    rigid: RigidContacts,
    /// The rigid bodies moved along keyframes.
    kinematic: Vec<KinematicBody>,
    /// The joints' names, in the solver's order, and those broken during the current frame.
    joint_names: Vec<String>,
    broken_joints: Vec<String>,
    /// The contacts that began or ended during the current frame.
    contact_events: Vec<ContactEventReport>,
    frame: usize,
}

/// A pinned point that follows keyframes: at time t it is at `origin + motion(t)`.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimatedPin {
    /// Index in the world's state (the point must be pinned).
    pub point: usize,
    pub origin: DVec3,
    pub motion: Keyframes,
}

/// What collision response needs to know of each point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactProperties {
    pub pinned: Vec<bool>,
    pub thickness: Vec<Real>,
    pub friction: Vec<Option<Real>>,
}

impl World {
    /// `simulation`'s step must be `1 / (fps · substeps)`; objects cover its points in order.
    pub fn new(
        simulation: Simulation,
        objects: Vec<WorldObject>,
        colliders: Vec<Collider>,
        settings: FrameSettings,
    ) -> Self {
        let n = simulation.state().particle_count();
        let pinned = simulation.system().mechanical().map_or_else(|| vec![false; n], |m| m.pinned().to_vec());
        let mut contact = ContactProperties { pinned, thickness: vec![0.0; n], friction: vec![None; n] };
        for o in &objects {
            for i in o.points.start..o.points.end.min(n) {
                contact.thickness[i] = o.material.thickness;
                contact.friction[i] = o.material.friction;
            }
        }
        let rigid = RigidContacts::new(&colliders, crate::rigid::solver::SolverSettings::default());
        Self {
            simulation,
            objects,
            colliders,
            settings,
            contact,
            particle_systems: Vec::new(),
            animated_pins: Vec::new(),
            body_pins: Vec::new(),
            notes: Vec::new(),
            stability_warning: None,
            rigid,
            kinematic: Vec::new(),
            joint_names: Vec::new(),
            broken_joints: Vec::new(),
            contact_events: Vec::new(),
            frame: 0,
        }
    }

    /// Joins the rigid bodies with `joints` (each named), their anchors and axes where the bodies are now;
    /// the index of the first joint that cannot be made, and why, otherwise.
    pub fn with_joints(mut self, joints: Vec<(String, JointSpec)>) -> Result<Self, (usize, JointError)> {
        let empty = RigidBodies::default();
        let bodies = self.simulation.system().rigid_bodies().unwrap_or(&empty);
        let state = &self.simulation.state().bodies;
        let mut made = Vec::with_capacity(joints.len());
        for (j, (name, spec)) in joints.into_iter().enumerate() {
            made.push(Joint::new(spec, bodies, state).map_err(|e| (j, e))?);
            self.joint_names.push(name);
        }
        self.rigid.set_joints(JointSet::new(made));
        Ok(self)
    }

    /// The joints' names, in the order they were given.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Whether joint `name` has broken; `None` when there is no such joint.
    pub fn joint_broken(&self, name: &str) -> Option<bool> {
        let j = self.joint_names.iter().position(|n| n == name)?;
        Some(self.rigid.joints().is_broken(j))
    }

    /// Moves rigid bodies along keyframes (their motion must be kinematic), placed at their time 0.
    pub fn with_kinematic_bodies(mut self, bodies: Vec<KinematicBody>) -> Self {
        self.kinematic = bodies;
        self.place_kinematic_bodies(0.0, 0.0);
        self
    }

    /// Puts the kinematic bodies where their keyframes say at `start`, and keeps their velocities over the
    /// step to `end` for the contacts.
    fn place_kinematic_bodies(&mut self, start: Real, end: Real) {
        let (kinematic, rigid) = (&self.kinematic, &mut self.rigid);
        if kinematic.is_empty() {
            return;
        }
        self.simulation.modify_state(|state, system| {
            let Some(bodies) = system.rigid_bodies() else { return false };
            rigid.moving = vec![(DVec3::ZERO, DVec3::ZERO); bodies.len()];
            for k in kinematic {
                rigid.moving[k.body] = k.place(bodies, &mut state.bodies, start, end);
            }
            true
        });
    }

    /// The rigid contact solver's settings.
    pub fn with_contact_solver(mut self, settings: crate::rigid::solver::SolverSettings) -> Self {
        self.rigid.set_solver_settings(settings);
        self
    }

    /// Islands and sleeping of the rigid bodies (on by default).
    pub fn with_sleep(mut self, settings: crate::rigid::sleep::SleepSettings) -> Self {
        self.rigid.set_sleep(settings);
        self
    }

    /// The rigid bodies' contacts of the last substep.
    pub fn rigid_contacts(&self) -> &RigidContacts {
        &self.rigid
    }

    /// The shape-frame pose (position, orientation) of the rigid body of object `name`.
    pub fn body_pose(&self, name: &str) -> Option<(DVec3, glam::DQuat)> {
        self.body_motion(self.object(name)?.body()?).map(|(pose, _)| pose)
    }

    /// The shape-frame poses of every rigid body, in the order of the objects.
    pub fn body_poses(&self) -> Vec<(DVec3, glam::DQuat)> {
        self.objects.iter().filter_map(|o| self.body_motion(o.body()?)).map(|(pose, _)| pose).collect()
    }

    /// Body `i`'s shape-frame pose, and the velocity of its centre of mass and its angular velocity (a
    /// kinematic body's over the last substep).
    #[allow(clippy::type_complexity)]
    fn body_motion(&self, i: usize) -> Option<((DVec3, glam::DQuat), (DVec3, DVec3))> {
        let (state, bodies) = (&self.simulation.state().bodies, self.simulation.system().rigid_bodies()?);
        let pose = bodies.bodies[i].shape_pose(state.x[i], state.q[i]);
        Some((pose, bodies.velocity_of(state, &self.rigid.moving, i)))
    }

    /// The surface vertices of every rigid body in the world, object by object, and their velocities (what a
    /// bake stores of the bodies beside their poses, so every reader of meshes shows them).
    pub fn body_surfaces(&self) -> (Vec<DVec3>, Vec<DVec3>) {
        self.every_surface(|object| self.surface_of(object))
    }

    /// The points and velocities `surface` gives each object, concatenated in the order of the objects.
    fn every_surface(
        &self,
        surface: impl Fn(&WorldObject) -> Option<(Vec<DVec3>, Vec<DVec3>)>,
    ) -> (Vec<DVec3>, Vec<DVec3>) {
        let (mut points, mut velocities) = (Vec::new(), Vec::new());
        for (x, v) in self.objects.iter().filter_map(surface) {
            points.extend(x);
            velocities.extend(v);
        }
        (points, velocities)
    }

    /// The surface vertices of the rigid body of object `name` in the world, and their velocities.
    pub fn body_surface(&self, name: &str) -> Option<(Vec<DVec3>, Vec<DVec3>)> {
        self.surface_of(self.object(name)?)
    }

    fn surface_of(&self, object: &WorldObject) -> Option<(Vec<DVec3>, Vec<DVec3>)> {
        let Family::RigidBody(topology) = &object.family else { return None };
        let ((position, orientation), (v, w)) = self.body_motion(topology.body)?;
        let centre = self.simulation.state().bodies.x[topology.body];
        let points: Vec<DVec3> = topology.surface.iter().map(|&p| position + orientation * p).collect();
        let velocities = points.iter().map(|&x| v + w.cross(x - centre)).collect();
        Some((points, velocities))
    }

    /// The vertices and velocities of every soft body's embedded surface, in the order of the objects.
    pub fn embedded_surfaces(&self) -> (Vec<DVec3>, Vec<DVec3>) {
        self.every_surface(|object| self.embedded_surface_of(object))
    }

    /// The embedded surface of the soft body of object `name`: its vertices and their velocities.
    pub fn embedded_surface(&self, name: &str) -> Option<(Vec<DVec3>, Vec<DVec3>)> {
        self.embedded_surface_of(self.object(name)?)
    }

    fn embedded_surface_of(&self, object: &WorldObject) -> Option<(Vec<DVec3>, Vec<DVec3>)> {
        let Family::SoftBody(topology) = &object.family else { return None };
        let state = self.simulation.state();
        topology.embedded_points(&state.points.x[object.points.clone()], &state.points.v[object.points.clone()])
    }

    /// The von Mises stress [Pa] and volume ratio `J` of each tet of the soft body of object `name`.
    pub fn soft_body_fields(&self, name: &str) -> Option<(Vec<Real>, Vec<Real>)> {
        let object = self.object(name)?;
        let Family::SoftBody(topology) = &object.family else { return None };
        Some(topology.stress_fields(&self.simulation.state().points.x[object.points.clone()]))
    }

    /// The velocity of the centre of mass and the angular velocity of the rigid body of object `name` (a
    /// kinematic body's over the last substep).
    pub fn body_velocity(&self, name: &str) -> Option<(DVec3, DVec3)> {
        self.body_motion(self.object(name)?.body()?).map(|(_, velocity)| velocity)
    }

    /// Adds notes of how the world was built.
    pub fn with_notes(mut self, notes: Vec<String>) -> Self {
        self.notes = notes;
        self
    }

    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// Gives the world the stability advisor's warning for its run (see
    /// [`crate::StabilityAdvice::warning`]).
    pub fn with_stability_warning(mut self, warning: Option<String>) -> Self {
        self.stability_warning = warning;
        self
    }

    /// The warning to give before the run starts, when the advisor expects it to blow up.
    pub fn stability_warning(&self) -> Option<&str> {
        self.stability_warning.as_deref()
    }

    /// Holds points on rigid bodies ([`body_pins`]).
    pub fn with_body_pins(mut self, mut pins: Vec<BodyPin>) -> Self {
        pins.sort_by_key(|p| p.point);
        self.body_pins = pins;
        self
    }

    /// Moves pinned points along keyframes.
    pub fn with_animated_pins(mut self, pins: Vec<AnimatedPin>) -> Self {
        self.animated_pins = pins;
        self
    }

    /// Puts the animated pins where their keyframes say at `start`, moving at the velocity that takes them
    /// to their place at `end` (integrators hold pinned points still; the pins' velocity reaches their
    /// neighbours through the springs' damping and implicit Euler's `Δt K v` term).
    fn place_animated_pins(&mut self, start: Real, end: Real) {
        let pins = &self.animated_pins;
        self.simulation.modify_state(|state, _| {
            for pin in pins {
                let (a, b) = (pin.motion.at(start).0, pin.motion.at(end).0);
                state.points.x[pin.point] = pin.origin + a;
                state.points.v[pin.point] = (b - a) / (end - start);
            }
            !pins.is_empty()
        });
    }

    /// Adds particle systems (a child's parent must come before it).
    pub fn with_particle_systems(mut self, systems: Vec<ParticleSystem>) -> Self {
        self.particle_systems = systems;
        self
    }

    /// Step statistics since the start, of the mechanical simulation and every particle system together.
    pub fn stats(&self) -> StepReport {
        let mut total = *self.simulation.stats();
        for p in &self.particle_systems {
            total.merge(p.simulation().stats());
        }
        total
    }

    pub fn particle_systems(&self) -> &[ParticleSystem] {
        &self.particle_systems
    }

    /// The particle system named `name`.
    pub fn particle_system(&self, name: &str) -> Option<&ParticleSystem> {
        self.particle_systems.iter().find(|p| p.name == name)
    }

    /// Frames completed since the start (0 = only the initial state).
    pub fn frame(&self) -> usize {
        self.frame
    }

    /// Simulated time [s].
    pub fn time(&self) -> Real {
        self.simulation.state().time
    }

    pub fn state(&self) -> &State {
        self.simulation.state()
    }

    pub fn objects(&self) -> &[WorldObject] {
        &self.objects
    }

    pub fn colliders(&self) -> &[Collider] {
        &self.colliders
    }

    pub fn settings(&self) -> FrameSettings {
        self.settings
    }

    pub fn simulation(&self) -> &Simulation {
        &self.simulation
    }

    /// The object holding global point `particle`, and the point's index inside it.
    pub fn locate(&self, particle: usize) -> Option<(&WorldObject, usize)> {
        self.objects.iter().find(|o| o.points.contains(&particle)).map(|o| (o, particle - o.points.start))
    }

    /// The object named `name`.
    pub fn object(&self, name: &str) -> Option<&WorldObject> {
        self.objects.iter().find(|o| o.name == name)
    }

    /// Advances one frame (see the module documentation for the phases).
    pub fn step_frame(&mut self) -> Result<FrameReport, WorldStepError> {
        let frame = self.frame + 1;
        self.broken_joints.clear();
        self.contact_events.clear();
        // Each frame starts afresh from its state, so a run resumed at a frame boundary continues exactly
        // like an uninterrupted one.
        self.simulation.invalidate_derived();
        for system in &mut self.particle_systems {
            system.invalidate_derived();
        }
        // The whole frame runs on the simulation's threads, when it has some: each substep's kernels then
        // start on threads that are already running, where handing every substep over to the pool (and
        // waiting to be handed back) would wake a sleeping thread twice per substep.
        let steps = match self.simulation.thread_pool() {
            Some(pool) => pool.install(|| self.substeps(frame)),
            None => self.substeps(frame),
        }?;
        self.verify(frame)?;
        self.frame = frame;
        Ok(self.report(steps))
    }

    /// The substeps of frame `frame`, each running the phases in order (see the module documentation).
    fn substeps(&mut self, frame: usize) -> Result<StepReport, WorldStepError> {
        let substeps = self.settings.substeps;
        let rate = self.settings.fps * substeps as Real;
        let h = 1.0 / rate;
        let mut steps = StepReport::default();
        for substep in 0..substeps {
            let start = ((self.frame * substeps + substep) as Real) / rate;
            let target = ((self.frame * substeps + substep + 1) as Real) / rate;
            self.prescribed_motion(start, target);
            self.contacts(h);
            // Shapes other than planes push points out the way they came: keep where the step started.
            let keep_start = self.colliders.iter().any(Collider::uses_step_start);
            let step_start = keep_start.then(|| self.simulation.state().points.x.clone());
            steps.merge(&self.integrate(target).map_err(|error| self.step_error(frame, substep, error))?);
            self.project_collisions(step_start.as_deref(), h);
            self.rigid.solve(&mut self.simulation, &self.colliders, h);
            self.push_points_out_of_bodies();
            let broken = &self.rigid.joints().newly_broken;
            self.broken_joints.extend(broken.iter().map(|&j| self.joint_names[j].clone()));
            self.record_contact_events();
            // A collision pushes points out one by one and stretches the springs that cross an edge; the
            // strain limit pulls them back, which can push a point in again: a few rounds of both.
            for _ in 0..CONSTRAINT_ROUNDS {
                if !self.constraints() {
                    break;
                }
                self.project_collisions(None, h);
                self.push_points_out_of_bodies();
            }
            self.prescribed_motion_end(target);
            steps.merge(&self.particle_systems_phase(frame, substep, (start, target, h), keep_start)?);
        }
        Ok(steps)
    }

    /// Phase *prescribed motion*: keyframed colliders take their poses at the substep's start and end, and
    /// animated pins their place at the start, moving at the velocity that reaches their next place.
    fn prescribed_motion(&mut self, start: Real, target: Real) {
        for collider in &mut self.colliders {
            collider.move_over(start, target);
        }
        if !self.animated_pins.is_empty() {
            self.place_animated_pins(start, target);
        }
        self.place_kinematic_bodies(start, target);
    }

    /// The end of the prescribed motion: integrators hold pinned points still, so animated pins are put
    /// where their keyframes say at the end of the substep (hit exactly, not reached by a velocity).
    fn prescribed_motion_end(&mut self, target: Real) {
        if !self.kinematic.is_empty() {
            let kinematic = &self.kinematic;
            self.simulation.modify_state(|state, system| {
                let Some(bodies) = system.rigid_bodies() else { return false };
                kinematic.iter().for_each(|k| k.finish(bodies, &mut state.bodies, target));
                true
            });
        }
        if self.animated_pins.is_empty() {
            return;
        }
        let pins = &self.animated_pins;
        self.simulation.modify_state(|state, _| {
            for pin in pins {
                state.points.x[pin.point] = pin.origin + pin.motion.at(target).0;
            }
            true
        });
    }

    /// Phase *contacts*: the points resting on colliders, handed to an integrator that keeps them in its
    /// solve (it says so through [`crate::Integrator::uses_contacts`]); the rigid bodies' contacts over the
    /// substep of `h`.
    fn contacts(&mut self, h: Real) {
        self.rigid.find(&self.simulation, &self.colliders, h);
        if self.simulation.integrator_uses_contacts() && !self.colliders.is_empty() {
            let contacts = self.resting_contacts();
            self.simulation.set_contacts(&contacts);
        }
    }

    /// Phase *integrate*: the mechanical system to the end of the substep (the integrator's own steps for an
    /// adaptive scheme).
    fn integrate(&mut self, target: Real) -> Result<StepReport, StepError> {
        self.simulation.advance_to(target)
    }

    /// Phase *constraints*, between the free motion of the integrator and the collision projection: the
    /// strain limits of cloths (see [`strain_limit`]); the rigid bodies' contacts and joints act just before
    /// it ([`RigidContacts::solve`]).
    fn constraints(&mut self) -> bool {
        let limited: Vec<(&SpringTopology, usize, Real)> = self
            .objects
            .iter()
            .filter_map(|o| match &o.family {
                Family::Cloth(cloth) => cloth.max_stretch.map(|s| (&cloth.springs, o.points.start, s)),
                _ => None,
            })
            .collect();
        if limited.is_empty() {
            return false;
        }
        let pinned = &self.contact.pinned;
        let mut moved = false;
        self.simulation.modify_state(|state, system| {
            let Some(mechanical) = system.mechanical() else { return false };
            let weights = strain_limit::PointWeights { masses: mechanical.masses(), pinned };
            for &(springs, first, max_stretch) in &limited {
                let points = (&mut state.points.x[..], &mut state.points.v[..]);
                moved |= strain_limit::limit_strain(points, springs, first, &weights, max_stretch);
            }
            moved
        });
        moved
    }

    /// Phase *particle systems*: each system, parents before children, runs emit → integrate → collide →
    /// retire over the substep (or the fused kernel, where it applies).
    fn particle_systems_phase(
        &mut self,
        frame: usize,
        substep: usize,
        (start, target, h): (Real, Real, Real),
        keep_start: bool,
    ) -> Result<StepReport, WorldStepError> {
        let mut steps = StepReport::default();
        for k in 0..self.particle_systems.len() {
            let (before, rest) = self.particle_systems.split_at_mut(k);
            let system = &mut rest[0];
            let parent = system.spec().parent.map(|link| &before[link.parent]);
            system.wake_threads();
            system.emit(start, h, parent);
            if let Some(report) = system.run_fused(target, h, &self.colliders) {
                steps.merge(&report);
                continue;
            }
            steps.merge(&system.integrate(target, keep_start).map_err(|e| particle_error(system, frame, substep, e))?);
            system.collide(&self.colliders, h);
            system.retire(target);
        }
        Ok(steps)
    }

    /// The points lying on a collider (within `CONTACT_GAP` of their thickness), with its normal there.
    fn resting_contacts(&self) -> Vec<Contact> {
        let state = self.simulation.state();
        let mut contacts = Vec::new();
        for (i, &x) in state.points.x.iter().enumerate() {
            if self.contact.pinned.get(i).copied().unwrap_or(false) {
                continue;
            }
            let thickness = self.contact.thickness.get(i).copied().unwrap_or(0.0);
            // One constraint per point, the deepest contact's: two plane constraints at an angle compose into
            // a projection that is not orthogonal, which the filtered solve does not allow.
            // Moving colliders are left to the projection after the step (the filtered solve holds a point
            // still along the normal, where a moving surface would carry it).
            let deepest = self
                .colliders
                .iter()
                .filter(|c| !c.is_moving())
                .map(|c| (c, c.distance(x)))
                .filter(|(_, (distance, _))| distance - thickness <= CONTACT_GAP)
                .min_by(|a, b| a.1 .0.total_cmp(&b.1 .0));
            if let Some((c, (_, normal))) = deepest {
                let own = self.contact.friction.get(i).copied().flatten();
                let friction = own.map_or(c.friction, |own| (own * c.friction).sqrt());
                contacts.push(Contact { point: i, normal, friction });
            }
        }
        contacts
    }

    /// Every collider's response, in passes over the colliders until a pass moves nothing (a point pushed
    /// out of one collider into another, in the wedge where two meet, is taken out again), at most
    /// `COLLISION_PASSES` passes.
    fn project_collisions(&mut self, start: Option<&[crate::math::DVec3]>, dt: Real) {
        let (colliders, contact) = (&self.colliders, &self.contact);
        self.simulation.modify_state(|state, _| {
            let mut moved = false;
            for _ in 0..COLLISION_PASSES {
                let pass = colliders
                    .iter()
                    .fold(false, |touched, collider| collider.project(state, start, contact, dt) | touched);
                moved |= pass;
                if !pass || colliders.len() == 1 {
                    break;
                }
            }
            moved
        });
    }

    /// The object of rigid body `b`.
    fn body_object(&self, b: usize) -> Option<&WorldObject> {
        self.objects.iter().find(|o| o.body() == Some(b))
    }

    /// The last substep's contact events, by name.
    fn record_contact_events(&mut self) {
        let body_name = |b: usize| self.body_object(b).map_or_else(|| format!("body {b}"), |o| o.name.clone());
        let events: Vec<ContactEventReport> = (self.rigid.events().iter())
            .map(|e| {
                let other = match e.other {
                    crate::rigid::contact::Other::Body(a) => body_name(a),
                    crate::rigid::contact::Other::Collider(k) => self.colliders[k].name.clone(),
                };
                ContactEventReport { began: e.began, names: [other, body_name(e.body)], impulse: e.impulse }
            })
            .collect();
        self.contact_events.extend(events);
    }

    /// The points against the rigid bodies, both ways ([`body_points`]), and the points held on them
    /// ([`body_pins`]).
    fn push_points_out_of_bodies(&mut self) {
        let (contact, moving, colliders, pins) = (&self.contact, &self.rigid.moving, &self.colliders, &self.body_pins);
        let asleep = self.rigid.asleep();
        let mut touched = Vec::new();
        self.simulation.modify_state(|state, system| {
            let (Some(rigid), Some(mechanical)) = (system.rigid_bodies(), system.mechanical()) else {
                return false;
            };
            let masses = mechanical.masses();
            let bodies = (rigid, &mut state.bodies, moving.as_slice());
            touched =
                body_points::push_points_out_of_bodies(&mut state.points, masses, contact, bodies, colliders, pins);
            let bodies = (rigid, &mut state.bodies, moving.as_slice());
            body_pins::hold_points_on_bodies(pins, (&mut state.points, masses), bodies, asleep);
            !touched.is_empty() || !pins.is_empty()
        });
        self.rigid.wake(&touched);
    }

    /// Phase *report*, first half: the frame is checked for a runaway before anyone sees it (within a frame
    /// the check runs every few steps), so no frame that is running away is reported or written.
    fn verify(&mut self, frame: usize) -> Result<(), WorldStepError> {
        let last = self.settings.substeps - 1;
        self.simulation.verify().map_err(|error| self.step_error(frame, last, error))?;
        for system in &mut self.particle_systems {
            system.verify().map_err(|e| particle_error(system, frame, last, e))?;
        }
        Ok(())
    }

    fn step_error(&self, frame: usize, substep: usize, error: StepError) -> WorldStepError {
        let body = error.body().and_then(|b| self.body_object(b)).map(|o| (o.name.clone(), 0));
        let place = error.particle().and_then(|p| self.locate(p)).map(|(o, i)| (o.name.clone(), i)).or(body);
        let (object, element) = place.map_or((None, None), |(o, i)| (Some(o), Some(i)));
        WorldStepError { frame, substep, object, element, error: Box::new(error) }
    }

    /// The report of the current state (also valid for frame 0).
    pub fn report(&self, steps: StepReport) -> FrameReport {
        let state = self.simulation.state();
        let min_height = self
            .particle_systems
            .iter()
            .map(ParticleSystem::lowest_height)
            .chain(std::iter::once(lowest_height(&self.body_surfaces().0)))
            .fold(lowest_height(&state.points.x), |a, b| if b < a { b } else { a });
        let mut max_stretch: Option<Real> = None;
        for object in &self.objects {
            let Some(springs) = object.springs() else { continue };
            for (&[i, j], rest) in springs.ends.iter().zip(&springs.rest_lengths) {
                let (a, b) = (object.points.start + i, object.points.start + j);
                let ratio = (state.points.x[b] - state.points.x[a]).length() / rest;
                max_stretch = Some(max_stretch.map_or(ratio, |m| m.max(ratio)));
            }
        }
        let min_volume_ratio = self
            .objects
            .iter()
            .filter_map(|o| match &o.family {
                Family::SoftBody(soft) => {
                    let (_, ratio) = soft.stress_fields(&state.points.x[o.points.clone()]);
                    Some(ratio.into_iter().fold(Real::INFINITY, Real::min))
                }
                _ => None,
            })
            .reduce(Real::min);
        FrameReport {
            frame: self.frame,
            time: state.time,
            steps,
            energy: self.energy(),
            min_height,
            max_stretch,
            particles_alive: self.particle_systems.iter().map(ParticleSystem::len).collect(),
            rigid_contacts: self.rigid.last.contacts,
            max_contact_impulse: self.rigid.last.max_impulse,
            min_volume_ratio,
            broken_joints: self.broken_joints.clone(),
            contact_events: self.contact_events.clone(),
            bodies_asleep: self.rigid.bodies_asleep(),
            max_joint_error: self.rigid.joints().largest_error(&state.bodies),
        }
    }

    /// Starts the world again from `state` of its objects' points (see [`Simulation::start_from`]); the frame
    /// count goes on.
    pub fn start_from(&mut self, state: State) -> Result<(), crate::SimulationError> {
        self.simulation.start_from(state)
    }

    /// The energy of every object: the mechanical system's and each particle system's (their kinetic energy
    /// and the potential of their fields, gravity included).
    pub fn energy(&self) -> Option<Energy> {
        let particles = self.particle_systems.iter().filter_map(|p| p.simulation().energy());
        particles.fold(self.simulation.energy(), |total, e| {
            let t = total.unwrap_or_default();
            Some(Energy { kinetic: t.kinetic + e.kinetic, potential: t.potential + e.potential })
        })
    }

    /// Everything needed to continue bit for bit: the simulations' checkpoints and the frame index.
    pub fn checkpoint(&self) -> WorldCheckpoint {
        WorldCheckpoint {
            frame: self.frame,
            simulation: self.simulation.checkpoint(),
            particle_systems: self.particle_systems.iter().map(ParticleSystem::checkpoint).collect(),
            rigid_contacts: self.rigid.checkpoint(),
        }
    }

    /// Continues from a checkpoint of a world built from the same scene.
    pub fn restore(&mut self, checkpoint: &WorldCheckpoint) -> Result<(), crate::SimulationError> {
        if checkpoint.particle_systems.len() != self.particle_systems.len() {
            return Err(crate::SimulationError::StateMismatch {
                system: self.particle_systems.len(),
                state: checkpoint.particle_systems.len(),
            });
        }
        self.simulation.restore(&checkpoint.simulation)?;
        if !self.rigid.restore(&checkpoint.rigid_contacts) {
            return Err(crate::SimulationError::StateMismatch { system: 0, state: checkpoint.rigid_contacts.len() });
        }
        for (system, c) in self.particle_systems.iter_mut().zip(&checkpoint.particle_systems) {
            system.restore(c)?;
        }
        self.frame = checkpoint.frame;
        Ok(())
    }
}
