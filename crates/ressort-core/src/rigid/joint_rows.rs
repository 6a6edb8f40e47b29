//! The joints' rows in the constraint solver: what each kind of joint asks of the velocities (the table in
//! [`super::joint`]), and which joints broke.
//!
//! The rows start from no impulse each substep. Warm-started with last substep's impulses, the rows of a
//! chain folded on itself, jammed against a contact between two of its links, grew their impulses from one
//! substep to the next and fed the chain energy (an 8-link chain went from 155 J to 200 J at 16 substeps a
//! frame); started cold they hold it within 0.2 % and its joints closer.

use crate::math::{DVec3, Real};
use crate::state::Bodies;

use super::joint::{perpendicular, Joint, JointFrames, JointKind};
use super::solver::{Axis, Motion};

/// One constraint direction of a joint, by what it measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    /// The anchors' offset along world axis k.
    Point(usize),
    /// The second side's axis off the first's, about the kth direction ⊥ the axis.
    Align(usize),
    /// The rotation off the rest orientation about world axis k.
    Lock(usize),
    /// The anchors' offset along the kth direction ⊥ the axis.
    Slide(usize),
    /// The hinge angle above its lower limit (`false`) or below its upper one (`true`).
    AngleLimit(bool),
    /// The travel along the axis within its limits.
    SlideLimit(bool),
    /// The hinge's motor.
    Motor,
    /// The anchors' distance at the rest length.
    Length,
    /// The anchors' distance within the range.
    LengthLimit(bool),
    /// The anchors' distance pulled to the rest length by the spring.
    Spring,
}

/// How a row bounds and aims its impulse.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Rule {
    Equality,
    Limit,
    Motor { velocity: Real, max_torque: Real },
    Spring { stiffness: Real, damping: Real },
}

/// The rows of a joint of `joint`'s kind and options, in a fixed order.
fn slots(joint: &Joint) -> Vec<Slot> {
    let spec = &joint.spec;
    let limits = |make: fn(bool) -> Slot| if spec.limits.is_some() { vec![make(false), make(true)] } else { vec![] };
    let point = [Slot::Point(0), Slot::Point(1), Slot::Point(2)];
    let lock = [Slot::Lock(0), Slot::Lock(1), Slot::Lock(2)];
    match spec.kind {
        JointKind::Ball => point.to_vec(),
        JointKind::Hinge => {
            let mut slots = [point.as_slice(), &[Slot::Align(0), Slot::Align(1)]].concat();
            slots.extend(limits(Slot::AngleLimit));
            slots.extend(spec.motor.map(|_| Slot::Motor));
            slots
        }
        JointKind::Prismatic => {
            let mut slots = [lock.as_slice(), &[Slot::Slide(0), Slot::Slide(1)]].concat();
            slots.extend(limits(Slot::SlideLimit));
            slots
        }
        JointKind::Fixed => [point, lock].concat(),
        JointKind::Distance => {
            let mut slots = match (spec.spring, spec.limits) {
                (Some(_), _) => vec![Slot::Spring],
                (None, Some(_)) => vec![],
                (None, None) => vec![Slot::Length],
            };
            slots.extend(limits(Slot::LengthLimit));
            slots
        }
    }
}

/// The two directions ⊥ unit `axis`.
fn across(axis: DVec3) -> [DVec3; 2] {
    let t = perpendicular(axis);
    [t, axis.cross(t)]
}

/// A row's direction (`d`, and the angular parts on the body and the other side) with its error `C` and rule.
struct Measure {
    d: DVec3,
    arm_body: DVec3,
    arm_other: DVec3,
    error: Real,
    rule: Rule,
}

impl Measure {
    /// A push along unit `d` at `point` on both sides (the centres of mass as `f` has them).
    fn linear(f: &JointFrames, d: DVec3, point: DVec3, error: Real, rule: Rule) -> Self {
        Self { d, arm_body: (point - f.centre[1]).cross(d), arm_other: (point - f.centre[0]).cross(d), error, rule }
    }

