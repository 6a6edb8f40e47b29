//! The contact impulses of the World's constraints phase: Box2D v3's soft step (Catto, "Solver2D", 2024),
//! one substep of it after the integrator's free motion.
//!
//! The integrator has moved each body freely from its start state to `(x_f, q_f, v_f, ω_f)`. The solver then
//! works on the velocities, with the contacts found at the start of the substep, anchored where they were
//! found (`r = c − x₀` for each side, `c` the midpoint of the two contact points, `x₀` the centres at the
//! start), the normal `n` fixed:
//!
//! ```text
//! warm start   apply the normal impulses the same contacts needed last substep
//! solve        k iterations:   s = s_now − h v_n,f   (the end separation if the bodies stopped now)
//!              s > 0:  v_n ≥ −s/h                    speculative: close the gap, never overshoot
//!              s ≤ 0:  v_n ≥ min(−b s, v_push)       push an overlap out at the rate of a soft spring,
//!                      b = ω/(2ζ + hω)               ω = 2π·30 Hz, ζ = 10 (Box2D v3's soft contact)
//!              Δλ = −m_n (v_n − target), λ ≥ 0; friction |λ_t| ≤ μ λ (Coulomb's cone) on two tangents
//! positions    x ← x_f + h (v − v_f),  q ← C(h (ω − ω_f)) q_f      (as if the free motion had these
//!                                                                velocities: exact for symplectic Euler)
//! relax        j iterations of the same at the end poses and their separations, without the push-out (so
//!              it does not become a bounce: the overlap is gone from the positions, its velocity is taken
//!              back), on the contacts that touch there (a gap still open is the next substep's)
//! restitution  where the approach was faster than 1 m/s: v_n ← −e v_n,impact + the free motion's change
//!              after the impact (λ ≥ 0), v_n,impact the normal velocity at the moment the gap found at
//!              detection closes within the free motion
//! ```
//! The velocity constraint is hard (`v_n ≥ 0` is met, not softened) and only the push-out of an overlap is
//! soft: a resting contact carries its load with no steady overlap, and a body arriving fast at a contact it
//! touches is stopped there rather than let in by a fraction of its speed.
//! Impulses change `P` by `J` and `L` by `r × J` on each side with the same `c`: the linear momentum and
//! the angular momentum `Σ x₀ × P + L` of the bodies are conserved by every contact of the solve, and the
//! end positions `x₀ + h v` (the free motion of a body without forces) carry the same angular momentum;
//! the relax and restitution impulses act at the end poses (`c` the midpoint of the contact points there,
//! `r = c − x`), where they conserve `Σ x × P + L` too. Friction is `√(μ₁μ₂)`, restitution the larger of
//! the two (documented in `docs/rigid-bodies.md`). Contacts are solved in the order they were found, so the
//! result is the same on any number of threads.

use std::collections::BTreeMap;

use parry3d_f64::math::Pose;

use super::contact::{shape_pose, ColliderGeometry, ColliderPoses, ContactPoint, Other};
use super::dynamics::RigidBodies;
use super::joint::perpendicular;
use super::joint_rows::{JointRow, JointSet};
use super::rotation::cayley;
use super::sleep::Sleep;
use crate::math::{DMat3, DVec3, Real};
use crate::state::{normalize_orientations, Bodies};

/// The solver's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverSettings {
    /// Iterations with the soft push-out.
    pub iterations: usize,
    /// Iterations without it, after the positions are updated.
    pub relax_iterations: usize,
    /// Stiffness of the push-out spring [Hz] (at most a quarter of the substep rate).
    pub contact_hertz: Real,
    /// Its damping ratio.
    pub damping_ratio: Real,
    /// Fastest push-out [m/s].
    pub push_max_velocity: Real,
    /// Slower approaches do not bounce [m/s].
    pub restitution_threshold: Real,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            iterations: 16,
            relax_iterations: 8,
            contact_hertz: 30.0,
            damping_ratio: 10.0,
            push_max_velocity: 3.0,
            restitution_threshold: 1.0,
        }
    }
}

