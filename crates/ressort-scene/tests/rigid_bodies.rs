//! Scenes of rigid bodies: a pile comes to rest on the ground without sinking into it, a body's mass and
//! inertia are its shape's, a hull of no volume is refused at its field, bakes store poses and are the same
//! bit for bit on 1, 2 and 3 threads and after a resume.

use ressort_core::World;
use ressort_scene::{build_world, load_scene_file, load_scene_str, Overrides, SceneFormat};

mod common;
use common::{assert_resume_is_byte_identical, assert_thread_count_does_not_matter, temp_folder};

fn world_of(text: &str, threads: Option<usize>) -> World {
    let scene = load_scene_str(text, "<rigid test>", SceneFormat::Toml).unwrap_or_else(|e| panic!("{e}\n{text}"));
    build_world(&scene, &Overrides { threads, ..Overrides::default() }).unwrap_or_else(|e| panic!("{e}")).0
}

/// A scene's first lines: 2 s at 60 fps, symplectic Euler with 4 substeps (240 Hz).
macro_rules! header {
    () => {
        "format = 1\n\n[settings]\nduration = 2.0\nfps = 60\nsubsteps = 4\nintegrator = \"symplectic_euler\"\n"
    };
}

/// 27 jittered boxes and a ball dropped on the ground, 2 s at 60 fps.
const PILE: &str = concat!(
    header!(),
    r#"
[[rigid_body]]
name = "crate"
shape = { box = { size = [0.2, 0.2, 0.2] } }
density = 500.0
friction = 0.5
position = [0.0, 0.5, 0.0]
array = { count = [3, 3, 3], spacing = [0.3, 0.3, 0.3], jitter = { position = 0.03, angle_deg = 17, seed = 1 } }

[[rigid_body]]
name = "ball"
shape = { sphere = { radius = 0.15 } }
position = [0.3, 2.0, 0.3]
restitution = 0.5

[[collider]]
name = "ground"
shape = { plane = { normal = [0, 1, 0] } }
"#
);

#[test]
fn a_pile_comes_to_rest_on_the_ground_without_sinking_into_it() {
    let mut world = world_of(PILE, None);
    let mut lowest = f64::INFINITY;
    for _ in 0..180 {
        let report = world.step_frame().expect("frame");
        lowest = lowest.min(report.min_height);
    }
    assert!(lowest > -5e-3, "a box sank {:.2} mm into the ground", -1e3 * lowest);
    // The crates are at rest (the ball may still roll: nothing resists rolling).
    for k in 0..27 {
        let (v, w) = world.body_velocity(&format!("crate[{k}]")).unwrap();
        assert!(v.length() < 0.01 && w.length() < 0.1, "crate[{k}] still moves after 3 s: {v}, {w}");
    }
    assert_eq!(world.objects().len(), 28);
    assert!(world.body_pose("crate[26]").is_some() && world.body_pose("ball").is_some());
}

#[test]
fn a_bodys_mass_and_inertia_are_its_shapes() {
    let world = world_of(
        r#"
format = 1
[[rigid_body]]
name = "slab"
shape = { box = { size = [0.4, 0.2, 0.1] } }
density = 800.0
[[rigid_body]]
name = "rod"
shape = { cylinder = { radius = 0.05, height = 1.0 } }
mass = 3.0
"#,
        None,
    );
    let bodies = world.simulation().system().rigid_bodies().unwrap();
    let slab = &bodies.bodies[0];
    let m = 800.0 * 0.4 * 0.2 * 0.1;
    assert!((slab.mass - m).abs() < 1e-12 * m);
    let mut moments = slab.inertia.to_array();
    moments.sort_by(f64::total_cmp);
    let mut expected = [(0.2f64, 0.1f64), (0.4, 0.1), (0.4, 0.2)].map(|(a, b)| m * (a * a + b * b) / 12.0);
    expected.sort_by(f64::total_cmp);
    for (got, want) in moments.iter().zip(expected) {
        assert!((got - want).abs() < 1e-9 * want, "box moments {moments:?}, m(a² + b²)/12 = {expected:?}");
    }
    let rod = &bodies.bodies[1];
    assert!((rod.mass - 3.0).abs() < 1e-12);
    let across = 3.0 * (3.0 * 0.05 * 0.05 + 1.0) / 12.0; // m (3r² + h²)/12
    assert!(rod.inertia.to_array().iter().filter(|&&i| (i - across).abs() < 1e-9 * across).count() == 2);
}

