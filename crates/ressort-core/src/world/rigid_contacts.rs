//! The World's rigid-body contacts: found in the *contacts* phase (at the substep's start, before the free
//! motion), resolved in the *constraints* phase (after it), against each other and every collider, with
//! the joints in the same solve.

use crate::collide::Collider;
use crate::math::{DVec3, Real};
use crate::rigid::contact::{ColliderGeometry, ColliderPoses, ContactFinder, ContactPoint, Other};
use crate::rigid::solver::{ContactSolver, SolveReport, SolverSettings};
use crate::rigid::JointSet;
use crate::rigid::RigidBodies;
use crate::simulation::Simulation;
use crate::state::Bodies;

/// The contact finder, the solver and the contacts of the current substep.
#[derive(Default)]
pub struct RigidContacts {
    colliders: Vec<ColliderGeometry>,
    finder: ContactFinder,
    solver: ContactSolver,
    contacts: Vec<ContactPoint>,
    /// The bodies' poses when the contacts were found.
    start: Bodies,
    /// The velocity and angular velocity of each kinematic body over the substep (zero for the others).
    pub moving: Vec<(DVec3, DVec3)>,
    /// The last substep's solve.
    pub last: SolveReport,
}

impl RigidContacts {
    /// The contacts of the bodies with `colliders` (their shapes as parry's) and with each other.
    pub fn new(colliders: &[Collider], settings: SolverSettings) -> Self {
        let colliders = colliders
            .iter()
            .map(|c| {
                let (shape, local) = c.shape.parry_geometry();
                ColliderGeometry { shape, local, friction: c.friction, restitution: c.restitution }
            })
            .collect();
        let mut solver = ContactSolver::new(settings);
        solver.sleep = crate::rigid::sleep::Sleep::new(crate::rigid::sleep::SleepSettings::default());
        Self { colliders, solver, ..Default::default() }
    }

    /// The solver's settings (what it keeps for warm starting stays).
    pub fn set_solver_settings(&mut self, settings: SolverSettings) {
        self.solver.settings = settings;
    }

    /// The contacts at the start of a substep of `h`, colliders at their start poses. A sleeping island that
    /// an awake body, a moving kinematic body or a moving collider reaches wakes, and the contacts are found
    /// again with it awake.
    pub fn find(&mut self, simulation: &Simulation, colliders: &[Collider], h: Real) {
        let Some(bodies) = simulation.system().rigid_bodies() else { return };
        let poses: Vec<ColliderPoses> = colliders.iter().map(Collider::parry_poses).collect();
        let state = &simulation.state().bodies;
        let velocities = bodies.velocities(state, &self.moving);
        let sleep = &mut self.solver.sleep;
        self.contacts = self.finder.find(bodies, state, &velocities, &self.colliders, &poses, sleep.asleep(), h);
        if sleep.count() > 0 {
            let pairs: Vec<(usize, usize)> = self
                .contacts
                .iter()
                .filter_map(|c| match c.key.other {
                    Other::Body(a) => Some((a, c.key.body)),
                    Other::Collider(_) => None,
                })
                .collect();
            let mut woke = sleep.wake_touched(bodies, &self.moving, &pairs);
            let swept: Vec<usize> = (self.contacts.iter())
                .filter(|c| matches!(c.key.other, Other::Collider(k) if poses[k].start != poses[k].end))
                .map(|c| sleep.island_of(c.key.body))
                .collect();
            woke |= sleep.wake_islands(&swept);
            if woke {
                self.contacts =
                    self.finder.find(bodies, state, &velocities, &self.colliders, &poses, sleep.asleep(), h);
            }
        }
        self.start.x.clone_from(&state.x);
        self.start.q.clone_from(&state.q);
    }

