//! A validated scene becomes a `World`: objects concatenated into one mechanical system, forces and
//! colliders, the integrator and its options. Command-line overrides apply here.

use glam::DVec3;
use std::path::Path;

use ressort_core::collide::{Collider, ColliderMotion, ColliderShape, TriangleMesh};
use ressort_core::math::rotation_from_degrees;
use ressort_core::model::{DihedralBending, Gravity, LinearDrag, QuadraticBending, Springs, Turbulence};
use ressort_core::particles::CurlNoise;
use ressort_core::{
    AnimatedPin, ForceModel, FrameSettings, ImplicitMethod, IntegratorKind, IntegratorOptions, Keyframes,
    LinearSolverKind, MechanicalSystem, ObjectKind, Simulation, State, World, WorldObject,
};
use serde::{Deserialize, Serialize};

use crate::build_particles::build_particle_systems;
use crate::cloth_mesh::{bending_stencils, load_cloth_mesh, lumped_masses, mesh_springs, placement, ClothMesh};
use crate::desc::{ClothDesc, ColliderDesc, KeyframeDesc, PinDesc, SceneDesc, ShapeDesc, WindDesc};
use crate::error::{SceneError, SceneIssue};
use crate::grid::{grid_axes, grid_vertex_positions};
use crate::obj::read_obj;
use crate::parse::ValidScene;

/// Most frames a bake may have (the validator holds `duration × fps` to it too).
pub const MAX_FRAMES: usize = 100_000_000;

/// Settings a run may override from the command line or Python.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    pub integrator: Option<String>,
    pub substeps: Option<usize>,
    pub frames: Option<usize>,
    pub threads: Option<usize>,
}

/// The settings a run actually uses (scene plus overrides), as recorded in a bake's manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSettings {
    pub fps: f64,
    /// Frames after the initial one.
    pub frame_count: usize,
    pub integrator: String,
    pub substeps: usize,
    /// Step of fixed schemes (output interval of each integrator call for adaptive ones) [s].
    pub dt: f64,
    pub gravity: [f64; 3],
    pub seed: i64,
    pub rtol: f64,
    pub atol: f64,
    pub dt_min: f64,
    pub dt_max: f64,
    pub e_max: f64,
    pub e_min: Option<f64>,
    pub base: String,
    pub implicit_method: String,
    pub iterations: usize,
    pub chebyshev_rho: f64,
    pub linear_solver: String,
    pub cg_tolerance: f64,
    pub cg_max_iterations: usize,
    pub velocities: bool,
}

fn override_error(file: &str, path: &str, message: String) -> SceneError {
    SceneError { file: file.into(), issues: vec![SceneIssue { path: path.into(), message, line: None, column: None }] }
}

/// The effective settings of `scene` under `overrides`.
pub fn run_settings(scene: &ValidScene, overrides: &Overrides) -> Result<RunSettings, SceneError> {
    let s = &scene.desc.settings;
    let integrator = overrides.integrator.clone().unwrap_or_else(|| s.integrator.clone());
    IntegratorKind::from_name(&integrator).map_err(|e| override_error(&scene.file, "--integrator", e.message))?;
    let substeps = match overrides.substeps {
        Some(0) => return Err(override_error(&scene.file, "--substeps", "0 is not valid; must be at least 1".into())),
        Some(n) => n,
        None => s.substeps as usize,
    };
    let frame_count = match overrides.frames {
        Some(n) if n > MAX_FRAMES => {
            return Err(override_error(&scene.file, "--frames", format!("{n} is not valid; at most {MAX_FRAMES}")))
        }
        Some(n) => n,
        None => (s.duration * s.fps).round().min(MAX_FRAMES as f64) as usize,
    };
    Ok(RunSettings {
        fps: s.fps,
        frame_count,
        integrator,
        substeps,
        dt: 1.0 / (s.fps * substeps as f64),
        gravity: s.gravity,
        seed: s.seed,
        rtol: s.adaptive.rtol,
        atol: s.adaptive.atol,
        dt_min: s.adaptive.dt_min,
        dt_max: s.adaptive.dt_max,
        e_max: s.adaptive.e_max,
        e_min: s.adaptive.e_min,
        base: s.adaptive.base.clone(),
        implicit_method: s.implicit.method.clone(),
        iterations: s.implicit.iterations as usize,
        chebyshev_rho: s.implicit.chebyshev_rho.unwrap_or(ressort_core::DEFAULT_CHEBYSHEV_RHO),
        linear_solver: s.linear_solver.kind.clone(),
        cg_tolerance: s.linear_solver.tolerance,
        cg_max_iterations: s.linear_solver.max_iterations as usize,
        velocities: scene.desc.output.velocities,
    })
}