/// The velocity of each body during the solve, and its inverse mass and world inverse inertia.
pub(super) struct Motion {
    pub v: Vec<DVec3>,
    pub w: Vec<DVec3>,
    pub inv_mass: Vec<Real>,
    pub inv_inertia: Vec<DMat3>,
}

impl Motion {
    /// The relative velocity along `axis` of `body` against `other` (none: the world, at rest).
    #[inline(always)]
    pub fn speed(&self, axis: &Axis, body: usize, other: Option<usize>) -> Real {
        let mut speed = axis.d.dot(self.v[body]) + axis.arm_body.dot(self.w[body]);
        if let Some(o) = other {
            speed -= axis.d.dot(self.v[o]) + axis.arm_other.dot(self.w[o]);
        }
        speed
    }

    /// An impulse `λ` along `axis` on `body`, and `−λ` on `other`.
    #[inline(always)]
    pub fn push(&mut self, axis: &Axis, body: usize, other: Option<usize>, impulse: Real) {
        self.v[body] += (self.inv_mass[body] * impulse) * axis.d;
        self.w[body] += impulse * axis.turn_body;
        if let Some(o) = other {
            self.v[o] -= (self.inv_mass[o] * impulse) * axis.d;
            self.w[o] -= impulse * axis.turn_other;
        }
    }
}

/// One direction of a constraint (a contact's normal or a tangent, a joint's axis), its Jacobian
/// precomputed: for a unit impulse along `d` at arm `r`, the body's velocity changes by `d/m` and its
/// angular velocity by `I⁻¹ (r × d)`; the relative velocity along `d` is
/// `d·(v_b − v_a) + (r_b × d)·ω_b − (r_a × d)·ω_a`. An angular direction has `d = 0` and the axis itself
/// for both arms.
#[derive(Clone, Copy, Default)]
pub(super) struct Axis {
    pub d: DVec3,
    pub arm_body: DVec3,
    pub arm_other: DVec3,
    pub turn_body: DVec3,
    pub turn_other: DVec3,
    /// `1 / (1/m_b + 1/m_a + (r_b × d)·I_b⁻¹(r_b × d) + (r_a × d)·I_a⁻¹(r_a × d))`.
    pub mass: Real,
}

impl Axis {
    /// The direction `d` with the angular parts `arm_body`, `arm_other` (`r × d` for a push at arm `r`),
    /// between `body` and `other`, and its effective mass.
    pub fn new(d: DVec3, arm_body: DVec3, arm_other: DVec3, body: usize, other: Option<usize>, m: &Motion) -> Self {
        // `d` is a unit vector or zero (an angular direction).
        let linear = if d == DVec3::ZERO { 0.0 } else { 1.0 };
        let turn_body = m.inv_inertia[body] * arm_body;
        let mut k = linear * m.inv_mass[body] + arm_body.dot(turn_body);
        let mut turn_other = DVec3::ZERO;
        if let Some(o) = other {
            turn_other = m.inv_inertia[o] * arm_other;
            k += linear * m.inv_mass[o] + arm_other.dot(turn_other);
        }
        Self { d, arm_body, arm_other, turn_body, turn_other, mass: if k > 0.0 { 1.0 / k } else { 0.0 } }
    }
}

/// One contact point, ready to solve.
struct Row {
    body: usize,
    other: Option<usize>,
    /// The normal, then the two tangents.
    axes: [Axis; 3],
    /// End separation if nothing moved from here on [m].
    separation: Real,
    /// The other side's material velocity (a moving collider's) [m/s].
    surface_velocity: DVec3,
    friction: Real,
    restitution: Real,
    /// The normal velocity at impact, and the one the bounce leaves with at the end of the step [m/s].
    approach: Real,
    bounce: Real,
    normal_impulse: Real,
    tangent_impulse: [Real; 2],
    max_normal_impulse: Real,
}

impl Row {
    /// The relative velocity along axis `k` (0: the normal).
    #[inline(always)]
    fn speed(&self, m: &Motion, k: usize) -> Real {
        let a = &self.axes[k];
        m.speed(a, self.body, self.other) - a.d.dot(self.surface_velocity)
    }

