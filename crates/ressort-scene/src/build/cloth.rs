//! `[[cloth]]`: grid and mesh cloths (lecture §3) as points, the three spring families and pins of the
//! shared mechanical system, with their surface triangles; moving pins; the bending models other than
//! springs.

use glam::DVec3;
use ressort_core::model::{DihedralBending, QuadraticBending};
use ressort_core::{AnimatedPin, ClothTopology, ContactMaterial, Family, ForceModel, SpringTopology, WorldObject};

use super::assembly::{initial_lengths, Assembly};
use super::keyframes_of;
use crate::cloth_mesh::{bending_stencils, load_cloth_mesh, lumped_masses, mesh_springs, ClothMesh};
use crate::desc::{BendModel, ClothDesc, PinDesc};
use crate::error::{SceneError, SceneIssue};
use crate::grid::{grid_axes, grid_vertex_positions};
use crate::parse::ValidScene;

/// Each cloth, from its mesh file when it has one (`meshes`, from [`load_meshes`]) or its grid.
pub(super) fn add_cloths(assembly: &mut Assembly, cloths: &[ClothDesc], meshes: &[Option<ClothMesh>]) {
    for (cloth, mesh) in cloths.iter().zip(meshes) {
        match mesh {
            Some(mesh) => add_mesh_cloth(assembly, cloth, mesh),
            None => add_grid_cloth(assembly, cloth),
        }
    }
}

/// The stiffness of the bending springs: `bend_stiffness` when the cloth bends by springs, else none (its
/// bending is a model of its own, see [`bending_models`]).
fn bending_spring_stiffness(cloth: &ClothDesc) -> f64 {
    match cloth.bend_model {
        BendModel::Springs => cloth.bend_stiffness,
        BendModel::Quadratic | BendModel::Dihedral => 0.0,
    }
}

/// A cloth from a mesh (see [`crate::cloth_mesh`]): lumped masses, face edges as structural springs
/// (`stretch_stiffness`), quad diagonals as shear springs (`shear_stiffness`), interior face edges as
/// bending springs between their opposite vertices (`bend_stiffness`). Pins by index (checked when the
/// mesh was loaded) and by box.
fn add_mesh_cloth(assembly: &mut Assembly, cloth: &ClothDesc, mesh: &ClothMesh) {
    let mass = lumped_masses(&mesh.positions, &mesh.triangles, cloth.areal_density);
    let first = assembly.add_points(&mesh.positions, None, mass);
    let families = mesh_springs(&mesh.triangles, &mesh.faces);
    let mut springs = Vec::new();
    let mut stiffness = Vec::new();
    for (family, k) in [
        (families.structural, cloth.stretch_stiffness),
        (families.shear, cloth.shear_stiffness),
        (families.bending, bending_spring_stiffness(cloth)),
    ] {
        if k > 0.0 {
            stiffness.extend(std::iter::repeat_n(k, family.len()));
            springs.extend(family);
        }
    }
    // Pins name the file's vertices; welding renumbered them.
    let file_pins: Vec<PinDesc> = cloth.pins.iter().map(|p| in_mesh_numbering(p, &mesh.file_vertex)).collect();
    let sheet =
        Sheet { positions: &mesh.positions, springs, stiffness, pins: &file_pins, triangles: mesh.triangles.clone() };
    add_sheet(assembly, cloth, first, sheet);
}

/// A grid cloth (lecture §3): vertex masses from the areal density and the area each vertex stands for
/// (a full cell inside, half on an edge, a quarter at a corner), the three spring families — structural
/// (4 direct neighbours, K1), shear (4 diagonals, K2), bending (neighbours at distance 2, K3) — with rest
/// lengths from the flat grid, pins by index and by box, and two triangles per grid cell. A family of
/// stiffness 0 is left out.
fn add_grid_cloth(assembly: &mut Assembly, cloth: &ClothDesc) {
    let Some(grid) = &cloth.mesh.grid else { return };
    let (nx, ny) = (grid.resolution[0] as usize, grid.resolution[1] as usize);
    let positions = grid_vertex_positions(grid);
    let cell_area = grid.size[0] / (nx - 1) as f64 * grid.size[1] / (ny - 1) as f64;
    let share = |k: usize, n: usize| if k == 0 || k == n - 1 { 0.5 } else { 1.0 };
    let mass: Vec<f64> = (0..ny)
        .flat_map(|j| (0..nx).map(move |i| (i, j)))
        .map(|(i, j)| cloth.areal_density * cell_area * share(i, nx) * share(j, ny))
        .collect();
    let first = assembly.add_points(&positions, None, mass);
    let index = |i: usize, j: usize| j * nx + i;
    let mut springs = Vec::new();
    let mut stiffness = Vec::new();
    let mut family = |pairs: &mut dyn Iterator<Item = [usize; 2]>, k: f64| {
        if k > 0.0 {
            for pair in pairs {
                springs.push(pair);
                stiffness.push(k);
            }
        }
    };
    let cells = |di: usize, dj: usize| {
        (0..ny.saturating_sub(dj)).flat_map(move |j| (0..nx.saturating_sub(di)).map(move |i| (i, j)))
    };
    family(&mut cells(1, 0).map(|(i, j)| [index(i, j), index(i + 1, j)]), cloth.stretch_stiffness);
    family(&mut cells(0, 1).map(|(i, j)| [index(i, j), index(i, j + 1)]), cloth.stretch_stiffness);
    family(&mut cells(1, 1).map(|(i, j)| [index(i, j), index(i + 1, j + 1)]), cloth.shear_stiffness);
    family(&mut cells(1, 1).map(|(i, j)| [index(i + 1, j), index(i, j + 1)]), cloth.shear_stiffness);
    let bend_springs = bending_spring_stiffness(cloth);
    family(&mut cells(2, 0).map(|(i, j)| [index(i, j), index(i + 2, j)]), bend_springs);
    family(&mut cells(0, 2).map(|(i, j)| [index(i, j), index(i, j + 2)]), bend_springs);
    // Counter-clockwise seen from the side the grid's normal points to, so (b − a) × (c − a) ∥ n.
    let (u, v, n) = grid_axes(grid.normal);
    let right_handed = DVec3::from_array(u).cross(DVec3::from_array(v)).dot(DVec3::from_array(n)) > 0.0;
    let triangles = cells(1, 1)
        .flat_map(|(i, j)| {
            let (a, b, c, d) = (index(i, j), index(i + 1, j), index(i, j + 1), index(i + 1, j + 1));
            if right_handed {
                [[a, b, d], [a, d, c]]
            } else {
                [[a, d, b], [a, c, d]]
            }
        })
        .collect();
    add_sheet(
        assembly,
        cloth,
        first,
        Sheet { positions: &positions, springs, stiffness, pins: &cloth.pins, triangles },
    );
}