    /// The contact impulses on the free motion of the substep.
    pub fn solve(&mut self, simulation: &mut Simulation, colliders: &[Collider], h: Real) {
        if simulation.system().rigid_bodies().is_none() {
            return;
        }
        let poses: Vec<ColliderPoses> = colliders.iter().map(Collider::parry_poses).collect();
        let (solver, contacts, geometry, start) = (&mut self.solver, &self.contacts, &self.colliders, &self.start);
        let moving = &self.moving;
        let mut report = SolveReport::default();
        simulation.modify_state(|state, system| {
            let Some(bodies) = system.rigid_bodies() else { return false };
            let sleeping = solver.sleep.count() > 0;
            // A sleeping body stays where it fell asleep: the free motion is taken back.
            for i in (0..bodies.len()).filter(|&i| solver.sleep.is_asleep(i)) {
                let b = &mut state.bodies;
                (b.x[i], b.q[i], b.p[i], b.l[i]) = (start.x[i], start.q[i], DVec3::ZERO, DVec3::ZERO);
            }
            report = solver.solve(bodies, &mut state.bodies, moving, start, contacts, geometry, &poses, h);
            if solver.sleep.settings.enabled {
                let broken: Vec<usize> = (solver.joints.newly_broken.iter())
                    .flat_map(|&j| {
                        let joint = &solver.joints.joints[j];
                        [Some(joint.body), joint.other].into_iter().flatten()
                    })
                    .map(|i| solver.sleep.island_of(i))
                    .collect();
                solver.sleep.wake_islands(&broken);
                let mut links = solver.touching_bodies();
                links.extend(solver.joints.active_links());
                let restless =
                    restless_bodies(bodies, contacts, moving, &poses, solver.sleep.settings.linear_tolerance);
                solver.sleep.update(bodies, &mut state.bodies, &links, &restless, h);
            }
            sleeping || report.contacts > 0 || solver.joints.any_active() || !solver.joints.newly_broken.is_empty()
        });
        self.last = report;
    }

    /// Wakes the islands of `bodies` (points touched them).
    pub fn wake(&mut self, bodies: &[usize]) {
        let sleep = &mut self.solver.sleep;
        if sleep.count() > 0 {
            let islands: Vec<usize> =
                bodies.iter().filter(|&&b| sleep.is_asleep(b)).map(|&b| sleep.island_of(b)).collect();
            sleep.wake_islands(&islands);
        }
    }

    /// Which bodies sleep.
    pub fn asleep(&self) -> &[bool] {
        self.solver.sleep.asleep()
    }

    /// How many bodies sleep.
    pub fn bodies_asleep(&self) -> usize {
        self.solver.sleep.count()
    }

    /// Islands and sleeping.
    pub fn set_sleep(&mut self, settings: crate::rigid::sleep::SleepSettings) {
        self.solver.sleep.settings = settings;
    }

    /// The joints the solver keeps with the contacts.
    pub fn set_joints(&mut self, joints: JointSet) {
        self.finder.ignored = joints
            .joints
            .iter()
            .filter(|j| !j.spec.collide)
            .filter_map(|j| j.other.map(|o| (o.min(j.body), o.max(j.body))))
            .collect();
        self.solver.joints = joints;
    }

    /// The joints, whether each is broken, and those that broke in the last substep.
    pub fn joints(&self) -> &JointSet {
        &self.solver.joints
    }

    /// The pairs that began or ceased to touch in the last substep.
    pub fn events(&self) -> &[crate::rigid::solver::ContactEvent] {
        &self.solver.events
    }

    /// The contacts of the current substep.
    pub fn contacts(&self) -> &[ContactPoint] {
        &self.contacts
    }

    /// The solver's warm-start impulses, as checkpoint words.
    pub fn checkpoint(&self) -> Vec<Real> {
        self.solver.checkpoint()
    }

    /// Reads [`RigidContacts::checkpoint`]'s words (none: nothing kept); false when they are inconsistent.
    pub fn restore(&mut self, words: &[Real]) -> bool {
        let nothing = [Real::from_bits(0)];
        self.solver.restore(if words.is_empty() { &nothing } else { words }).is_some()
    }
}

/// The bodies in contact with a kinematic body or a collider that moves faster than `tolerance`: they may not
/// fall asleep (a crate carried by a lift keeps still relative to it, not in the world).
fn restless_bodies(
    bodies: &RigidBodies,
    contacts: &[ContactPoint],
    moving: &[(DVec3, DVec3)],
    poses: &[ColliderPoses],
    tolerance: Real,
) -> Vec<usize> {
    let stirs = |other: Other| match other {
        Other::Body(a) => {
            !bodies.bodies[a].is_dynamic() && moving.get(a).is_some_and(|(v, w)| v.length() + w.length() > tolerance)
        }
        Other::Collider(k) => poses.get(k).is_some_and(|p| p.start != p.end),
    };
    contacts.iter().filter(|c| stirs(c.key.other)).map(|c| c.key.body).collect()
}