/// Everything the objects of a scene contribute to the one mechanical system.
#[derive(Default)]
struct Assembly {
    objects: Vec<WorldObject>,
    mass: Vec<f64>,
    pins: Vec<usize>,
    x: Vec<DVec3>,
    v: Vec<DVec3>,
    ends: Vec<[usize; 2]>,
    rest: Vec<f64>,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    animated: Vec<AnimatedPin>,
}

impl Assembly {
    /// The pins of a cloth that move, as animated pins of the world (`first` is the cloth's first point).
    fn add_animated_pins(&mut self, first: usize, pins: &[PinDesc], positions: &[[f64; 3]]) {
        for pin in pins {
            if let PinDesc::Moving { pin, keyframes } = pin {
                let motion = keyframes_of(keyframes);
                for v in pinned_vertices(std::slice::from_ref(pin), positions) {
                    let origin = DVec3::from_array(positions[v]);
                    self.animated.push(AnimatedPin { point: first + v, origin, motion: motion.clone() });
                }
            }
        }
    }

    fn add_points(&mut self, positions: &[[f64; 3]], velocities: Option<&Vec<[f64; 3]>>, mass: Vec<f64>) -> usize {
        let first = self.x.len();
        self.x.extend(positions.iter().map(|p| DVec3::from_array(*p)));
        match velocities {
            Some(v) => self.v.extend(v.iter().map(|p| DVec3::from_array(*p))),
            None => self.v.extend(std::iter::repeat_n(DVec3::ZERO, positions.len())),
        }
        self.mass.extend(mass);
        first
    }

    fn from_scene(desc: &SceneDesc, meshes: &[Option<ClothMesh>]) -> Self {
        let mut a = Self::default();
        for p in &desc.particles {
            let n = p.positions.len();
            let first = a.add_points(&p.positions, p.velocities.as_ref(), p.mass.values(n));
            a.objects.push(WorldObject::points(&p.name, ObjectKind::Particles, first, n));
        }
        for net in &desc.spring_network {
            let n = net.positions.len();
            let m = net.springs.len();
            let first = a.add_points(&net.positions, net.velocities.as_ref(), net.mass.values(n));
            let springs: Vec<[usize; 2]> = net.springs.iter().map(|&[i, j]| [i as usize, j as usize]).collect();
            let rest = match &net.rest_lengths {
                Some(r) => r.values(m),
                None => initial_lengths(&net.positions, &springs),
            };
            let pins: Vec<usize> = net.pins.iter().map(|&p| p as usize).collect();
            let damping = net.damping.as_ref().map_or_else(|| vec![0.0; m], |d| d.values(m));
            a.add_springs(first, &springs, &rest, net.stiffness.values(m), damping, &pins);
            let mut object = WorldObject::points(&net.name, ObjectKind::SpringNetwork, first, n);
            object.springs = springs;
            object.rest_lengths = rest;
            a.objects.push(object);
        }
        for (cloth, mesh) in desc.cloth.iter().zip(meshes) {
            match mesh {
                Some(mesh) => a.add_mesh_cloth(cloth, mesh),
                None => a.add_cloth(cloth),
            }
        }
        a
    }