/// What a grid or a mesh gives a cloth, in its own vertex numbering.
struct Sheet<'a> {
    positions: &'a [[f64; 3]],
    springs: Vec<[usize; 2]>,
    stiffness: Vec<f64>,
    pins: &'a [PinDesc],
    triangles: Vec<[usize; 3]>,
}

/// A cloth's springs (rest lengths from the initial shape, the cloth's damping), pins, moving pins and its
/// world object (with its thickness and friction), on the points from `first`.
fn add_sheet(assembly: &mut Assembly, cloth: &ClothDesc, first: usize, sheet: Sheet<'_>) {
    let Sheet { positions, springs, stiffness, pins, triangles } = sheet;
    let rest = initial_lengths(positions, &springs);
    let held = held_vertices(pins, positions);
    let damping = vec![cloth.spring_damping; springs.len()];
    assembly.add_springs(first, &springs, &rest, stiffness, damping, &held);
    add_animated_pins(assembly, first, pins, positions);
    add_body_pins(assembly, first, pins, positions);
    let max_stretch = (cloth.max_stretch > 0.0).then_some(cloth.max_stretch);
    let topology =
        ClothTopology { springs: SpringTopology { ends: springs, rest_lengths: rest }, triangles, max_stretch };
    let material = ContactMaterial { thickness: cloth.thickness, friction: Some(cloth.friction) };
    let points = first..first + positions.len();
    assembly.objects.push(WorldObject::new(&cloth.name, Family::Cloth(topology), points).with_material(material));
}

/// The pins of a cloth (or fixed vertices of a soft body) that move, as animated pins of the world (`first`
/// is the object's first point).
pub(super) fn add_animated_pins(assembly: &mut Assembly, first: usize, pins: &[PinDesc], positions: &[[f64; 3]]) {
    for pin in pins {
        if let PinDesc::Moving { pin, keyframes } = pin {
            let motion = keyframes_of(keyframes);
            for v in pinned_vertices(std::slice::from_ref(pin), positions) {
                let origin = DVec3::from_array(positions[v]);
                assembly.animated.push(AnimatedPin { point: first + v, origin, motion: motion.clone() });
            }
        }
    }
}

/// The vertices that pins hold in place or move along keyframes (the system's pins): all but those held on
/// a body, which stay free points, put back on the body after each step ([`add_body_pins`]).
pub(super) fn held_vertices(pins: &[PinDesc], positions: &[[f64; 3]]) -> Vec<usize> {
    let held: Vec<PinDesc> = pins.iter().filter(|p| !matches!(p, PinDesc::OnBody { .. })).cloned().collect();
    pinned_vertices(&held, positions)
}

/// The pins of a cloth (or fixed vertices of a soft body) held on a rigid body, as (point, body name) pairs
/// for the world (`first` is the object's first point).
pub(super) fn add_body_pins(assembly: &mut Assembly, first: usize, pins: &[PinDesc], positions: &[[f64; 3]]) {
    for pin in pins {
        if let PinDesc::OnBody { pin, body } = pin {
            for v in pinned_vertices(std::slice::from_ref(pin), positions) {
                assembly.body_pins.push((first + v, body.clone()));
            }
        }
    }
}

