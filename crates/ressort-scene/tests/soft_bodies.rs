//! Scenes of soft bodies: every tet mesh format reads the same mesh back, malformed files and meshes are
//! refused naming the file, line or element, placement and the rigid initial motion are as written, surfaces
//! are filled and carried, bakes hold the tets and the per-tet fields, and runs are the same bit for bit on
//! 1, 2 and 3 threads; a scene that names no integrator gets one that keeps an undamped body's energy.

use std::path::PathBuf;

use glam::DVec3;
use ressort_core::World;
use ressort_scene::bake::Baker;
use ressort_scene::tet_mesh::read_tet_mesh;
use ressort_scene::{build_world, load_scene_file, load_scene_str, Overrides, SceneFormat};

mod common;
use common::assert_thread_count_does_not_matter;

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ressort-soft-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn world_of(text: &str, threads: Option<usize>) -> World {
    let scene = load_scene_str(text, "<soft test>", SceneFormat::Toml).unwrap_or_else(|e| panic!("{e}\n{text}"));
    build_world(&scene, &Overrides { threads, ..Overrides::default() }).unwrap_or_else(|e| panic!("{e}")).0
}

/// A unit cube's corners and its five tets (the central one and four corners), every tet positive.
const CORNERS: [[f64; 3]; 8] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [1.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [1.0, 0.0, 1.0],
    [0.0, 1.0, 1.0],
    [1.0, 1.0, 1.0],
];
const TETS: [[usize; 4]; 5] = [[1, 2, 4, 7], [0, 1, 2, 4], [3, 1, 7, 2], [5, 1, 4, 7], [6, 2, 7, 4]];

fn points(base: usize) -> String {
    CORNERS.iter().enumerate().map(|(k, p)| format!("{} {} {} {}\n", k + base, p[0], p[1], p[2])).collect()
}

fn tet_lines(base: usize, first_number: usize) -> String {
    TETS.iter()
        .enumerate()
        .map(|(k, t)| format!("{} {} {} {} {}\n", k + first_number, t[0] + base, t[1] + base, t[2] + base, t[3] + base))
        .collect()
}

/// The cube in every format this build reads, by file name.
fn cube_files() -> Vec<(&'static str, String)> {
    let gmsh2 = format!(
        "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n3 1 \"cube\"\n$EndPhysicalNames\n$Nodes\n8\n{}$EndNodes\n\
         $Elements\n6\n1 2 2 0 1 1 2 3\n{}$EndElements\n",
        points(1),
        TETS.iter()
            .enumerate()
            .map(|(k, t)| format!("{} 4 2 1 1 {} {} {} {}\n", k + 2, t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1))
            .collect::<String>()
    );
    let coordinates: String = CORNERS.iter().map(|p| format!("{} {} {}\n", p[0], p[1], p[2])).collect();
    let tags: String = (1..=8).map(|k| format!("{k}\n")).collect();
    let gmsh4 = format!(
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 0 1\n1 0 0 0 1 1 1 0 0\n$EndEntities\n\
         $Nodes\n1 8 1 8\n3 1 0 8\n{tags}{coordinates}$EndNodes\n$Elements\n1 5 1 5\n3 1 4 5\n{}$EndElements\n",
        tet_lines(1, 1)
    );
    let medit = format!(
        "MeshVersionFormatted 1\nDimension 3\nVertices\n8\n{}Triangles\n1\n1 2 3 0\nTetrahedra\n5\n{}End\n",
        CORNERS.iter().map(|p| format!("{} {} {} 0\n", p[0], p[1], p[2])).collect::<String>(),
        TETS.iter().map(|t| format!("{} {} {} {} 1\n", t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1)).collect::<String>()
    );
    let cells: String = TETS.iter().map(|t| format!("4 {} {} {} {}\n", t[0], t[1], t[2], t[3])).collect();
    let vtk42 = format!(
        "# vtk DataFile Version 4.2\ncube\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 double\n{coordinates}\
         CELLS 6 27\n1 0\n{cells}CELL_TYPES 6\n1\n10\n10\n10\n10\n10\nPOINT_DATA 8\n"
    );
    let connectivity: String = TETS.iter().flatten().map(|v| format!("{v} ")).collect();
    let vtk51 = format!(
        "# vtk DataFile Version 5.1\ncube\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 double\n{coordinates}\
         CELLS 6 20\nOFFSETS vtktypeint64\n0 4 8 12 16 20\nCONNECTIVITY vtktypeint64\n{connectivity}\n\
         CELL_TYPES 5\n10\n10\n10\n10\n10\n"
    );
    let vtu = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\">\n<UnstructuredGrid>\n\
         <Piece NumberOfPoints=\"8\" NumberOfCells=\"5\">\n<Points>\n<DataArray type=\"Float64\" \
         NumberOfComponents=\"3\" format=\"ascii\">\n{coordinates}</DataArray>\n</Points>\n<Cells>\n\
         <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">{connectivity}</DataArray>\n\
         <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">4 8 12 16 20</DataArray>\n\
         <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">10 10 10 10 10</DataArray>\n</Cells>\n\
         </Piece>\n</UnstructuredGrid>\n</VTKFile>\n"
    );
    vec![
        ("cube.msh", gmsh2),
        ("cube41.msh", gmsh4),
        ("cube.mesh", medit),
        ("cube.vtk", vtk42),
        ("cube51.vtk", vtk51),
        ("cube.vtu", vtu),
    ]
}