    /// A turn about unit `axis`.
    fn angular(axis: DVec3, error: Real, rule: Rule) -> Self {
        Self { d: DVec3::ZERO, arm_body: axis, arm_other: axis, error, rule }
    }
}

/// What `slot` of `joint` measures: its directions and lever arms at frames `f` (the substep's start, where
/// the impulses act, so that they conserve momentum as the contacts' do), its error at frames `e` (the free
/// motion's end).
fn measure(joint: &Joint, slot: Slot, f: &JointFrames, e: &JointFrames) -> Measure {
    let spec = &joint.spec;
    let (offset, offset_now) = (f.anchor[1] - f.anchor[0], e.anchor[1] - e.anchor[0]);
    let (axis, axis_now) = (f.axis[0], e.axis[0]);
    // Where a push along the line of the anchors acts on both sides.
    let middle = 0.5 * (f.anchor[0] + f.anchor[1]);
    let [lo, hi] = spec.limits.unwrap_or([0.0; 2]);
    let signed = |upper: bool, value: Real| if upper { (-1.0, hi - value) } else { (1.0, value - lo) };
    let distance = offset_now.length();
    let line = if offset.length() > 1e-12 { offset.normalize() } else { axis };
    match slot {
        Slot::Point(k) => {
            let d = DVec3::AXES[k];
            Measure::linear(f, d, middle, d.dot(offset_now), Rule::Equality)
        }
        Slot::Align(k) => {
            let t = across(axis)[k];
            Measure::angular(t, t.dot(axis_now.cross(e.axis[1])), Rule::Equality)
        }
        Slot::Lock(k) => Measure::angular(DVec3::AXES[k], e.orientation_error[k], Rule::Equality),
        Slot::Slide(k) => {
            let t = across(axis)[k];
            Measure::linear(f, t, f.anchor[1], t.dot(offset_now), Rule::Equality)
        }
        Slot::AngleLimit(upper) => {
            let (sign, error) = signed(upper, e.angle());
            Measure::angular(sign * axis, error, Rule::Limit)
        }
        Slot::SlideLimit(upper) => {
            let (sign, error) = signed(upper, axis_now.dot(offset_now));
            Measure::linear(f, sign * axis, f.anchor[1], error, Rule::Limit)
        }
        Slot::Motor => {
            let motor = spec.motor.expect("a motor slot has a motor");
            Measure::angular(axis, 0.0, Rule::Motor { velocity: motor.velocity, max_torque: motor.max_torque })
        }
        Slot::Length => Measure::linear(f, line, middle, distance - joint.range()[0], Rule::Equality),
        Slot::LengthLimit(upper) => {
            let [min, max] = joint.range();
            let (sign, error) = if upper { (-1.0, max - distance) } else { (1.0, distance - min) };
            Measure::linear(f, sign * line, middle, error, Rule::Limit)
        }
        Slot::Spring => {
            let spring = spec.spring.expect("a spring slot has a spring");
            let rest = spec.length.unwrap_or(joint.range()[0]);
            let rule = Rule::Spring { stiffness: spring.stiffness, damping: spring.damping };
            Measure::linear(f, line, middle, distance - rest, rule)
        }
    }
}

/// One row, ready to solve: `J v + bias + γ λ = 0` (or `≥` for a limit), `λ` within `[lower, upper]`.
pub(super) struct JointRow {
    joint: usize,
    slot: usize,
    body: usize,
    other: Option<usize>,
    axis: Axis,
    rule: Rule,
    error: Real,
    bias: Real,
    gamma: Real,
    /// `1 / (1/m_eff + γ)`.
    mass: Real,
    lower: Real,
    upper: Real,
    impulse: Real,
    /// Whether the relax sweeps solve it.
    relax: bool,
}