/// The bending of each cloth whose bending is not springs: the dihedral angle or the quadratic (isometric)
/// model on the stencils of its interior edges, from the initial shape.
pub(super) fn bending_models(assembly: &Assembly, cloths: &[ClothDesc]) -> Vec<Box<dyn ForceModel>> {
    let mut models: Vec<Box<dyn ForceModel>> = Vec::new();
    for cloth in cloths.iter().filter(|c| c.bend_model != BendModel::Springs && c.bend_stiffness > 0.0) {
        let object = assembly.object(&cloth.name);
        let first = object.first_point();
        let stencils: Vec<[usize; 4]> =
            bending_stencils(object.triangles()).iter().map(|s| s.map(|v| first + v)).collect();
        let k = cloth.bend_stiffness;
        models.push(match cloth.bend_model {
            BendModel::Springs => unreachable!("springs bend through the spring model"),
            BendModel::Dihedral => Box::new(DihedralBending::new(&stencils, &assembly.x, k)),
            BendModel::Quadratic => Box::new(QuadraticBending::new(&stencils, assembly.x.clone(), k)),
        });
    }
    models
}

/// What building did that the scene's author should know: the vertices welded in each mesh cloth.
pub(super) fn weld_notes(scene: &ValidScene, meshes: &[Option<ClothMesh>]) -> Vec<String> {
    scene
        .desc
        .cloth
        .iter()
        .zip(meshes)
        .enumerate()
        .filter_map(|(i, (cloth, mesh))| {
            let mesh = mesh.as_ref().filter(|m| m.welded > 0)?;
            Some(format!(
                "{}: cloth[{i}].mesh: welded {} duplicate vertices of {} (closer than {} m); {} remain",
                scene.file,
                mesh.welded,
                cloth.mesh.file.as_deref().unwrap_or(""),
                cloth.mesh.weld.unwrap_or(crate::cloth_mesh::DEFAULT_WELD),
                mesh.positions.len()
            ))
        })
        .collect()
}

/// A pin of a mesh cloth with its vertex index (of the file) turned into the welded mesh's.
fn in_mesh_numbering(pin: &PinDesc, file_vertex: &[usize]) -> PinDesc {
    match pin {
        PinDesc::Index(i) => PinDesc::Index(file_vertex[*i as usize] as i64),
        PinDesc::Box { .. } => pin.clone(),
        PinDesc::Moving { pin, keyframes } => {
            PinDesc::Moving { pin: Box::new(in_mesh_numbering(pin, file_vertex)), keyframes: keyframes.clone() }
        }
        PinDesc::OnBody { pin, body } => {
            PinDesc::OnBody { pin: Box::new(in_mesh_numbering(pin, file_vertex)), body: body.clone() }
        }
    }
}

/// The vertices a cloth's pins (or a soft body's fixed vertices) name: indices, and every vertex inside each
/// box; sorted, once each.
pub(super) fn pinned_vertices(pins: &[PinDesc], positions: &[[f64; 3]]) -> Vec<usize> {
    let mut held: Vec<usize> = Vec::new();
    for pin in pins {
        match pin.still() {
            PinDesc::Moving { .. } | PinDesc::OnBody { .. } => unreachable!("still() takes the motion off"),
            PinDesc::Index(i) => held.push(*i as usize),
            PinDesc::Box { min, max } => held.extend(
                positions
                    .iter()
                    .enumerate()
                    .filter(|(_, p)| (0..3).all(|c| min[c] <= p[c] && p[c] <= max[c]))
                    .map(|(k, _)| k),
            ),
        }
    }
    held.sort_unstable();
    held.dedup();
    held
}

/// The meshes of the scene's file cloths (None for grids), loaded and checked; pin indices and boxes are
/// checked against them.
pub(super) fn load_meshes(scene: &ValidScene) -> Result<Vec<Option<ClothMesh>>, SceneError> {
    let mut meshes = Vec::new();
    let mut issues = Vec::new();
    for (i, cloth) in scene.desc.cloth.iter().enumerate() {
        if cloth.mesh.file.is_none() {
            meshes.push(None);
            continue;
        }
        let issue = |path: String, message: String| SceneIssue { path, message, line: None, column: None };
        match load_cloth_mesh(&scene.base_dir, &cloth.mesh) {
            Ok(mesh) => {
                let n = mesh.file_vertex.len(); // pins give the file's vertex indices
                for (k, pin) in cloth.pins.iter().enumerate() {
                    let path = format!("cloth[{i}].pins[{k}]");
                    match pin.still() {
                        PinDesc::Index(p) if !(0..n as i64).contains(p) => issues.push(issue(
                            path,
                            format!(
                                "pin {p} is out of range; valid: 0 to {} (the {n} vertices of the mesh file)",
                                n - 1
                            ),
                        )),
                        PinDesc::Box { .. }
                            if pinned_vertices(std::slice::from_ref(pin), &mesh.positions).is_empty() =>
                        {
                            issues.push(issue(path, "the box holds no vertex of the mesh".into()))
                        }
                        _ => {}
                    }
                }
                meshes.push(Some(mesh));
            }
            Err(message) => {
                issues.push(issue(format!("cloth[{i}].mesh.file"), message));
                meshes.push(None);
            }
        }
    }
    if issues.is_empty() {
        Ok(meshes)
    } else {
        Err(SceneError { file: scene.file.clone(), issues })
    }
}
