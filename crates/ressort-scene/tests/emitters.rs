//! `[[emitter]]` from scene files: OBJ surfaces (and their errors), forces limited to emitters, the
//! particle system a scene builds.

use std::fs;

use ressort_scene::{build_world, load_scene_file, Overrides};

fn scene_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("ressort-emitters-{name}-{}", std::process::id()));
    fs::create_dir_all(&dir).unwrap();
    dir
}

const MESH_SCENE: &str = r#"format = 1
[settings]
duration = 0.1
gravity = [0.0, 0.0, 0.0]

[[emitter]]
name = "skin"
shape = { mesh = { file = "plate.obj", scale = 2.0, translate = [0.0, 1.0, 0.0] } }
burst = 2000
lifetime = { mean = 10.0 }
"#;

#[test]
fn an_obj_surface_emits_on_its_scaled_and_moved_triangles_by_area() {
    let dir = scene_dir("mesh");
    // Two triangles of a unit square in the xz plane (area 1 each after scale 2: 4 in all, 2 each), and a
    // thin sliver far away with a tiny area.
    let obj = "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nv 5 0 5\nv 5.001 0 5\nv 5 0 5.001\nf 1 2 3 4\nf 5 6 7\n";
    fs::write(dir.join("plate.obj"), obj).unwrap();
    fs::write(dir.join("scene.toml"), MESH_SCENE).unwrap();
    let scene = load_scene_file(&dir.join("scene.toml")).unwrap();
    let (mut world, _) = build_world(&scene, &Overrides::default()).unwrap();
    world.step_frame().unwrap();
    let p = world.particle_system("skin").unwrap();
    assert_eq!(p.len(), 2000);
    let on_square = p
        .state()
        .points
        .x
        .iter()
        .filter(|x| (x.y - 1.0).abs() < 1e-12 && (0.0..=2.0).contains(&x.x) && (0.0..=2.0).contains(&x.z))
        .count();
    // The sliver holds 1e-6 of the area of the square: every particle is on the square.
    assert_eq!(on_square, 2000);
    let left = p.state().points.x.iter().filter(|x| x.x < 1.0).count() as f64;
    assert!((left - 1000.0).abs() < 4.0 * 500.0_f64.sqrt(), "{left}");
}

#[test]
fn bad_meshes_are_reported_with_the_field_file_and_line() {
    let dir = scene_dir("bad");
    fs::write(dir.join("scene.toml"), MESH_SCENE).unwrap();
    let scene = load_scene_file(&dir.join("scene.toml")).unwrap();
    let error = build_world(&scene, &Overrides::default()).err().expect("no mesh file").to_string();
    assert!(error.contains("emitter[0].shape.mesh.file") && error.contains("plate.obj"), "{error}");
    fs::write(dir.join("plate.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 9\n").unwrap();
    let error = build_world(&scene, &Overrides::default()).err().expect("bad index").to_string();
    assert!(error.contains("plate.obj:3:") && error.contains("out of range"), "{error}");
    fs::write(dir.join("plate.obj"), "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n").unwrap();
    let error = build_world(&scene, &Overrides::default()).err().expect("no area").to_string();
    assert!(error.contains("non-zero area"), "{error}");
}