impl JointRow {
    /// One Gauss–Seidel update.
    pub fn solve(&mut self, m: &mut Motion) {
        if self.mass == 0.0 {
            return;
        }
        let residual = m.speed(&self.axis, self.body, self.other) + self.bias + self.gamma * self.impulse;
        let total = (self.impulse - self.mass * residual).clamp(self.lower, self.upper);
        let applied = total - self.impulse;
        self.impulse = total;
        m.push(&self.axis, self.body, self.other, applied);
    }

    /// Whether the relax sweeps take it.
    pub fn relaxes(&self) -> bool {
        self.relax
    }
}

/// The joints and whether each is broken.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JointSet {
    pub joints: Vec<Joint>,
    slots: Vec<Vec<Slot>>,
    broken: Vec<bool>,
    /// The joints that broke in the last substep.
    pub newly_broken: Vec<usize>,
}

impl JointSet {
    pub fn new(joints: Vec<Joint>) -> Self {
        let slots: Vec<Vec<Slot>> = joints.iter().map(slots).collect();
        let broken = vec![false; joints.len()];
        Self { joints, slots, broken, newly_broken: Vec::new() }
    }

    /// Whether any joint still acts.
    pub fn any_active(&self) -> bool {
        self.broken.iter().any(|b| !b)
    }

    /// The pairs of bodies each unbroken joint between two bodies holds together (they share an island).
    pub fn active_links(&self) -> Vec<(usize, usize)> {
        let joints = self.joints.iter().enumerate().filter(|(j, _)| !self.broken[*j]);
        joints.filter_map(|(_, joint)| joint.other.map(|o| (o, joint.body))).collect()
    }

    /// Whether joint `j` has broken.
    pub fn is_broken(&self, j: usize) -> bool {
        self.broken[j]
    }

    /// Every unbroken joint's rows for the substep from `start` to the free motion `state` (its velocities
    /// in `m`, before any impulse; `h` the substep).
    pub(super) fn rows(&self, start: &Bodies, state: &Bodies, m: &Motion, h: Real) -> Vec<JointRow> {
        let mut rows = Vec::new();
        for (j, joint) in self.joints.iter().enumerate().filter(|(j, _)| !self.broken[*j]) {
            let frames = [joint.frames(start), joint.frames(state)];
            for (s, &slot) in self.slots[j].iter().enumerate() {
                rows.push(self.row(j, s, slot, &frames, m, h));
            }
        }
        rows
    }

    /// The row of slot `s` of joint `j`, its directions at frames `f[0]` and its error at `f[1]`, aimed for
    /// the solve sweeps.
    fn row(&self, j: usize, s: usize, slot: Slot, f: &[JointFrames; 2], m: &Motion, h: Real) -> JointRow {
        let joint = &self.joints[j];
        let measure = measure(joint, slot, &f[0], &f[1]);
        let (body, other) = (joint.body, joint.other);
        let axis = Axis::new(measure.d, measure.arm_body, measure.arm_other, body, other, m);
        let mut row = JointRow {
            joint: j,
            slot: s,
            body,
            other,
            axis,
            rule: measure.rule,
            error: measure.error,
            bias: 0.0,
            gamma: 0.0,
            mass: axis.mass,
            lower: Real::NEG_INFINITY,
            upper: Real::INFINITY,
            impulse: 0.0,
            relax: true,
        };
        let free_speed = m.speed(&axis, body, other);
        match measure.rule {
            Rule::Equality => row.bias = measure.error / h - free_speed,
            Rule::Limit => {
                row.bias = measure.error / h - free_speed;
                row.lower = 0.0;
            }
            Rule::Motor { velocity, max_torque } => {
                row.bias = -velocity;
                (row.lower, row.upper) = (-h * max_torque, h * max_torque);
            }
            Rule::Spring { stiffness, damping } => {
                let stiff = 0.5 * h * stiffness + damping;
                if stiff > 0.0 && axis.mass > 0.0 {
                    // The error at the substep's start, C₀ = C_f − h J v_f.
                    let error_at_start = measure.error - h * free_speed;
                    row.gamma = 1.0 / (h * stiff);
                    row.bias = stiffness * error_at_start / stiff;
                    row.mass = 1.0 / (1.0 / axis.mass + row.gamma);
                } else {
                    row.mass = 0.0;
                }
                row.relax = false;
            }
        }
        row
    }

