//! The integrator a scene with soft bodies gets when it names none.
//!
//! Implicit Euler is stable at any step, but on an elastic solid it damps like Rayleigh stiffness damping
//! with β ≈ Δt: on `x'' = −ω² x` one step multiplies the amplitude by `1/√(1 + ω²Δt²)`, a decay rate
//! `ω²Δt/2`, which is that of a mode damped by `β = Δt` (`ζω = βω²/2`). An undamped beam swinging at 1 Hz
//! loses half its amplitude in 2 s at one step a frame. Symplectic Euler adds no damping (its energy error
//! stays bounded), but only below the stability advisor's step.
//!
//! One full Newton step of a soft body costs as much as 70 (the jelly drop) to 165 (the fem-beam
//! benchmark) symplectic Euler steps. So where symplectic Euler needs at most [`NEWTON_STEP_COST`] steps
//! for each step implicit Euler would take, it is chosen: no slower, and true to the material. Elsewhere (a
//! stiff or strongly damped solid, whose stable step is tiny) implicit Euler stays, with a note when it
//! damps a body more than the body's own damping does.

use ressort_core::{IntegratorKind, StabilityAdvice, State};

use super::settings::{Overrides, RunSettings};
use crate::parse::ValidScene;

/// Symplectic Euler steps that cost as much as one Newton step of implicit Euler on a soft body (the
/// smaller measured figure, rounded down: the choice never makes a run slower).
const NEWTON_STEP_COST: usize = 64;

/// The share of the advisor's largest stable step that symplectic Euler takes (as in its advice).
const STABLE_STEP_SHARE: f64 = 0.9;

/// Chooses the integrator of `settings` for a scene with soft bodies that names none (neither in the file
/// nor by an override), and says what was chosen and why. Other scenes keep their settings.
pub(super) fn choose(
    scene: &ValidScene,
    overrides: &Overrides,
    settings: &mut RunSettings,
    system: &dyn ressort_core::Mechanical,
    state: &State,
) -> Option<String> {
    let desc = &scene.desc;
    if desc.soft_body.is_empty() || desc.settings.integrator.is_some() || overrides.integrator.is_some() {
        return None;
    }
    let stable = StabilityAdvice::of(system, state).max_stable_dt(IntegratorKind::SymplecticEuler)?;
    let frame = 1.0 / settings.fps;
    let needed = (frame / (STABLE_STEP_SHARE * stable)).ceil();
    let implicit_steps = settings.substeps;
    let file = &scene.file;
    if needed <= (NEWTON_STEP_COST * implicit_steps) as f64 {
        settings.integrator = IntegratorKind::SymplecticEuler.name().into();
        settings.substeps = implicit_steps.max(needed as usize);
        settings.dt = frame / settings.substeps as f64;
        return Some(format!(
            "{file}: settings.integrator: not set, so symplectic_euler at {} substeps a frame (dt = {:.3e} s, within \
             its stable step {stable:.3e} s): no slower here than implicit_euler's Newton solve at {implicit_steps}, \
             and without its numerical damping",
            settings.substeps, settings.dt
        ));
    }
    let (i, body) = desc
        .soft_body
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.damping.total_cmp(&b.1.damping))
        .expect("the scene has soft bodies");
    (body.damping < settings.dt).then(|| {
        format!(
            "{file}: settings.integrator: not set, so implicit_euler at dt = {:.3e} s, which damps vibration about as \
             much as a damping of {:.3e} s would, more than soft_body[{i}] \"{}\"'s own {}; for undamped motion, set \
             integrator = \"symplectic_euler\" and substeps = {needed} ({:.0}× the steps, each far cheaper)",
            settings.dt,
            settings.dt,
            body.name,
            body.damping,
            needed / implicit_steps as f64
        )
    })
}
