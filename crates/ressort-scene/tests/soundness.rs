//! Runs that go wrong stop before a wrong frame is reported: a scheme beyond its stable step is caught at
//! the frame where its energy runs away (and warned about before it starts), values that run away without
//! any energy to show it (particles in a stiff drag) are caught by their size, and particles that hit a
//! collider with friction are never left inside it.

use ressort_core::{StepError, World};
use ressort_scene::{build_world, load_scene_file, load_scene_str, Overrides, SceneFormat};

mod common;
use common::repo_scenes as scenes;

fn world_of(text: &str) -> World {
    let scene = load_scene_str(text, "<soundness test>", SceneFormat::Toml).unwrap_or_else(|e| panic!("{e}\n{text}"));
    build_world(&scene, &Overrides::default()).unwrap_or_else(|e| panic!("{e}")).0
}

/// `scenes/hanging_chain.toml` under RK4 at the scene's step (1/60 s, beyond RK4's 1.4e-2 s for this chain).
/// Before, frames 3 to 7 were reported and written with energies from 2.1e3 J to 2.5e19 J and points at
/// −8.7e7 m, the run failing only at the 8th step's energy check. Now a warning comes before the first step,
/// every frame reported stays within the runaway limit of its start, and the run stops at the first frame
/// past it, its state put back on the last one verified.
#[test]
fn an_rk4_chain_beyond_its_stable_step_stops_at_the_first_frame_that_runs_away() {
    let scene = load_scene_file(&scenes().join("hanging_chain.toml")).unwrap();
    let overrides = Overrides { integrator: Some("rk4".into()), ..Overrides::default() };
    let (mut world, _) = build_world(&scene, &overrides).unwrap();
    let warning = world.stability_warning().filter(|w| w.contains("stability: rk4 is stable for dt < "));
    assert!(warning.is_some_and(|w| w.contains("substeps")), "a warning before the run: {warning:?}");
    let e0 = world.simulation().energy().unwrap().total();
    // The chain's scale: the weight of its 19 free masses (0.01 kg) over 1 m, KE₀ = 0; ten times that, and
    // 100 J/kg for its 0.2 kg.
    let allowed = 10.0 * 19.0 * 0.01 * 9.81 + 100.0 * 0.2;
    let mut reported = 0;
    let failure = loop {
        match world.step_frame() {
            Ok(report) => {
                reported += 1;
                let e = report.energy.unwrap().total();
                assert!(e <= e0 + allowed, "frame {} reported with {e} J (started at {e0} J)", report.frame);
                assert!(report.min_height > -3.0, "frame {}: a point at {} m", report.frame, report.min_height);
            }
            Err(e) => break e,
        }
        assert!(reported < 120, "rk4 at 1/60 s must not run this chain for 2 s");
    };
    assert!(matches!(*failure.error, StepError::Unstable { .. }), "{failure}");
    assert_eq!(failure.frame, reported + 1);
    assert!(reported < 30, "caught within half a second: {reported} frames reported");
    assert!(failure.to_string().contains("substeps"), "the error says what step would work: {failure}");
    let left = world.simulation().energy().unwrap().total();
    assert!(left <= e0 + allowed, "the state is put back on a verified one: {left} J");
    // The same scene at its own settings (implicit Euler) has no warning.
    let (world, _) = build_world(&scene, &Overrides::default()).unwrap();
    assert!(world.stability_warning().is_none(), "{:?}", world.stability_warning());
}

/// `scenes/smoke.toml` with a wind drag of 10⁹ 1/s under RK4 at 1/30 s: RK4 amplifies the drag's decay by
/// about (hc)⁴/24 ≈ 10²⁸ a step. A particle system has no energy limit (every birth adds energy), and the
/// positions stayed finite in f64 (4.7e19 m at frame 1) while the float32 frames read inf; the run reported
/// "complete". Now the first step past ±10⁹ stops it.
#[test]
fn particles_in_a_stiff_drag_under_rk4_stop_when_they_run_away() {
    let text = std::fs::read_to_string(scenes().join("smoke.toml"))
        .unwrap()
        .replace("coefficient = 1.5", "coefficient = 999999999");
    let scene = load_scene_str(&text, "smoke.toml", SceneFormat::Toml).unwrap();
    let (mut world, _) = build_world(&scene, &Overrides::default()).unwrap();
    let failure = (0..90).find_map(|_| world.step_frame().err()).expect("the run must stop");
    assert_eq!(failure.frame, 1, "{failure}");
    assert!(matches!(*failure.error, StepError::Runaway { .. } | StepError::NonFinite { .. }), "{failure}");
    assert_eq!(failure.object.as_deref(), Some("smoke"));
    let p = world.particle_system("smoke").unwrap();
    assert!(p.state().points.x.iter().all(|x| x.abs().max_element() <= 1e9), "no runaway value is left");
}