    /// The rows again at the corrected `state`, for the relax sweeps: the equality rows ask `J v = 0`, the
    /// limits that touch `J v ≥ 0`, the motors what they asked; each keeps its impulse.
    pub(super) fn relax_rows(&self, rows: &mut [JointRow], state: &Bodies, m: &Motion, h: Real) {
        let mut frames = None;
        for row in rows.iter_mut() {
            let joint = &self.joints[row.joint];
            if frames.as_ref().is_none_or(|(j, _)| *j != row.joint) {
                frames = Some((row.joint, [joint.frames(state), joint.frames(state)]));
            }
            let f = &frames.as_ref().expect("set above").1;
            let slot = self.slots[row.joint][row.slot];
            let fresh = self.row(row.joint, row.slot, slot, f, m, h);
            (row.axis, row.error) = (fresh.axis, fresh.error);
            match row.rule {
                Rule::Equality => (row.bias, row.mass) = (0.0, fresh.mass),
                Rule::Limit => {
                    (row.bias, row.mass) = (0.0, fresh.mass);
                    row.relax = row.error <= 0.0;
                }
                Rule::Motor { .. } => row.mass = fresh.mass,
                Rule::Spring { .. } => {}
            }
        }
    }

    /// Breaks each joint whose linear impulse over the substep of `h` exceeds `h F_break`; the joints broken
    /// now are in [`JointSet::newly_broken`].
    pub(super) fn finish(&mut self, rows: &[JointRow], h: Real) {
        self.newly_broken.clear();
        let mut linear = vec![DVec3::ZERO; self.joints.len()];
        for row in rows {
            linear[row.joint] += row.impulse * row.axis.d;
        }
        for (j, joint) in self.joints.iter().enumerate() {
            let limit = joint.spec.break_force.filter(|_| !self.broken[j]);
            if limit.is_some_and(|f| linear[j].length() > h * f) {
                self.broken[j] = true;
                self.newly_broken.push(j);
            }
        }
    }

    /// The largest violation of any unbroken joint's linear constraints at `state` [m]: how far apart its
    /// anchors are (off its line, off its length, beyond its limits); `None` without joints.
    pub fn largest_error(&self, state: &Bodies) -> Option<Real> {
        let mut largest = None;
        for (j, joint) in self.joints.iter().enumerate().filter(|(j, _)| !self.broken[*j]) {
            let f = joint.frames(state);
            let mut error: Real = 0.0;
            for &slot in &self.slots[j] {
                let m = measure(joint, slot, &f, &f);
                if m.d == DVec3::ZERO {
                    continue;
                }
                error = error.max(match m.rule {
                    Rule::Equality => m.error.abs(),
                    Rule::Limit => (-m.error).max(0.0),
                    Rule::Motor { .. } | Rule::Spring { .. } => 0.0,
                });
            }
            largest = Some(largest.map_or(error, |l: Real| l.max(error)));
        }
        largest
    }

    /// Each joint's broken flag, as checkpoint words.
    pub fn checkpoint(&self) -> Vec<Real> {
        let mut words = vec![Real::from_bits(self.joints.len() as u64)];
        words.extend(self.broken.iter().map(|&b| Real::from_bits(u64::from(b))));
        words
    }

    /// Reads what [`JointSet::checkpoint`] wrote; `None` when it does not fit these joints.
    pub fn restore(&mut self, words: &mut dyn Iterator<Item = Real>) -> Option<()> {
        if words.next()?.to_bits() != self.joints.len() as u64 {
            return None;
        }
        let mut broken = self.broken.clone();
        for flag in &mut broken {
            *flag = match words.next()?.to_bits() {
                0 => false,
                1 => true,
                _ => return None,
            };
        }
        self.broken = broken;
        Some(())
    }
}