    /// An impulse `λ` along axis `k` on the body, and `−λ` on the other side.
    #[inline(always)]
    fn push(&self, m: &mut Motion, k: usize, impulse: Real) {
        m.push(&self.axes[k], self.body, self.other, impulse);
    }

    /// Sets the lever arms from each centre of mass to the point where the impulses act, and each axis'
    /// Jacobian and effective mass there.
    fn set_arms(&mut self, r_body: DVec3, r_other: DVec3, m: &Motion) {
        for axis in &mut self.axes {
            let d = axis.d;
            *axis = Axis::new(d, r_body.cross(d), r_other.cross(d), self.body, self.other, m);
        }
    }
}

/// The push-out of an overlap over one step (module documentation): `v_n ≥ min(−rate · s, push_max)`.
#[derive(Clone, Copy, Debug)]
struct Softness {
    rate: Real,
    push_max: Real,
}

/// A normal impulse kept for warm starting, and where it acted on the body (in the body's shape frame).
///
/// Friction starts from zero every substep: warm-started friction impulses, stale once the load has moved
/// between the corners of a rocking box, made tall stacks rock more (a 10-box stack fell over in 10 s with
/// them and stands without).
#[derive(Clone, Copy, Debug, PartialEq)]
struct KeptImpulse {
    local: DVec3,
    normal: Real,
}

/// A new contact takes the impulse of last substep's contact of the same pair nearest to it on the body,
/// when that is this close [m]. Matching by place rather than by the shapes' feature ids keeps the warm
/// start when the clip of two faces names a corner by the other face's vertex from one substep to the next.
const WARM_MATCH_DISTANCE: Real = 0.01;

/// The solver, the joints, and the impulses it keeps for warm starting.
#[derive(Clone, Debug, Default)]
pub struct ContactSolver {
    pub settings: SolverSettings,
    /// Last substep's impulses, per pair (the other side, the body).
    warm: BTreeMap<(Other, usize), Vec<KeptImpulse>>,
    /// The joints, solved in the same sweeps (before the contacts).
    pub joints: JointSet,
    /// The pairs that began or ceased to touch in the last substep, in the order of the pairs.
    pub events: Vec<ContactEvent>,
    /// Islands and sleeping; the solve sees a sleeping body as fixed.
    pub sleep: Sleep,
    /// The pairs that touch after the last substep, with their normal impulse (see `touching`).
    touching_now: BTreeMap<(Other, usize), Real>,
}

/// Two sides that began or ceased to touch (to carry a normal impulse) in a substep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactEvent {
    pub began: bool,
    pub other: Other,
    pub body: usize,
    /// The pair's total normal impulse in the substep it began [N·s] (0 for an end).
    pub impulse: Real,
}

/// What the solver reports of one substep.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    pub contacts: usize,
    /// Largest normal impulse [N·s].
    pub max_impulse: Real,
}

impl ContactSolver {
    pub fn new(settings: SolverSettings) -> Self {
        Self { settings, ..Self::default() }
    }

    /// Last substep's normal impulse for each of `contacts`: each takes the nearest unused kept impulse of
    /// its pair.
    fn warm_starts(&self, contacts: &[ContactPoint]) -> Vec<Real> {
        let mut used: BTreeMap<(Other, usize), Vec<bool>> = BTreeMap::new();
        contacts
            .iter()
            .map(|c| {
                let pair = (c.key.other, c.key.body);
                let Some(kept) = self.warm.get(&pair) else { return 0.0 };
                let used = used.entry(pair).or_insert_with(|| vec![false; kept.len()]);
                let nearest = (0..kept.len())
                    .filter(|&k| !used[k])
                    .map(|k| (k, (kept[k].local - c.local_body).length()))
                    .filter(|&(_, d)| d <= WARM_MATCH_DISTANCE)
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                nearest.map_or(0.0, |(k, _)| {
                    used[k] = true;
                    kept[k].normal
                })
            })
            .collect()
    }