    /// A cloth from a mesh (see [`crate::cloth_mesh`]): lumped masses, face edges as structural springs
    /// (`stretch_stiffness`), quad diagonals as shear springs (`shear_stiffness`), interior face edges as
    /// bending springs between their opposite vertices (`bend_stiffness`). Pins by index (checked when the
    /// mesh was loaded) and by box.
    fn add_mesh_cloth(&mut self, cloth: &ClothDesc, mesh: &ClothMesh) {
        let mass = lumped_masses(&mesh.positions, &mesh.triangles, cloth.areal_density);
        let first = self.add_points(&mesh.positions, None, mass);
        let families = mesh_springs(&mesh.triangles, &mesh.faces);
        let mut springs = Vec::new();
        let mut stiffness = Vec::new();
        for (family, k) in [
            (families.structural, cloth.stretch_stiffness),
            (families.shear, cloth.shear_stiffness),
            (families.bending, if cloth.bend_model == "springs" { cloth.bend_stiffness } else { 0.0 }),
        ] {
            if k > 0.0 {
                stiffness.extend(std::iter::repeat_n(k, family.len()));
                springs.extend(family);
            }
        }
        let rest = initial_lengths(&mesh.positions, &springs);
        // Pins name the file's vertices; welding renumbered them.
        let file_pins: Vec<PinDesc> = cloth.pins.iter().map(|p| in_mesh_numbering(p, &mesh.file_vertex)).collect();
        let pins = pinned_vertices(&file_pins, &mesh.positions);
        let damping = vec![cloth.spring_damping; springs.len()];
        self.add_springs(first, &springs, &rest, stiffness, damping, &pins);
        self.add_animated_pins(first, &file_pins, &mesh.positions);
        let mut object = WorldObject::points(&cloth.name, ObjectKind::Cloth, first, mesh.positions.len());
        object.springs = springs;
        object.rest_lengths = rest;
        object.triangles = mesh.triangles.clone();
        object.thickness = cloth.thickness;
        object.friction = Some(cloth.friction);
        self.objects.push(object);
    }

    /// Springs with object-local indices from `first`, and pins (whose velocities are zeroed).
    fn add_springs(
        &mut self,
        first: usize,
        springs: &[[usize; 2]],
        rest: &[f64],
        stiffness: Vec<f64>,
        damping: Vec<f64>,
        pins: &[usize],
    ) {
        self.ends.extend(springs.iter().map(|&[i, j]| [first + i, first + j]));
        self.rest.extend_from_slice(rest);
        self.stiffness.extend(stiffness);
        self.damping.extend(damping);
        for &p in pins {
            self.pins.push(first + p);
            self.v[first + p] = DVec3::ZERO;
        }
    }

    /// A grid cloth (lecture §3): vertex masses from the areal density and the area each vertex stands for
    /// (a full cell inside, half on an edge, a quarter at a corner), the three spring families — structural
    /// (4 direct neighbours, K1), shear (4 diagonals, K2), bending (neighbours at distance 2, K3) — with rest
    /// lengths from the flat grid, pins by index and by box, and two triangles per grid cell. A family of
    /// stiffness 0 is left out.
    fn add_cloth(&mut self, cloth: &ClothDesc) {
        let Some(grid) = &cloth.mesh.grid else { return };
        let (nx, ny) = (grid.resolution[0] as usize, grid.resolution[1] as usize);
        let positions = grid_vertex_positions(grid);
        let cell_area = grid.size[0] / (nx - 1) as f64 * grid.size[1] / (ny - 1) as f64;
        let share = |k: usize, n: usize| if k == 0 || k == n - 1 { 0.5 } else { 1.0 };
        let mass: Vec<f64> = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| (i, j)))
            .map(|(i, j)| cloth.areal_density * cell_area * share(i, nx) * share(j, ny))
            .collect();
        let first = self.add_points(&positions, None, mass);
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
        let bend_springs = if cloth.bend_model == "springs" { cloth.bend_stiffness } else { 0.0 };
        family(&mut cells(2, 0).map(|(i, j)| [index(i, j), index(i + 2, j)]), bend_springs);
        family(&mut cells(0, 2).map(|(i, j)| [index(i, j), index(i, j + 2)]), bend_springs);
        let rest = initial_lengths(&positions, &springs);
        let pins = pinned_vertices(&cloth.pins, &positions);
        self.add_animated_pins(first, &cloth.pins, &positions);
        let damping = vec![cloth.spring_damping; springs.len()];
        self.add_springs(first, &springs, &rest, stiffness, damping, &pins);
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
        let mut object = WorldObject::points(&cloth.name, ObjectKind::Cloth, first, nx * ny);
        object.springs = springs;
        object.rest_lengths = rest;
        object.triangles = triangles;
        object.thickness = cloth.thickness;
        object.friction = Some(cloth.friction);
        self.objects.push(object);
    }

    /// The point range of each named object, for forces limited to some objects.
    fn ranges_of(&self, names: Option<&Vec<String>>) -> Vec<Option<std::ops::Range<usize>>> {
        match names {
            None => vec![None],
            Some(names) => self
                .objects
                .iter()
                .filter(|o| names.contains(&o.name))
                .map(|o| Some(o.first_particle..o.first_particle + o.particle_count))
                .collect(),
        }
    }
}