#[test]
fn every_tet_mesh_format_reads_the_same_cube() {
    let dir = folder("formats");
    let mut files = cube_files();
    // TetGen: numbered from 0 here, with attributes and boundary markers to skip.
    std::fs::write(dir.join("cube.node"), format!("# the cube\n8 3 1 1\n{}", points(0).replace('\n', " 0.5 1\n")))
        .unwrap();
    std::fs::write(dir.join("cube.ele"), format!("5 4 1\n{}", tet_lines(0, 0).replace('\n', " 7\n"))).unwrap();
    files.push(("cube.ele", String::new()));
    for (name, text) in files {
        let path = dir.join(name);
        if !text.is_empty() {
            std::fs::write(&path, text).unwrap();
        }
        let mesh = read_tet_mesh(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(mesh.vertices, CORNERS.to_vec(), "{name}");
        assert_eq!(mesh.tets, TETS.to_vec(), "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn malformed_mesh_files_name_the_file_and_line() {
    let dir = folder("malformed");
    let cases = [
        ("binary.msh", "$MeshFormat\n2.2 1 8\n$EndMeshFormat\n", ":2: a binary .msh file"),
        ("old.msh", "$MeshFormat\n4.0 0 8\n$EndMeshFormat\n", ":2: MSH version 4.0 is not read"),
        (
            "missing.msh",
            "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 0 0\n$EndNodes\n$Elements\n1\n1 4 0 1 2 3 4\n$EndElements\n",
            ":10: tet 0 refers to vertex 2, which the file does not define",
        ),
        (
            "quadratic.msh",
            "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n0\n$EndNodes\n$Elements\n1\n1 11 0 1 2 3 4 5 6 7 8 9 10\n",
            ":9: second-order (10-node) tets are not read",
        ),
        ("bad.mesh", "MeshVersionFormatted 1\nDimension 3\nVertices\n1\n0 0 zero 0\n", ":5: a vertex coordinate: \"zero\""),
        ("cut.mesh", "MeshVersionFormatted 1\nDimension 3\nVertices\n2\n0 0 0 0\n", "the file ends where"),
        ("binary.vtk", "# vtk DataFile Version 3.0\ncube\nBINARY\n", ":3: BINARY .vtk files are not read"),
        ("grid.vtu", "<VTKFile type=\"ImageData\">", "only UnstructuredGrid holds tets"),
        ("shape.stl", "solid", "unknown tet mesh extension \".stl\""),
    ];
    for (name, text, expected) in cases {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let error = read_tet_mesh(&path).err().unwrap_or_else(|| panic!("{name} was read")).to_string();
        assert!(error.contains(name) && error.contains(expected), "{name}: {error}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn mesh_problems_are_refused_at_the_soft_body_naming_the_element() {
    let dir = folder("mesh-problems");
    // Tet 1 turned inside out (its last two vertices swapped), the others not.
    let mut tets = TETS;
    tets[1].swap(2, 3);
    let medit = |tets: &[[usize; 4]]| {
        format!(
            "MeshVersionFormatted 1\nDimension 3\nVertices\n8\n{}Tetrahedra\n{}\n{}End\n",
            CORNERS.iter().map(|p| format!("{} {} {} 0\n", p[0], p[1], p[2])).collect::<String>(),
            tets.len(),
            tets.iter().map(|t| format!("{} {} {} {} 1\n", t[0] + 1, t[1] + 1, t[2] + 1, t[3] + 1)).collect::<String>()
        )
    };
    std::fs::write(dir.join("mixed.mesh"), medit(&tets)).unwrap();
    let all_inverted: Vec<[usize; 4]> = TETS.iter().map(|t| [t[0], t[1], t[3], t[2]]).collect();
    std::fs::write(dir.join("inverted.mesh"), medit(&all_inverted)).unwrap();
    let scene = |file: &str, fixed: &str| {
        let path = dir.join(format!("{file}.toml"));
        let text = format!(
            "format = 1\n[[soft_body]]\nname = \"cube\"\nmesh = {{ file = \"{file}.mesh\" }}\nyoungs_modulus = 1e5\n{fixed}"
        );
        std::fs::write(&path, text).unwrap();
        build_world(&load_scene_file(&path).expect("valid"), &Overrides::default())
    };
    let error = scene("mixed", "").err().expect("a mixed orientation is refused").to_string();
    assert!(error.contains("soft_body[0].mesh: mixed.mesh: tet 1 is inverted"), "{error}");
    let (world, _) = scene("inverted", "").expect("a mesh inside out throughout is turned around");
    assert!(world.notes().iter().any(|n| n.contains("all were turned around")), "{:?}", world.notes());
    let error = scene("inverted", "fixed = { box = { min = [5, 5, 5], max = [6, 6, 6] } }").err().unwrap().to_string();
    assert!(error.contains("soft_body[0].fixed[0].box: the box min = [5.0, 5.0, 5.0]"), "{error}");
    assert!(error.contains("holds no vertex of the mesh"), "{error}");
    let error = scene("inverted", "fixed = [0, 12]").err().unwrap().to_string();
    assert!(error.contains("soft_body[0].fixed[1]: vertex 12 is out of range; valid: 0 to 7"), "{error}");
    std::fs::remove_dir_all(&dir).unwrap();
}

const JELLY: &str = r#"
format = 1
[settings]
duration = 1.0
fps = 60

[[soft_body]]
name = "jelly"
mesh = { box = { size = [0.2, 0.2, 0.2], cells = [6, 6, 6], center = [0.0, 0.0, 0.0] } }
position = [0.0, 0.6, 0.0]
rotate_deg = [0.0, 45.0, 0.0]
velocity = [1.0, 0.0, 0.0]
angular_velocity = [0.0, 2.0, 0.0]
youngs_modulus = 2.0e4
poisson_ratio = 0.45
damping = 0.01

[[collider]]
name = "ground"
shape = { plane = { normal = [0, 1, 0] } }
"#;

#[test]
fn placement_and_the_rigid_initial_motion_are_as_written() {
    let world = world_of(JELLY, None);
    let object = world.object("jelly").unwrap();
    let state = world.state();
    let x = &state.points.x[object.points.clone()];
    let v = &state.points.v[object.points.clone()];
    let centre = x.iter().sum::<DVec3>() / x.len() as f64; // uniform lumped masses of a box: the mean
    assert!((centre - DVec3::new(0.0, 0.6, 0.0)).length() < 1e-12);
    // Turned 45° about y: the corner (0.1, 0.1, 0.1) of the box is at (0.1 √2, 0.1, 0).
    let corner = DVec3::new(0.1 * 2f64.sqrt(), 0.7, 0.0);
    assert!(x.iter().any(|p| (*p - corner).length() < 1e-12));
    for (p, u) in x.iter().zip(v) {
        let expected = DVec3::X + DVec3::new(0.0, 2.0, 0.0).cross(*p - centre);
        assert!((*u - expected).length() < 1e-12);
    }
}

#[test]
fn a_soft_run_is_the_same_bit_for_bit_on_one_two_and_three_threads() {
    assert_thread_count_does_not_matter(JELLY, 40);
}

#[test]
fn a_bake_holds_the_tets_and_each_frames_stress_and_volume_fields() {
    let dir = folder("bake");
    let scene_path = dir.join("jelly.toml");
    std::fs::write(&scene_path, JELLY.replace("duration = 1.0", "duration = 0.25")).unwrap();
    let scene = load_scene_file(&scene_path).unwrap();
    let out = dir.join("out");
    let source = std::fs::read(&scene_path).unwrap();
    let mut baker = Baker::create(&out, &scene, &source, Some(&scene_path), &Overrides::default(), false).unwrap();
    while !baker.is_complete() {
        baker.step().unwrap();
    }
    baker.finish("complete", None).unwrap();
    let manifest = baker.manifest();
    assert_eq!(manifest.format_version, 4);
    let entry = &manifest.objects[0];
    let soft = entry.soft_body.as_ref().expect("a soft-body entry");
    assert_eq!((soft.tet_count, soft.field_row, soft.material.as_str()), (1080, 0, "stable_neo_hookean"));
    let tets = std::fs::read(out.join(&soft.tets_file)).unwrap();
    assert_eq!(tets.len(), 1080 * 4 * 4);
    assert_eq!(entry.triangles.as_ref().unwrap().count, 6 * 6 * 6 * 2, "the box's surface, 2 triangles a face cell");
    for frame in &manifest.frames {
        let fields = std::fs::read(out.join(frame.fields.as_ref().expect("fields every frame"))).unwrap();
        let values: Vec<f32> = fields.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect();
        assert_eq!(values.len(), 2 * 1080);
        let ratios: Vec<f32> = values.iter().skip(1).step_by(2).copied().collect();
        assert!(ratios.iter().all(|j| *j > 0.3 && *j < 1.5), "frame {}: J in {:?}", frame.index, ratios.first());
        if frame.index == 0 {
            // At rest: no stress, no change of volume (to float32 round-off).
            assert!(values.iter().step_by(2).all(|s| s.abs() < 1e-2));
            assert!(ratios.iter().all(|j| (j - 1.0).abs() < 1e-6));
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_closed_surface_is_filled_with_tets_and_carried_by_them() {
    let scenes = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes");
    let text = format!(
        "format = 1\n[[soft_body]]\nname = \"ball\"\nmesh = {{ surface = \"{scenes}/meshes/ball.obj\", resolution = 6 }}\n\
         scale = 0.5\nposition = [0, 1, 0]\nyoungs_modulus = 1e5\n"
    );
    let world = world_of(&text, None);
    let (surface, _) = world.embedded_surface("ball").expect("the ball carries its surface");
    assert_eq!(surface.len(), 642);
    // At rest the carried surface is the placed OBJ (written to 5 decimals): 0.5 m from the centre.
    for p in &surface {
        assert!(((*p - DVec3::Y).length() - 0.5).abs() < 1e-5, "{p}");
    }
    let note = world.notes().iter().find(|n| n.contains("filled at resolution 6")).expect("a quality note").clone();
    assert!(note.contains("dihedral angles"), "{note}");
    let object = world.object("ball").unwrap();
    let volume: f64 = match &object.family {
        ressort_core::Family::SoftBody(soft) => soft.elements.rest_volume.iter().sum(),
        _ => unreachable!(),
    };
    let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.125;
    assert!((volume - exact).abs() < 0.05 * exact, "tets of {volume} m³ for a ball of {exact} m³");
}

/// An undamped cantilever of 10 × 2 × 2 cells with its x = 0 face fixed, released straight under gravity;
/// `settings` are written into `[settings]`.
fn beam(settings: &str, youngs_modulus: f64) -> String {
    format!(
        r#"
format = 1
[settings]
duration = 1.0
{settings}
[[soft_body]]
name = "beam"
mesh = {{ box = {{ size = [1.0, 0.2, 0.2], cells = [10, 2, 2], center = [0.5, 0.0, 0.0] }} }}
material = "stable_neo_hookean"
youngs_modulus = {youngs_modulus}
poisson_ratio = 0.4
fixed = {{ box = {{ min = [-0.001, -1.0, -1.0], max = [0.001, 1.0, 1.0] }} }}
"#
    )
}

/// The run settings and notes of a scene, and the largest drift of its total energy over its frames as a
/// share of the largest kinetic energy it reached.
fn energy_drift(text: &str) -> (ressort_scene::RunSettings, Vec<String>, f64) {
    let scene = load_scene_str(text, "<beam>", SceneFormat::Toml).unwrap();
    let (mut world, settings) = build_world(&scene, &Overrides::default()).unwrap();
    let start = world.energy().unwrap().total();
    let (mut drift, mut kinetic) = (0.0f64, 0.0f64);
    for _ in 0..settings.frame_count {
        let energy = world.step_frame().unwrap().energy.unwrap();
        drift = drift.max((energy.total() - start).abs());
        kinetic = kinetic.max(energy.kinetic);
    }
    (settings, world.notes().to_vec(), drift / kinetic)
}

#[test]
fn an_undamped_soft_body_with_no_integrator_keeps_its_energy() {
    // Left to the engine: symplectic Euler within the advisor's stable step, which keeps the energy.
    let (chosen, notes, drift) = energy_drift(&beam("", 1e6));
    assert_eq!(chosen.integrator, "symplectic_euler");
    assert!(chosen.substeps > 1, "{}", chosen.substeps);
    assert!(notes.iter().any(|n| n.contains("settings.integrator: not set, so symplectic_euler")), "{notes:?}");
    assert!(drift < 0.01, "energy drift {drift} of the largest kinetic energy");
    // Implicit Euler, when the scene asks for it, is kept, and its numerical damping takes much of the energy.
    let (stated, _, damped) = energy_drift(&beam("integrator = \"implicit_euler\"", 1e6));
    assert_eq!((stated.integrator.as_str(), stated.substeps), ("implicit_euler", 1));
    assert!(damped > 0.5, "implicit Euler lost only {damped} of the largest kinetic energy");
}

#[test]
fn a_stiff_soft_body_with_no_integrator_gets_implicit_euler_and_a_note() {
    // Steel-stiff: symplectic Euler would need far more steps than one Newton step is worth.
    let scene = load_scene_str(&beam("", 2e11), "<beam>", SceneFormat::Toml).unwrap();
    let (world, settings) = build_world(&scene, &Overrides::default()).unwrap();
    assert_eq!((settings.integrator.as_str(), settings.substeps), ("implicit_euler", 1));
    let note = world.notes().iter().find(|n| n.contains("settings.integrator: not set, so implicit_euler"));
    let note = note.unwrap_or_else(|| panic!("{:?}", world.notes()));
    assert!(note.contains("soft_body[0] \"beam\"") && note.contains("integrator = \"symplectic_euler\""), "{note}");
    // An override is a choice too.
    let over = Overrides { integrator: Some("rk4".into()), ..Overrides::default() };
    assert_eq!(build_world(&scene, &over).unwrap().1.integrator, "rk4");
}

#[test]
fn a_crate_on_a_jelly_column_presses_it_down_as_hookes_law_says() {
    // A 20 cm column of jelly (E = 50 kPa, ν = 0, so it does not widen and friction takes no part) with a
    // crate set on it is in uniaxial stress: under the crate's weight m g on the column's area A and its own
    // weight, the top goes down by δ = m g h / (E A) + ρ g h² / (2E) (small strain).
    let (e, h, side, rho): (f64, f64, f64, f64) = (5.0e4, 0.2, 0.2, 1000.0);
    // The crate overhangs the column by 2 cm all round, so the column's top edges press on its bottom face.
    let (crate_side, crate_density): (f64, f64) = (0.24, 600.0);
    let scene = format!(
        r#"
format = 1
[settings]
duration = 1.5
substeps = 4
[[soft_body]]
name = "jelly"
mesh = {{ box = {{ size = [{side}, {h}, {side}], cells = [4, 4, 4], center = [0.0, {half}, 0.0] }} }}
youngs_modulus = {e}
poisson_ratio = 0.0
density = {rho}
damping = 0.02
friction = 0.5
[[rigid_body]]
name = "crate"
shape = {{ box = {{ size = [{crate_side}, {crate_side}, {crate_side}] }} }}
density = {crate_density}
position = [0.0, {crate_y}, 0.0]
friction = 0.5
[[collider]]
name = "ground"
shape = {{ plane = {{ normal = [0, 1, 0] }} }}
friction = 0.5
"#,
        half = h / 2.0,
        crate_y = h + crate_side / 2.0,
    );
    let scene = load_scene_str(&scene, "<crate on jelly>", SceneFormat::Toml).unwrap();
    let (mut world, settings) = build_world(&scene, &Overrides::default()).unwrap();
    for f in 0..settings.frame_count {
        world.step_frame().unwrap();
        let (p, q) = world.body_pose("crate").unwrap();
        let (v, w) = world.body_velocity("crate").unwrap();
        if f % 6 == 0 {
            eprintln!(
                "F {f} y {:.5} tilt {:.5} v {:.4} w {:.4}",
                p.y,
                (q * glam::DVec3::Y).angle_between(glam::DVec3::Y),
                v.length(),
                w.length()
            );
        }
    }
    let g = 9.81;
    let crate_mass = crate_density * crate_side.powi(3);
    let expected = crate_mass * g * h / (e * side * side) + rho * g * h * h / (2.0 * e);
    let (position, _) = world.body_pose("crate").unwrap();
    let sunk = h + crate_side / 2.0 - position.y;
    assert!((sunk - expected).abs() < 0.03 * expected, "the top went down {sunk} m, Hooke's law says {expected} m");
    let speed = world.body_velocity("crate").unwrap().0.length();
    assert!(speed < 0.01, "the crate still moves at {speed} m/s");
}