    /// The pairs of bodies whose contacts carried a normal impulse in the last substep.
    pub fn touching_bodies(&self) -> Vec<(usize, usize)> {
        let pairs = self.touching_now.keys();
        pairs.filter_map(|&(other, body)| if let Other::Body(a) = other { Some((a, body)) } else { None }).collect()
    }

    /// The pairs whose contacts carried a normal impulse in the last substep, with its sum [N·s] (read from
    /// the warm-start impulses, so a resumed run knows them too).
    fn touching(&self) -> BTreeMap<(Other, usize), Real> {
        let sums = self.warm.iter().map(|(&pair, kept)| (pair, kept.iter().map(|k| k.normal).sum::<Real>()));
        sums.filter(|&(_, sum)| sum > 0.0).collect()
    }

    /// The pairs that touch now (from the warm-start impulses) against those that touched `before`: the
    /// events of the substep.
    fn record_events(&mut self, before: BTreeMap<(Other, usize), Real>) {
        self.touching_now = self.touching();
        let after = &self.touching_now;
        self.events.clear();
        let ended = before.keys().filter(|pair| !after.contains_key(pair)).map(|&(other, body)| ContactEvent {
            began: false,
            other,
            body,
            impulse: 0.0,
        });
        let began = after
            .iter()
            .filter(|(pair, _)| !before.contains_key(pair))
            .map(|(&(other, body), &impulse)| ContactEvent { began: true, other, body, impulse });
        self.events.extend(ended.chain(began));
    }