/// A unit vector along a non-zero `v`, scaled by its largest component first so a huge (finite) vector does
/// not overflow.
pub(crate) fn unit(v: [f64; 3]) -> DVec3 {
    let raw = DVec3::from_array(v);
    let scaled = raw / raw.abs().max_element();
    scaled / scaled.length()
}

/// The engine's collider for a validated `[[collider]]`; a mesh is read relative to `base_dir`, and what is
/// wrong with it is the error.
fn collider(c: &ColliderDesc, base_dir: &Path) -> Result<Collider, String> {
    let shape = match &c.shape {
        ShapeDesc::Plane(plane) => {
            let raw = DVec3::from_array(plane.normal);
            let scale = raw.abs().max_element();
            let length = (raw / scale).length();
            ColliderShape::Plane { normal: raw / scale / length, offset: plane.offset / scale / length }
        }
        ShapeDesc::Sphere(s) => ColliderShape::Sphere { center: DVec3::from_array(s.center), radius: s.radius },
        ShapeDesc::Box(b) => ColliderShape::Box {
            center: DVec3::from_array(b.center),
            half_extents: 0.5 * DVec3::from_array(b.size),
            rotation: rotation_from_degrees(DVec3::from_array(b.rotate_deg)),
        },
        ShapeDesc::Capsule(k) => {
            let (center, half) = (DVec3::from_array(k.center), 0.5 * k.height * unit(k.axis));
            ColliderShape::Capsule { a: center - half, b: center + half, radius: k.radius }
        }
        ShapeDesc::Mesh(m) => {
            let mesh = read_obj(&base_dir.join(&m.file)).map_err(|e| e.to_string())?;
            let place = placement(m.scale, m.translate, m.rotate_deg);
            let vertices = mesh.vertices.iter().map(|&v| place(v)).collect();
            let triangles = mesh.triangles.iter().map(|t| t.map(|v| v as u32)).collect();
            ColliderShape::Mesh(TriangleMesh::new(vertices, triangles).map_err(|e| format!("{}: {e}", m.file))?)
        }
    };
    let collider = Collider::new(&c.name, shape, c.friction, c.restitution);
    Ok(match &c.motion {
        Some(m) => collider.with_motion(ColliderMotion {
            translation: Keyframes::new(m.keyframes.iter().map(|k| (k.time, DVec3::from_array(k.position))).collect()),
            rotation_deg: Keyframes::new(
                m.keyframes.iter().map(|k| (k.time, DVec3::from_array(k.rotate_deg))).collect(),
            ),
            pivot: DVec3::from_array(m.pivot),
        }),
        None => collider,
    })
}

/// The engine's keyframes of a validated `motion.keyframes` list.
pub(crate) fn keyframes_of(keys: &[KeyframeDesc]) -> Keyframes {
    Keyframes::new(keys.iter().map(|k| (k.time, DVec3::from_array(k.position))).collect())
}