#[test]
fn a_hull_with_no_volume_is_refused_at_its_field() {
    let dir = temp_folder("rigid", "flat-hull");
    std::fs::write(dir.join("flat.obj"), "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nf 1 2 3\nf 1 3 4\n").unwrap();
    let scene_path = dir.join("scene.toml");
    let text = "format = 1\n[[rigid_body]]\nname = \"card\"\nshape = { convex = { file = \"flat.obj\" } }\n";
    std::fs::write(&scene_path, text).unwrap();
    let scene = load_scene_file(&scene_path).expect("the scene itself is valid");
    let error = build_world(&scene, &Overrides::default()).err().expect("a flat hull is refused");
    let shown = error.to_string();
    assert!(shown.contains("rigid_body[0].shape.convex.file"), "{shown}");
    assert!(shown.contains("no volume"), "{shown}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_rigid_run_is_the_same_bit_for_bit_on_one_two_and_three_threads() {
    assert_thread_count_does_not_matter(PILE, 60);
}

#[test]
fn a_rigid_bake_stores_poses_and_resumes_byte_identical() {
    let dir = temp_folder("rigid", "bake");
    let scene_path = dir.join("pile.toml");
    std::fs::write(&scene_path, PILE.replace("duration = 2.0", "duration = 0.5")).unwrap();
    let (whole, _) = assert_resume_is_byte_identical(&scene_path, &dir, 11);
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(whole.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["format_version"], 3);
    let last = manifest["frames"].as_array().unwrap().last().unwrap().clone();
    let poses = std::fs::read(whole.join(last["poses"].as_str().unwrap())).unwrap();
    assert_eq!(poses.len(), 28 * 7 * 4, "seven float32 a body");
    let ball = manifest["objects"].as_array().unwrap().iter().find(|o| o["name"] == "ball").unwrap().clone();
    assert_eq!(ball["kind"], "rigid_body");
    assert_eq!(ball["rigid_body"]["shape"], "sphere");
    assert!(ball["triangles"]["count"].as_u64().unwrap() > 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_particle_lands_on_a_body_and_only_emitters_are_told_they_pass_through() {
    let text = concat!(
        header!(),
        "[[particles]]\nname = \"p\"\npositions = [[0.0, 1.0, 0.0]]\nmass = 0.01\n",
        "[[rigid_body]]\nname = \"crate\"\nshape = { box = { size = [0.2, 0.2, 0.2] } }\nposition = [0.0, 0.1, 0.0]\n",
        "fixed = true\n",
    );
    let scene = load_scene_str(text, "<rigid test>", SceneFormat::Toml).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    let mut w = world_of(text, None);
    for _ in 0..60 {
        w.step_frame().expect("frame");
    }
    let y = w.state().points.x[0].y;
    assert!((y - 0.2).abs() < 1e-9, "the particle rests at y = {y}, on the crate's top at 0.2");
    let emitter = format!(
        "{text}[[emitter]]\nname = \"sparks\"\nshape = {{ point = [0.0, 1.0, 0.0] }}\nrate = 10.0\n\
         lifetime = {{ mean = 1.0 }}\nmass = 0.001\n"
    );
    let scene = load_scene_str(&emitter, "<rigid test>", SceneFormat::Toml).unwrap();
    let warning = scene.warnings.iter().find(|w| w.path == "rigid_body[0]").expect("a warning");
    assert!(warning.message.contains("emitters pass through rigid bodies"), "{}", warning.message);
}

#[test]
fn a_keyframed_platform_lifts_what_rests_on_it_and_a_paddle_pushes_a_crate_at_its_speed() {
    let mut world = world_of(
        concat!(
            header!(),
            r#"
[[rigid_body]]
name = "platform"
shape = { box = { size = [1.0, 0.1, 1.0] } }
position = [0.0, 0.05, 0.0]
motion = { keyframes = [{ time = 0.0 }, { time = 2.0, position = [0.0, 1.0, 0.0] }] }
[[rigid_body]]
name = "crate"
shape = { box = { size = [0.2, 0.2, 0.2] } }
position = [0.0, 0.2, 0.0]
"#
        ),
        None,
    );
    for _ in 0..60 {
        world.step_frame().expect("frame");
    }
    // At 1 s the platform's top is at 0.1 + 0.5 m, rising at 0.5 m/s; the crate rides on it.
    let (position, _) = world.body_pose("crate").unwrap();
    assert!((position.y - 0.7).abs() < 5e-3, "the crate's centre is at {} m, 0.7 m expected", position.y);
    let (velocity, _) = world.body_velocity("crate").unwrap();
    assert!((velocity.y - 0.5).abs() < 0.02, "the crate rises at {} m/s with the platform's 0.5", velocity.y);

    let mut world = world_of(
        concat!(
            header!(),
            r#"
[[rigid_body]]
name = "paddle"
shape = { box = { size = [0.1, 0.4, 0.6] } }
position = [-0.5, 0.2, 0.0]
motion = { keyframes = [{ time = 0.0 }, { time = 2.0, position = [2.0, 0.0, 0.0] }] }
[[rigid_body]]
name = "crate"
shape = { box = { size = [0.2, 0.2, 0.2] } }
position = [0.0, 0.1, 0.0]
friction = 0.0
[[collider]]
name = "ground"
shape = { plane = { normal = [0, 1, 0] } }
friction = 0.0
"#
        ),
        None,
    );
    for _ in 0..90 {
        world.step_frame().expect("frame");
    }
    // The paddle (1 m/s) reached the crate at 0.35 s and has carried it since: at 1.5 s its face is at
    // −0.5 + 1.5 + 0.05 = 1.05 m and the crate's centre 0.1 m beyond.
    let (position, _) = world.body_pose("crate").unwrap();
    let (velocity, _) = world.body_velocity("crate").unwrap();
    assert!((velocity.x - 1.0).abs() < 0.02, "the crate moves at {} m/s, the paddle at 1", velocity.x);
    assert!((position.x - 1.15).abs() < 5e-3, "the crate is at {} m, 1.15 m expected", position.x);
}

#[test]
fn the_contact_sweeps_of_the_scene_are_the_solvers() {
    let run = |text: &str| {
        let mut world = world_of(text, None);
        for _ in 0..30 {
            world.step_frame().expect("frame");
        }
        world.state().state_hash()
    };
    let defaults = run(PILE);
    let written =
        PILE.replace("[settings]", "[settings.contacts]\niterations = 16\nrelax_iterations = 8\n\n[settings]");
    assert_eq!(run(&written), defaults, "16 and 8 sweeps are the defaults");
    let fewer = PILE.replace("[settings]", "[settings.contacts]\niterations = 2\nrelax_iterations = 1\n\n[settings]");
    assert_ne!(run(&fewer), defaults, "the scene's sweeps reach the solver");
}

#[test]
fn a_bake_resumed_while_a_body_sleeps_wakes_it_as_an_uninterrupted_one() {
    // A crate lies on the ground (asleep after half a second); a second one, dropped from 3 m, lands on it
    // at about 0.77 s and wakes it. The bake is interrupted at frame 40, in between.
    let dir = temp_folder("rigid", "sleep");
    let scene_path = dir.join("sleep.toml");
    let text = concat!(
        header!(),
        "[[rigid_body]]\nname = \"low\"\nshape = { box = { size = [0.2, 0.2, 0.2] } }\nposition = [0.0, 0.1, 0.0]\n",
        "[[rigid_body]]\nname = \"high\"\nshape = { box = { size = [0.2, 0.2, 0.2] } }\nposition = [0.0, 3.0, 0.0]\n",
        "[[collider]]\nname = \"ground\"\nshape = { plane = { normal = [0, 1, 0] } }\n",
    );
    std::fs::write(&scene_path, text.replace("duration = 2.0", "duration = 1.0")).unwrap();
    let (_, reports) = assert_resume_is_byte_identical(&scene_path, &dir, 40);
    assert_eq!(reports[39].bodies_asleep, 1, "the low crate sleeps at frame 40");
    assert_eq!(reports[45].bodies_asleep, 0, "the landing woke it");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// How far each dish of the tablecloth scene moved along the pull, and whether it ended on the table, level,
/// after the scene's run with the cloth's pull reaching 2 m at `pulled_at` s.
fn tablecloth_trick(pulled_at: f64) -> (Vec<f64>, Vec<f64>, bool, World) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/rigid_tablecloth_trick.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let fast = "{ time = 0.7, position = [2.0, -0.05, 0.0] }";
    assert!(text.contains(fast));
    let text = text.replace(fast, &format!("{{ time = {pulled_at}, position = [2.0, -0.05, 0.0] }}"));
    let scene = load_scene_str(&text, "tablecloth", SceneFormat::Toml).unwrap();
    let (mut world, settings) = build_world(&scene, &Overrides::default()).unwrap();
    let dishes = ["plate[0]", "plate[1]", "plate[2]", "bowl"];
    let start: Vec<f64> = dishes.iter().map(|d| world.body_pose(d).unwrap().0.x).collect();
    let lowest =
        |world: &World, d: &str| world.body_surface(d).unwrap().0.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
    for frame in 1..=settings.frame_count {
        world.step_frame().unwrap();
        if frame == 15 {
            // Before the pull (0.25 s): each dish stands on the cloth, the cloth's thickness above its points
            // (y = 0.753), which the dishes press into the table but cannot push through it.
            for d in dishes {
                assert!((lowest(&world, d) - 0.756).abs() < 5e-4, "{d} at {} before the pull", lowest(&world, d));
            }
        }
    }
    let moved = dishes.iter().zip(&start).map(|(d, x)| world.body_pose(d).unwrap().0.x - x).collect();
    let radii = [0.12, 0.12, 0.12, 0.07];
    // Standing: the lowest point on the table top (y = 0.75) and within 0.1 rad of upright (a plate may
    // still rock on its rim, as a coin spun on a table does).
    let standing = dishes.iter().all(|d| {
        let (x, q) = world.body_pose(d).unwrap();
        let lowest = lowest(&world, d);
        let upright = (q * glam::DVec3::Y).angle_between(glam::DVec3::Y) < 0.1;
        upright && (lowest - 0.75).abs() < 2e-3 && x.x.abs() < 0.6
    });
    (moved, start.iter().zip(radii).map(|(x, r)| x + r).collect(), standing, world)
}

#[test]
fn a_tablecloth_pulled_fast_leaves_the_dishes_and_pulled_slowly_carries_them() {
    // Yanked at 5 m/s, the cloth's far edge (x = −0.5) passes a dish's far rim x_r after t = (x_r + 0.5)/5.
    // Until then friction μ g (μ = 0.2, the cloth's and the dishes') drags it to μ g t over ½ μ g t², after
    // which the table's friction (μ_t = √(0.2 · 0.5)) stops it within (μ g t)² / (2 μ_t g): at most 5.4 cm.
    let (moved, rims, standing, world) = tablecloth_trick(0.7);
    assert!(standing, "the dishes did not end standing on the table: moved {moved:?}");
    let (g, mu, mu_table) = (9.81, 0.2, (0.2f64 * 0.5).sqrt());
    for (m, rim) in moved.iter().zip(&rims) {
        let t = (rim + 0.5) / 5.0;
        let bound = 0.5 * mu * g * t * t + (mu * g * t).powi(2) / (2.0 * mu_table * g);
        assert!(m.abs() < bound, "a dish moved {m} m, friction allows {bound} m (all moved {moved:?})");
    }
    let cloth = world.object("tablecloth").unwrap().points.clone();
    let off_table = world.state().points.x[cloth].iter().all(|p| p.x > 0.6 || p.y < 0.74);
    assert!(off_table, "the cloth is still on the table");
    // At 0.5 m/s friction keeps up (the dishes reach the cloth's speed within 0.26 s): they ride with it.
    let (moved, _, _, _) = tablecloth_trick(4.3);
    assert!(moved.iter().all(|m| *m > 0.3), "pulled slowly, the dishes moved only {moved:?}");
}

#[test]
fn a_cloth_held_on_a_free_body_is_dragged_along_and_slows_it_as_momentum_says() {
    // No gravity: a 4 kg crate moving at −1 m/s along x drags a 1 kg cloth held along its −x face's middle
    // line. Nothing outside acts, so the momentum stays −4 kg·m/s, and once the cloth's swing has died down
    // both move at the common speed 4 / (4 + 1) = 0.8 m/s.
    let scene = r#"
format = 1
[settings]
duration = 3.0
gravity = [0.0, 0.0, 0.0]
integrator = "symplectic_euler"
substeps = 16
[[rigid_body]]
name = "crate"
shape = { box = { size = [0.2, 0.2, 0.2] } }
mass = 4.0
velocity = [-1.0, 0.0, 0.0]
[[cloth]]
name = "banner"
mesh = { grid = { size = [0.5, 0.5], resolution = [11, 11], center = [0.35, 0.0, 0.0] } }
areal_density = 4.0
stretch_stiffness = 2000.0
shear_stiffness = 200.0
spring_damping = 0.5
pins = [{ box = { min = [0.099, -0.01, -1.0], max = [0.101, 0.01, 1.0] }, body = "crate" }]
"#;
    let scene = load_scene_str(scene, "<banner>", SceneFormat::Toml).unwrap();
    let (mut world, settings) = build_world(&scene, &Overrides::default()).unwrap();
    let masses = world.simulation().system().mechanical().unwrap().masses().to_vec();
    let cloth = world.object("banner").unwrap().points.clone();
    let momentum = |w: &World| {
        let s = w.state();
        s.bodies.p[0] + cloth.clone().map(|i| masses[i] * s.points.v[i]).sum::<glam::DVec3>()
    };
    let cloth_mass: f64 = masses[cloth.clone()].iter().sum();
    assert!((cloth_mass - 1.0).abs() < 1e-12, "{cloth_mass}");
    let start = momentum(&world);
    for _ in 0..settings.frame_count {
        world.step_frame().unwrap();
        assert!((momentum(&world) - start).length() < 1e-9, "momentum {} from {start}", momentum(&world));
    }
    let v = world.body_velocity("crate").unwrap().0;
    assert!((v.x + 0.8).abs() < 0.02 && v.y.abs() < 0.02, "the crate moves at {v} m/s, momentum says −0.8");
    let mean: glam::DVec3 = cloth.clone().map(|i| world.state().points.v[i]).sum::<glam::DVec3>() / cloth.len() as f64;
    assert!((mean.x + 0.8).abs() < 0.02, "the cloth moves at {mean} m/s");
}

#[test]
fn a_pin_on_a_body_that_is_not_one_is_refused_at_its_field() {
    let scene = |pin: &str, body: &str| {
        format!(
            "format = 1\n{body}\n[[cloth]]\nname = \"flag\"\nmesh = {{ grid = {{ size = [1.0, 1.0], resolution = [4, 4] }} }}\n\
             areal_density = 0.2\nstretch_stiffness = 100.0\nshear_stiffness = 10.0\nbend_stiffness = 1.0\n\
             pins = [{pin}]\n"
        )
    };
    let refused = |text: String| load_scene_str(&text, "flag.toml", SceneFormat::Toml).unwrap_err().to_string();
    let none = refused(scene("{ index = 0, body = \"pole\" }", ""));
    assert!(
        none.contains("cloth[0].pins[0].body: no rigid body named \"pole\"; the scene has no rigid bodies"),
        "{none}"
    );
    let pole = "[[rigid_body]]\nname = \"pole\"\nshape = { capsule = { radius = 0.02, height = 2.0 } }\nfixed = true";
    let wrong = refused(scene("{ index = 0, body = \"flag\" }", pole));
    assert!(wrong.contains("cloth[0].pins[0].body: \"flag\" is a cloth; pins are held on rigid bodies"), "{wrong}");
    let both = refused(scene("{ index = 0, body = \"pole\", motion = { keyframes = [] } }", pole));
    assert!(both.contains("a pin moves along its keyframes or with a body, not both"), "{both}");
}