    /// Resolves `contacts` (found at the substep's start, when the bodies were at `start`) and the joints on the
    /// bodies' free motion `state` over a substep of `h`; colliders are where `collider_poses` put them at
    /// the substep's end; `moving` gives the velocities of the bodies that are not dynamic (kinematic ones).
    /// The pairs that began or ceased to touch are then in [`ContactSolver::events`].
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        bodies: &RigidBodies,
        state: &mut Bodies,
        moving: &[(DVec3, DVec3)],
        start: &Bodies,
        contacts: &[ContactPoint],
        colliders: &[ColliderGeometry],
        collider_poses: &[ColliderPoses],
        h: Real,
    ) -> SolveReport {
        self.joints.newly_broken.clear();
        let before = std::mem::take(&mut self.touching_now);
        if contacts.is_empty() && !self.joints.any_active() {
            self.keep_sleeping_pairs();
            self.record_events(before);
            return SolveReport::default();
        }
        let n = bodies.len();
        let inertia: Vec<DMat3> = (0..n)
            .map(|i| {
                let r = DMat3::from_quat(state.q[i]);
                r * DMat3::from_diagonal(bodies.bodies[i].inertia) * r.transpose()
            })
            .collect();
        let velocities = bodies.velocities(state, moving);
        // The bodies the solve moves: the dynamic ones that are awake.
        let free: Vec<bool> = (0..n).map(|i| bodies.bodies[i].is_dynamic() && !self.sleep.is_asleep(i)).collect();
        let mut motion = Motion {
            v: velocities.iter().map(|v| v.0).collect(),
            w: velocities.iter().map(|v| v.1).collect(),
            inv_mass: (0..n).map(|i| if free[i] { bodies.bodies[i].inverse_mass() } else { 0.0 }).collect(),
            inv_inertia: (0..n).map(|i| if free[i] { inertia[i].inverse() } else { DMat3::ZERO }).collect(),
        };
        let (v_free, w_free) = (motion.v.clone(), motion.w.clone());
        let poses: Vec<Pose> = (0..n).map(|i| shape_pose(bodies, state, i)).collect();
        let warm = self.warm_starts(contacts);
        let mut rows: Vec<Row> = contacts
            .iter()
            .zip(warm)
            .map(|(c, warm)| row(c, warm, &start.x, &poses, colliders, collider_poses, &motion, h))
            .collect();
        let mut joint_rows: Vec<JointRow> = self.joints.rows(start, state, &motion, h);
        for row in &rows {
            row.push(&mut motion, 0, row.normal_impulse);
        }
        let soft = self.softness(h);
        for _ in 0..self.settings.iterations {
            for row in &mut joint_rows {
                row.solve(&mut motion);
            }
            for row in &mut rows {
                solve_row(row, &mut motion, h, Some(soft));
            }
        }
        for i in (0..n).filter(|&i| free[i]) {
            state.x[i] += h * (motion.v[i] - v_free[i]);
            state.q[i] = cayley(h * (motion.w[i] - w_free[i])) * state.q[i];
        }
        normalize_orientations(&mut state.q);
        let poses: Vec<Pose> = (0..n).map(|i| shape_pose(bodies, state, i)).collect();
        for (row, c) in rows.iter_mut().zip(contacts) {
            let (point_body, point_other) = contact_points(c, &poses, colliders, collider_poses);
            let anchor = 0.5 * (point_body + point_other);
            row.separation = row.axes[0].d.dot(point_body - point_other);
            row.set_arms(anchor - state.x[row.body], row.other.map_or(DVec3::ZERO, |a| anchor - state.x[a]), &motion);
        }
        self.joints.relax_rows(&mut joint_rows, state, &motion, h);
        for _ in 0..self.settings.relax_iterations {
            for row in joint_rows.iter_mut().filter(|r| r.relaxes()) {
                row.solve(&mut motion);
            }
            for row in &mut rows {
                solve_row(row, &mut motion, h, None);
            }
        }
        for row in &mut rows {
            restitute(row, &mut motion, self.settings.restitution_threshold);
        }
        for i in (0..n).filter(|&i| free[i]) {
            state.p[i] = bodies.bodies[i].mass * motion.v[i];
            state.l[i] = inertia[i] * motion.w[i];
        }
        self.joints.finish(&joint_rows, h);
        self.keep_sleeping_pairs();
        if !self.warm.is_empty() {
            for c in contacts {
                self.warm.remove(&(c.key.other, c.key.body));
            }
        }
        let mut report = SolveReport { contacts: rows.len(), max_impulse: 0.0 };
        for (row, c) in rows.iter().zip(contacts) {
            let kept = KeptImpulse { local: c.local_body, normal: row.normal_impulse };
            self.warm.entry((c.key.other, c.key.body)).or_default().push(kept);
            report.max_impulse = report.max_impulse.max(row.max_normal_impulse);
        }
        self.record_events(before);
        report
    }

    /// Forgets last substep's impulses but those of the pairs that sleep (found no more while they sleep,
    /// they still touch: no end of contact is reported, and they wake with their impulses).
    fn keep_sleeping_pairs(&mut self) {
        if self.sleep.count() == 0 {
            self.warm.clear();
            return;
        }
        let sleep = &self.sleep;
        let asleep = |other: Other| matches!(other, Other::Body(a) if sleep.is_asleep(a));
        self.warm.retain(|&(other, body), _| sleep.is_asleep(body) || asleep(other));
    }

    /// The push-out of overlaps over a step of `h`.
    fn softness(&self, h: Real) -> Softness {
        let hertz = self.settings.contact_hertz.min(0.25 / h);
        let omega = 2.0 * std::f64::consts::PI * hertz;
        Softness {
            rate: omega / (2.0 * self.settings.damping_ratio + h * omega),
            push_max: self.settings.push_max_velocity,
        }
    }
}