/// The seed of the noise of `[[force]]` number `k` (cloths, networks and particle systems feel the same field).
pub(crate) fn noise_seed(seed: u64, k: usize) -> u64 {
    seed ^ (0x5EED_0000 + k as u64)
}

/// The turbulent part of wind `k`, when it has one.
pub(crate) fn wind_turbulence(seed: u64, k: usize, w: &WindDesc) -> Option<Turbulence> {
    (w.turbulence > 0.0).then(|| Turbulence {
        intensity: w.turbulence,
        carried_by: DVec3::from_array(w.velocity),
        noise: CurlNoise::new(noise_seed(seed, k), w.scale, w.frequency),
    })
}

/// A pin of a mesh cloth with its vertex index (of the file) turned into the welded mesh's.
fn in_mesh_numbering(pin: &PinDesc, file_vertex: &[usize]) -> PinDesc {
    match pin {
        PinDesc::Index(i) => PinDesc::Index(file_vertex[*i as usize] as i64),
        PinDesc::Box { .. } => pin.clone(),
        PinDesc::Moving { pin, keyframes } => {
            PinDesc::Moving { pin: Box::new(in_mesh_numbering(pin, file_vertex)), keyframes: keyframes.clone() }
        }
    }
}

/// The vertices a cloth's pins hold: indices, and every vertex inside each box; sorted, once each.
fn pinned_vertices(pins: &[PinDesc], positions: &[[f64; 3]]) -> Vec<usize> {
    let mut held: Vec<usize> = Vec::new();
    for pin in pins {
        match pin.still() {
            PinDesc::Moving { .. } => unreachable!("still() takes the motion off"),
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
fn load_meshes(scene: &ValidScene) -> Result<Vec<Option<ClothMesh>>, SceneError> {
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

/// Distance between the ends of each spring at `positions`.
fn initial_lengths(positions: &[[f64; 3]], springs: &[[usize; 2]]) -> Vec<f64> {
    springs.iter().map(|&[i, j]| (DVec3::from_array(positions[j]) - DVec3::from_array(positions[i])).length()).collect()
}

/// Builds the world of a validated scene.
pub fn build_world(scene: &ValidScene, overrides: &Overrides) -> Result<(World, RunSettings), SceneError> {
    let settings = run_settings(scene, overrides)?;
    let desc = &scene.desc;
    let meshes = load_meshes(scene)?;
    let notes = desc
        .cloth
        .iter()
        .zip(&meshes)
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
        .collect();
    let mut assembly = Assembly::from_scene(desc, &meshes);
    let animated = std::mem::take(&mut assembly.animated);
    let n = assembly.x.len();
    let internal = |message: String| override_error(&scene.file, "", message);

    let mut models: Vec<Box<dyn ForceModel>> = Vec::new();
    let gravity = DVec3::from_array(settings.gravity);
    if gravity != DVec3::ZERO {
        models.push(Box::new(Gravity { acceleration: gravity }));
    }
    let seed = settings.seed as u64;
    for cloth in desc.cloth.iter().filter(|c| c.air_drag > 0.0) {
        // f = −air_drag · A (v − w) with A = m / ρ: a linear drag of coefficient air_drag / ρ [1/s] relative to
        // the wind that blows on this cloth (the sum of the winds acting on it, with their turbulence).
        let object = assembly.objects.iter().find(|o| o.name == cloth.name).expect("every cloth is an object");
        let winds: Vec<(usize, &WindDesc)> = desc
            .force
            .iter()
            .enumerate()
            .filter(|(_, f)| f.objects.as_ref().is_none_or(|names| names.contains(&cloth.name)))
            .filter_map(|(k, f)| f.wind.as_ref().map(|w| (k, w)))
            .collect();
        let wind = winds.iter().fold(DVec3::ZERO, |w, (_, wind)| w + DVec3::from_array(wind.velocity));
        let turbulence = winds.iter().filter_map(|&(k, w)| wind_turbulence(seed, k, w)).collect();
        let particles = Some(object.first_particle..object.first_particle + object.particle_count);
        let coefficient = cloth.air_drag / cloth.areal_density;
        models.push(Box::new(LinearDrag { coefficient, wind, particles, turbulence }));
    }
    for (k, force) in desc.force.iter().enumerate() {
        let (coefficient, wind, turbulence) = match (&force.drag, &force.wind) {
            (Some(drag), _) => (drag.coefficient, DVec3::ZERO, None),
            (None, Some(wind)) => (wind.coefficient, DVec3::from_array(wind.velocity), wind_turbulence(seed, k, wind)),
            (None, None) => continue,
        };
        for particles in assembly.ranges_of(force.objects.as_ref()) {
            let turbulence = turbulence.iter().cloned().collect();
            models.push(Box::new(LinearDrag { coefficient, wind, particles, turbulence }));
        }
    }
    for cloth in desc.cloth.iter().filter(|c| c.bend_model != "springs" && c.bend_stiffness > 0.0) {
        let object = assembly.objects.iter().find(|o| o.name == cloth.name).expect("every cloth is an object");
        let first = object.first_particle;
        let stencils: Vec<[usize; 4]> =
            bending_stencils(&object.triangles).iter().map(|s| s.map(|v| first + v)).collect();
        let k = cloth.bend_stiffness;
        models.push(match cloth.bend_model.as_str() {
            "dihedral" => Box::new(DihedralBending::new(&stencils, &assembly.x, k)),
            _ => Box::new(QuadraticBending::new(&stencils, assembly.x.clone(), k)),
        });
    }
    if !assembly.ends.is_empty() {
        let springs = Springs::new(n, assembly.ends, assembly.rest, assembly.stiffness, assembly.damping)
            .map_err(|e| internal(e.to_string()))?;
        models.push(Box::new(springs));
    }
    let system = MechanicalSystem::new(assembly.mass, &assembly.pins, models).map_err(|e| internal(e.to_string()))?;

    let kind = IntegratorKind::from_name(&settings.integrator).map_err(|e| internal(e.message))?;
    let options = IntegratorOptions {
        rtol: settings.rtol,
        atol: settings.atol,
        dt_min: settings.dt_min,
        dt_max: settings.dt_max,
        e_max: settings.e_max,
        e_min: settings.e_min,
        base: IntegratorKind::from_name(&settings.base).map_err(|e| internal(e.message))?,
        implicit_method: ImplicitMethod::from_name(&settings.implicit_method).map_err(|e| internal(e.message))?,
        // `iterations` counts the chosen method's iterations: Newton's (1: the linearised step) or
        // local–global ones.
        newton_iterations: if settings.implicit_method == "newton" { settings.iterations } else { 1 },
        projective_iterations: settings.iterations,
        chebyshev_rho: settings.chebyshev_rho,
        linear_solver: LinearSolverKind::from_name(&settings.linear_solver).map_err(|e| internal(e.message))?,
        cg_tolerance: settings.cg_tolerance,
        cg_max_iterations: settings.cg_max_iterations,
        ..IntegratorOptions::default()
    };
    let threads = overrides.threads.unwrap_or(desc.settings.threads as usize);
    let state = State::new(assembly.x, assembly.v);
    let simulation = Simulation::new(Box::new(system), state, kind, &options, settings.dt, threads)
        .map_err(|e| internal(e.to_string()))?;
    let colliders = desc
        .collider
        .iter()
        .enumerate()
        .map(|(i, c)| {
            collider(c, &scene.base_dir).map_err(|message| SceneError {
                file: scene.file.clone(),
                issues: vec![SceneIssue {
                    path: format!("collider[{i}].shape.mesh.file"),
                    message,
                    line: None,
                    column: None,
                }],
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let particle_systems = build_particle_systems(scene, &settings, kind, &options, threads)?;
    let world = World::new(
        simulation,
        assembly.objects,
        colliders,
        FrameSettings { fps: settings.fps, substeps: settings.substeps },
    )
    .with_particle_systems(particle_systems)
    .with_animated_pins(animated)
    .with_notes(notes);
    Ok((world, settings))
}
