//! Scenes of joints: Newton's cradle passes the first ball's speed to the last, the door swings to its stop
//! and its closer brings it back, a rope breaks at the angle where its tension passes its break force, and
//! bakes with joints are the same bit for bit on 1, 2 and 3 threads and after a resume past a break.

use ressort_core::World;
use ressort_scene::{build_world, load_scene_file, load_scene_str, Overrides, SceneFormat};

mod common;
use common::{assert_resume_is_byte_identical, assert_thread_count_does_not_matter, repo_scenes, temp_folder};

const G: f64 = 9.81;

fn repo_scene(name: &str) -> World {
    let path = repo_scenes().join(name);
    let scene = load_scene_file(&path).unwrap_or_else(|e| panic!("{e}"));
    build_world(&scene, &Overrides::default()).unwrap_or_else(|e| panic!("{e}")).0
}

fn world_of(text: &str, threads: Option<usize>) -> World {
    let scene = load_scene_str(text, "<joint test>", SceneFormat::Toml).unwrap_or_else(|e| panic!("{e}\n{text}"));
    build_world(&scene, &Overrides { threads, ..Overrides::default() }).unwrap_or_else(|e| panic!("{e}")).0
}

#[test]
fn newtons_cradle_passes_the_first_balls_speed_to_the_last() {
    let mut w = repo_scene("rigid_newtons_cradle.toml");
    let names = ["ball0", "ball[0]", "ball[1]", "ball[2]", "ball[3]"];
    let speed = |w: &World, k: usize| w.body_velocity(names[k]).expect("ball").0.x;
    // The first ball arrives at √(2 g L (1 − cos 30°)) from its 30° on a 0.5 m string.
    let arrival = (2.0 * G * 0.5 * (1.0 - 30f64.to_radians().cos())).sqrt();
    let (mut first, mut last, mut middle): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for f in 0..45 {
        w.step_frame().expect("frame");
        first = first.max(speed(&w, 0));
        last = last.max(speed(&w, 4));
        if f > 25 {
            middle = (1..4).map(|k| speed(&w, k).abs()).fold(middle, f64::max);
        }
    }
    assert!(
        (first - arrival).abs() < 0.01 * arrival,
        "the first ball arrived at {first:.4} m/s, expected {arrival:.4}"
    );
    assert!(last > 0.98 * first, "the last ball left at {last:.4} m/s, the first arrived at {first:.4}");
    assert!(
        last <= first * (1.0 + 1e-6),
        "the last ball left faster ({last:.4} m/s) than the first arrived ({first:.4})"
    );
    assert!(middle < 0.02, "the middle balls moved at up to {middle:.4} m/s");
}

#[test]
fn the_door_swings_to_its_stop_and_its_closer_brings_it_back() {
    let mut w = repo_scene("rigid_door_hinge.toml");
    let angle = |w: &World| {
        let (_, q) = w.body_pose("door").expect("door");
        let x = q * glam::DVec3::X;
        (-x.z).atan2(x.x)
    };
    let mut widest: f64 = 0.0;
    for _ in 0..480 {
        w.step_frame().expect("frame");
        widest = widest.max(angle(&w));
    }
    assert!((widest - std::f64::consts::FRAC_PI_2).abs() < 0.01, "opened to {widest:.4} rad, the stop is at π/2");
    let closed = angle(&w);
    assert!(closed.abs() < 0.01, "closed at {closed:.4} rad, the frame is at 0");
    let spin = w.body_velocity("door").expect("door").1;
    assert!(spin.length() < 1e-3, "the closed door still turns at {spin}");
}

/// A 1 m rope holding a ball, let go horizontal; the rope breaks above `break_force`.
fn rope(break_force: f64, frames: usize) -> String {
    format!(
        r#"format = 1

[settings]
duration = {duration}
fps = 60
substeps = 8
integrator = "symplectic_euler"

[[rigid_body]]
name = "ball"
shape = {{ sphere = {{ radius = 0.05 }} }}
density = 1000.0
position = [1.0, 2.0, 0.0]

[[joint]]
name = "rope"
kind = "distance"
bodies = ["world", "ball"]
anchors = [[0.0, 2.0, 0.0], [1.0, 2.0, 0.0]]
break_force = {break_force}
"#,
        duration = frames as f64 / 60.0
    )
}

#[test]
fn a_rope_breaks_where_its_tension_passes_its_break_force() {
    // Let go from horizontal, the tension at angle θ from the vertical is 3 m g cos θ: a rope that takes 2 m g
    // breaks at cos θ = 2/3, 48.2°.
    let mass = 1000.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.05f64.powi(3);
    let mut w = world_of(&rope(2.0 * mass * G, 60), None);
    let mut broke_at = None;
    for _ in 0..60 {
        let report = w.step_frame().expect("frame");
        if !report.broken_joints.is_empty() {
            assert_eq!(report.broken_joints, vec!["rope".to_string()]);
            let (x, _) = w.body_pose("ball").expect("ball");
            // Where the ball is at the frame's end, less the swing of the rest of the frame after the break.
            broke_at = Some((x.x).atan2(2.0 - x.y).to_degrees());
            break;
        }
    }
    let angle = broke_at.expect("the rope never broke");
    let expected = (2.0f64 / 3.0).acos().to_degrees();
    // The ball swings about 3.5° a frame there: the break is within the frame that reports it.
    assert!(angle < expected + 1e-6 && angle > expected - 4.0, "broke at {angle:.2}°, expected {expected:.2}°");
    assert_eq!(w.joint_broken("rope"), Some(true));
    // Broken, the ball flies free: the rope no longer holds it at 1 m.
    for _ in 0..20 {
        w.step_frame().expect("frame");
    }
    let (x, _) = w.body_pose("ball").expect("ball");
    assert!((x - glam::DVec3::new(0.0, 2.0, 0.0)).length() > 1.05, "the broken rope still holds the ball");
}

#[test]
fn a_chain_runs_the_same_bit_for_bit_on_one_two_and_three_threads() {
    let text = std::fs::read_to_string(repo_scenes().join("rigid_pendulum_chain.toml")).unwrap();
    assert_thread_count_does_not_matter(&text, 60);
}

#[test]
fn a_bake_resumed_after_a_joint_broke_is_byte_identical() {
    let dir = temp_folder("joints", "resume");
    let scene_path = dir.join("rope.toml");
    let mass = 1000.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.05f64.powi(3);
    std::fs::write(&scene_path, rope(2.0 * mass * G, 40)).unwrap();
    // The rope breaks near frame 20: resume after it.
    let (_, reports) = assert_resume_is_byte_identical(&scene_path, &dir, 30);
    assert!(reports[..30].iter().any(|r| !r.broken_joints.is_empty()), "the rope broke before the interruption");
    std::fs::remove_dir_all(&dir).unwrap();
}