/// One particle dropped at an angle onto a sphere of radius 0.4 with friction 0, 0.5 and 1, and a fountain
/// of particles under a sphere (it emits with friction 1): at the end of every frame every particle is
/// outside the sphere. Before, the slide friction takes back moved a particle along the tangent plane of the
/// normal it left along, which cuts back into a sphere: −0.033 m at frame 2 with friction 1.
#[test]
fn particles_that_hit_a_sphere_with_friction_stay_outside_it() {
    for friction in [0.0, 0.5, 1.0] {
        let mut world = world_of(&format!(
            r#"format = 1
[settings]
duration = 1.0
integrator = "symplectic_euler"
[[particles]]
name = "p"
positions = [[0.15, 0.8, 0.05], [-0.3, 0.6, 0.2], [0.05, 0.45, -0.1]]
velocities = [[-0.5, -1.0, 0.0], [1.0, 0.0, -0.5], [0.0, -3.0, 0.0]]
mass = 0.1
[[collider]]
name = "ball"
shape = {{ sphere = {{ center = [0.0, 0.0, 0.0], radius = 0.4 }} }}
friction = {friction}
restitution = 0.2
"#
        ));
        for frame in 1..=60 {
            world.step_frame().unwrap();
            for (i, x) in world.state().points.x.iter().enumerate() {
                let phi = x.length() - 0.4;
                assert!(phi > -1e-9, "friction {friction}, frame {frame}: particle {i} at φ = {phi:e}");
            }
        }
    }
    let mut world = world_of(
        r#"format = 1
[settings]
duration = 1.0
integrator = "symplectic_euler"
seed = 5
[[emitter]]
name = "fountain"
shape = { point = [0.0, 0.0, 0.0] }
rate = 3000.0
lifetime = { mean = 2.0 }
velocity = { direction = [0.0, 1.0, 0.0], speed = 4.0, cone_deg = 25.0 }
friction = 1.0
restitution = 0.1
[[collider]]
name = "ball"
shape = { sphere = { center = [0.0, 0.9, 0.0], radius = 0.4 } }
"#,
    );
    let mut hits = 0;
    for frame in 1..=60 {
        world.step_frame().unwrap();
        let p = world.particle_system("fountain").unwrap();
        for x in &p.state().points.x {
            let phi = (*x - glam::DVec3::new(0.0, 0.9, 0.0)).length() - 0.4;
            assert!(phi > -1e-9, "frame {frame}: a particle at φ = {phi:e}");
            hits += usize::from(phi < 1e-3);
        }
    }
    assert!(hits > 100, "the fountain reaches the sphere: {hits} particle-frames on it");
}

/// The issue's tablecloth: 48 × 48 vertices dropped onto a box at 30 fps, every setting at its default
/// (implicit Euler, one step a frame). Before, springs reached 4.93× their rest length at frame 10 (1132 of
/// them over 1.5×); the default strain limit (1.1×) holds them, the collision projection after it adding a
/// little where the cloth meets the table's edges: under the issue's 1.2×.
#[test]
fn a_default_tablecloth_dropped_on_a_box_stays_under_its_strain_limit() {
    let mut world = world_of(
        r#"format = 1
[settings]
duration = 0.8
fps = 30
[[cloth]]
name = "tablecloth"
mesh = { grid = { size = [1.6, 1.6], resolution = [48, 48], center = [0.0, 1.2, 0.0] } }
areal_density = 0.3
stretch_stiffness = 800.0
shear_stiffness = 100.0
bend_stiffness = 5.0
thickness = 0.005
[[collider]]
name = "table"
shape = { box = { center = [0.0, 0.5, 0.0], size = [0.8, 1.0, 0.8] } }
[[collider]]
name = "floor"
shape = { plane = { normal = [0.0, 1.0, 0.0] } }
"#,
    );
    let mut largest: f64 = 0.0;
    for frame in 1..=24 {
        let report = world.step_frame().unwrap_or_else(|e| panic!("frame {frame}: {e}"));
        largest = largest.max(report.max_stretch.unwrap());
    }
    assert!(largest <= 1.2, "largest stretch {largest}");
    let draped = world.state().points.x.iter().filter(|x| x.y < 0.9).count();
    assert!(draped > 400, "the cloth falls over the table's edges: {draped} vertices below its top");
}

/// A frame's energy counts particle systems too (it read zero for a scene of emitters): their kinetic
/// energy `Σ ½ m v²` and the potential of their fields, here gravity's `Σ m g y`.
#[test]
fn particle_systems_report_their_kinetic_and_potential_energy() {
    let mut world = world_of(
        r#"format = 1
[settings]
duration = 1.0
integrator = "symplectic_euler"
[[emitter]]
name = "spray"
shape = { point = [0.0, 1.0, 0.0] }
rate = 500.0
mass = 0.002
lifetime = { mean = 5.0 }
velocity = { direction = [1.0, 1.0, 0.0], speed = 3.0, cone_deg = 20.0 }
"#,
    );
    let mut report = None;
    for _ in 0..20 {
        report = Some(world.step_frame().unwrap());
    }
    let energy = report.unwrap().energy.expect("a scene of emitters has an energy");
    let p = world.particle_system("spray").unwrap();
    assert!(p.len() > 100);
    let kinetic: f64 = p.state().points.v.iter().map(|v| 0.5 * 0.002 * v.length_squared()).sum();
    let potential: f64 = p.state().points.x.iter().map(|x| 0.002 * 9.81 * x.y).sum();
    assert!(kinetic > 0.0 && (energy.kinetic - kinetic).abs() <= 1e-12 * kinetic, "{energy:?} vs {kinetic}");
    assert!((energy.potential - potential).abs() <= 1e-12 * potential.abs().max(1e-9), "{energy:?} vs {potential}");
}