/// Contact `c` ready to solve, with its warm-start normal impulse.
#[allow(clippy::too_many_arguments)]
fn row(
    c: &ContactPoint,
    normal_impulse: Real,
    start: &[DVec3],
    poses: &[Pose],
    colliders: &[ColliderGeometry],
    collider_poses: &[ColliderPoses],
    motion: &Motion,
    h: Real,
) -> Row {
    let body = c.key.body;
    let (point_body, point_other) = contact_points(c, poses, colliders, collider_poses);
    let (other, surface_velocity) = match c.key.other {
        Other::Body(a) => (Some(a), DVec3::ZERO),
        Other::Collider(k) => {
            (None, collider_poses.get(k).copied().unwrap_or(ColliderPoses::STILL).velocity_at(point_other, h))
        }
    };
    let normal = c.normal;
    let t0 = perpendicular(normal);
    let tangents = [t0, normal.cross(t0)];
    let axis = |d: DVec3| Axis { d, ..Axis::default() };
    let mut row = Row {
        body,
        other,
        axes: [axis(normal), axis(tangents[0]), axis(tangents[1])],
        separation: 0.0,
        surface_velocity,
        friction: c.friction,
        restitution: c.restitution,
        approach: c.approach,
        bounce: 0.0,
        normal_impulse,
        tangent_impulse: [0.0; 2],
        max_normal_impulse: 0.0,
    };
    row.set_arms(c.anchor - start[body], other.map_or(DVec3::ZERO, |a| c.anchor - start[a]), motion);
    let free_normal_velocity = row.speed(motion, 0);
    row.separation = normal.dot(point_body - point_other) - h * free_normal_velocity;
    let (impact, after) = velocity_at_impact(c.separation, c.approach, free_normal_velocity, h);
    row.approach = impact;
    row.bounce = -row.restitution * impact + after;
    row
}

/// The normal velocity at the moment a gap `s₀` closes, when the relative normal velocity goes linearly
/// from `v₀` (at detection) to `v₁` (the free motion's, at the end of the step of `h`): the smallest
/// `τ ∈ [0, 1]` with `s₀ + h (v₀ τ + ½ (v₁ − v₀) τ²) = 0` gives `v₀ + τ (v₁ − v₀)` (`v₀` for an overlap,
/// `v₁` when the gap does not close within the step); and the change of velocity the free motion makes
/// after the impact, `(1 − τ)(v₁ − v₀)`.
fn velocity_at_impact(s0: Real, v0: Real, v1: Real, h: Real) -> (Real, Real) {
    if s0 <= 0.0 {
        return (v0, v1 - v0);
    }
    let (a, b, c) = (0.5 * h * (v1 - v0), h * v0, s0);
    let tau = if a.abs() < 1e-12 * (b.abs() + c) {
        (b < 0.0).then(|| -c / b)
    } else {
        let discriminant = b * b - 4.0 * a * c;
        (discriminant >= 0.0).then(|| {
            let root = discriminant.sqrt();
            let (t1, t2) = ((-b - root) / (2.0 * a), (-b + root) / (2.0 * a));
            if t1.min(t2) >= 0.0 {
                t1.min(t2)
            } else {
                t1.max(t2)
            }
        })
    };
    let tau = tau.filter(|t| (0.0..=1.0).contains(t)).unwrap_or(1.0);
    (v0 + tau * (v1 - v0), (1.0 - tau) * (v1 - v0))
}

/// The points of contact `c` on its body and on the other side, in the world at `poses` (a collider at its
/// end pose).
fn contact_points(
    c: &ContactPoint,
    poses: &[Pose],
    colliders: &[ColliderGeometry],
    collider_poses: &[ColliderPoses],
) -> (DVec3, DVec3) {
    let point_body = poses[c.key.body].transform_point(c.local_body);
    let point_other = match c.key.other {
        Other::Body(a) => poses[a].transform_point(c.local_other),
        Other::Collider(k) => {
            let placed = collider_poses.get(k).copied().unwrap_or(ColliderPoses::STILL);
            (placed.end * colliders[k].local).transform_point(c.local_other)
        }
    };
    (point_body, point_other)
}

/// One iteration on one contact: the normal impulse (with the push-out of an overlap when `soft` is given),
/// then friction within the cone of the new normal impulse.
fn solve_row(row: &mut Row, m: &mut Motion, h: Real, soft: Option<Softness>) {
    let vn = row.speed(m, 0);
    let s = row.separation;
    // Relaxing, a contact whose gap is still open has nothing to hold: the next substep finds it again.
    if soft.is_some() || s <= 0.0 {
        let bias = match soft {
            _ if s > 0.0 => s / h,
            Some(soft) => (soft.rate * s).max(-soft.push_max),
            None => 0.0,
        };
        let delta = -row.axes[0].mass * (vn + bias);
        let total = (row.normal_impulse + delta).max(0.0);
        let applied = total - row.normal_impulse;
        row.normal_impulse = total;
        row.max_normal_impulse = row.max_normal_impulse.max(total);
        row.push(m, 0, applied);
    }

    let limit = row.friction * row.normal_impulse;
    let mut wanted: [Real; 2] =
        std::array::from_fn(|k| row.tangent_impulse[k] - row.axes[k + 1].mass * row.speed(m, k + 1));
    let length = (wanted[0] * wanted[0] + wanted[1] * wanted[1]).sqrt();
    if length > limit {
        let scale = if length > 0.0 { limit / length } else { 0.0 };
        wanted = [wanted[0] * scale, wanted[1] * scale];
    }
    let before = std::mem::replace(&mut row.tangent_impulse, wanted);
    for (k, (now, was)) in wanted.iter().zip(before).enumerate() {
        row.push(m, k + 1, now - was);
    }
}

/// The bounce: a contact that touches at the end of the step, approached faster than `threshold` and pushed
/// leaves at `e` times its speed at impact.
fn restitute(row: &mut Row, m: &mut Motion, threshold: Real) {
    if row.restitution == 0.0 || row.approach > -threshold || row.max_normal_impulse == 0.0 || row.separation > 0.0 {
        return;
    }
    let vn = row.speed(m, 0);
    let delta = -row.axes[0].mass * (vn - row.bounce);
    let total = (row.normal_impulse + delta).max(0.0);
    let applied = total - row.normal_impulse;
    row.normal_impulse = total;
    row.max_normal_impulse = row.max_normal_impulse.max(total);
    row.push(m, 0, applied);
}

/// The warm-start impulses as checkpoint words, and back.
impl ContactSolver {
    /// Every kept impulse: its pair (by bits), then each point's place and impulses; then which joints are
    /// broken (when there are joints).
    pub fn checkpoint(&self) -> Vec<Real> {
        let mut words = vec![Real::from_bits(self.warm.len() as u64)];
        for (&(other, body), kept) in &self.warm {
            let (kind, index) = match other {
                Other::Body(i) => (0u64, i as u64),
                Other::Collider(k) => (1u64, k as u64),
            };
            words.extend([kind, index, body as u64, kept.len() as u64].map(Real::from_bits));
            for k in kept {
                words.extend([k.local.x, k.local.y, k.local.z, k.normal]);
            }
        }
        if !self.joints.joints.is_empty() {
            words.extend(self.joints.checkpoint());
        }
        if self.sleep.settings.enabled {
            words.extend(self.sleep.checkpoint());
        }
        words
    }

    /// Reads what [`ContactSolver::checkpoint`] wrote; `None` when the words are inconsistent.
    pub fn restore(&mut self, words: &[Real]) -> Option<()> {
        let mut words = words.iter().copied();
        let mut next = || words.next();
        let pairs = next()?.to_bits();
        let mut warm = BTreeMap::new();
        for _ in 0..pairs {
            let (kind, index, body, count) =
                (next()?.to_bits(), next()?.to_bits(), next()?.to_bits(), next()?.to_bits());
            let other = match kind {
                0 => Other::Body(index as usize),
                1 => Other::Collider(index as usize),
                _ => return None,
            };
            let mut kept = Vec::new();
            for _ in 0..count.min(1 << 20) {
                let (x, y, z, normal) = (next()?, next()?, next()?, next()?);
                kept.push(KeptImpulse { local: DVec3::new(x, y, z), normal });
            }
            warm.insert((other, body as usize), kept);
        }
        if !self.joints.joints.is_empty() {
            self.joints.restore(&mut words)?;
        }
        let mut words = words.peekable();
        if self.sleep.settings.enabled && words.peek().is_some() {
            self.sleep.restore(&mut words)?;
        }
        if words.next().is_some() {
            return None;
        }
        self.warm = warm;
        self.touching_now = self.touching();
        Some(())
    }
}
