//! The bake directory: a manifest, one float32 file per frame, and checkpoints to resume from.
//!
//! ```text
//! OUT/manifest.json                  what the bake is and how far it got (see docs/bake-format.md)
//! OUT/scene.toml | scene.json        copy of the scene source
//! OUT/topology/<k>.springs.u32       spring end points of object k, uint32 pairs
//! OUT/topology/<k>.triangles.u32     surface triangles of object k (cloth), uint32 triples
//! OUT/frames/<frame>.pos.f32         float32 little-endian positions of every point, (points, 3)
//! OUT/frames/<frame>.vel.f32         velocities, when [output] velocities = true
//! OUT/checkpoints/<frame>.ckpt       exact f64 state and integrator values of that frame (last two kept)
//! ```
//!
//! Every file is written atomically (temporary file, fsync, rename, fsync of the folder), in the order
//! frame → checkpoint → manifest, so after a crash at any moment the manifest lists only frames that are
//! complete and there is a checkpoint for the last of them. A frame's files are written on a thread of
//! their own while the next frame is computed (`file_queue.rs`), in that same order; finishing waits
//! for them. The manifest holds no time stamps: a bake resumed after an interruption ends byte-identical to
//! an uninterrupted one.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use ressort_core::collide::{Collider, ColliderShape};
use ressort_core::particles::{ParticleSystemCheckpoint, ParticleTotals};
use ressort_core::{
    FrameReport, ObjectKind, SimulationCheckpoint, State, StepReport, World, WorldCheckpoint, WorldStepError,
};
use serde::{Deserialize, Serialize};

use crate::build::{build_world, run_settings, Overrides, RunSettings};
use crate::error::SceneError;
use crate::file_queue::{Batch, FileQueue};
use crate::parse::{load_scene_file, sha256_hex, ValidScene};

/// Version of the bake directory layout this build writes and reads.
/// The version a bake with particle systems is written as; one without them is written as version 1,
/// which it is (version 2 only adds the per-frame particle rows and attributes).
pub const BAKE_FORMAT_VERSION: u32 = 2;
const BAKE_FORMAT_VERSION_WITHOUT_PARTICLES: u32 = 1;
const CHECKPOINT_MAGIC: &[u8; 8] = b"RSCKPT02";

/// Why a bake could not be created, continued or written.
#[derive(Debug)]
pub enum BakeError {
    /// A file could not be read or written.
    Io { path: PathBuf, message: String },
    /// The output folder exists and overwriting was not asked for.
    Exists { path: PathBuf },
    /// The folder is not a bake, or its manifest is unreadable or of another format.
    NotABake { path: PathBuf, reason: String },
    /// Resuming would not reproduce the same bake: something it depends on changed.
    Changed { what: String },
    /// The scene does not load.
    Scene(SceneError),
    /// A frame failed; the frames before it are kept.
    Step(WorldStepError),
}

impl std::fmt::Display for BakeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Io { path, message } => write!(f, "{}: {message}", path.display()),
            Self::Exists { path } => write!(
                f,
                "{} already exists: pass --force to overwrite it, or --resume to continue the bake in it",
                path.display()
            ),
            Self::NotABake { path, reason } => write!(f, "{} is not a ressort bake: {reason}", path.display()),
            Self::Changed { what } => write!(f, "cannot resume: {what}; start a new bake (--force) instead"),
            Self::Scene(e) => e.fmt(f),
            Self::Step(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for BakeError {}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> BakeError + '_ {
    move |e| BakeError::Io { path: path.to_path_buf(), message: e.to_string() }
}

/// Writes `bytes` to `path` atomically: temporary file in the same folder, fsync, rename, fsync folder.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), BakeError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let tmp = dir.join(format!(".{}.tmp", path.file_name().and_then(|n| n.to_str()).unwrap_or("file")));
    {
        let mut file = fs::File::create(&tmp).map_err(io_error(&tmp))?;
        file.write_all(bytes).map_err(io_error(&tmp))?;
        file.sync_all().map_err(io_error(&tmp))?;
    }
    fs::rename(&tmp, path).map_err(io_error(path))?;
    fs::File::open(dir).and_then(|d| d.sync_all()).map_err(io_error(dir))?;
    Ok(())
}

/// One frame in the manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrameEntry {
    pub index: usize,
    /// Simulated time [s].
    pub time: f64,
    pub positions: String,
    pub positions_sha256: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocities: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocities_sha256: Option<String>,
    /// Rows of this frame's files, when the bake has particle systems (their rows follow the fixed ones).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point_count: Option<usize>,
    /// Rows of each particle system in this frame, in the order of the manifest's objects.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub particles: Vec<ParticleRows>,
    /// Per-particle attribute files (`ids`, `age`, `size`, `color`), one row per particle-system row.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub attributes: std::collections::BTreeMap<String, AttributeFile>,
}

/// Where a particle system's particles are in one frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParticleRows {
    pub object: String,
    pub first_point: usize,
    pub point_count: usize,
}

/// A per-particle attribute file of one frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AttributeFile {
    pub file: String,
    /// `uint64`, `float32` or `float32x4`.
    pub dtype: String,
    pub sha256: String,
}

/// Static topology of an object with springs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpringTopology {
    /// uint32 little-endian pairs of object-local point indices.
    pub file: String,
    pub count: usize,
    /// float32 rest lengths [m].
    pub rest_lengths_file: String,
}

/// Surface triangles of an object (cloth).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TriangleTopology {
    /// uint32 little-endian triples of object-local point indices, counter-clockwise seen from the normal.
    pub file: String,
    pub count: usize,
}

/// One object in the manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectEntry {
    pub name: String,
    pub kind: String,
    /// Rows `first_point .. first_point + point_count` of every frame file (for particle systems, the rows
    /// of frame 0; each frame's `particles` gives its own).
    pub first_point: usize,
    pub point_count: usize,
    /// Particle systems: the most particles alive at once.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_particles: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub springs: Option<SpringTopology>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub triangles: Option<TriangleTopology>,
}

/// A static collider, for viewers and exporters: `kind` names the shape and decides which of the
/// shape fields are present (`plane`: `normal`, `offset`; `sphere`: `center`, `radius`; `box`: `center`,
/// `half_extents`, `rotation` (quaternion x, y, z, w); `capsule`: `a`, `b`, `radius`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ColliderEntry {
    pub name: String,
    pub kind: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_extents: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<[f64; 4]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b: Option<[f64; 3]>,
    /// A mesh's vertices (placed in the world) and triangles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertices: Option<Vec<[f64; 3]>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub triangles: Option<Vec<[u32; 3]>>,
    /// A keyframed collider's motion: `[time, [x, y, z], [α, β, γ]]` keys (translation, rotation in degrees
    /// for `Rz(γ) Ry(β) Rx(α)` about `pivot`), linear between them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<Vec<MotionKey>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pivot: Option<[f64; 3]>,
    pub friction: f64,
    pub restitution: f64,
}

/// One key of a collider's motion in the manifest: time [s], translation [m], rotation [°].
pub type MotionKey = (f64, [f64; 3], [f64; 3]);

impl ColliderEntry {
    fn of(c: &Collider) -> Self {
        let mut e = Self {
            name: c.name.clone(),
            kind: String::new(),
            normal: None,
            offset: None,
            center: None,
            radius: None,
            half_extents: None,
            rotation: None,
            a: None,
            b: None,
            vertices: None,
            triangles: None,
            motion: c.is_moving().then(|| {
                let (translation, rotation) = (c.motion.translation.keys(), c.motion.rotation_deg.keys());
                translation.iter().zip(rotation).map(|(&(t, p), &(_, r))| (t, p.to_array(), r.to_array())).collect()
            }),
            pivot: c.is_moving().then(|| c.motion.pivot.to_array()),
            friction: c.friction,
            restitution: c.restitution,
        };
        match &c.shape {
            ColliderShape::Plane { normal, offset } => {
                (e.kind, e.normal, e.offset) = ("plane".into(), Some(normal.to_array()), Some(*offset));
            }
            ColliderShape::Sphere { center, radius } => {
                (e.kind, e.center, e.radius) = ("sphere".into(), Some(center.to_array()), Some(*radius));
            }
            ColliderShape::Box { center, half_extents, rotation } => {
                e.kind = "box".into();
                (e.center, e.half_extents) = (Some(center.to_array()), Some(half_extents.to_array()));
                e.rotation = Some(rotation.to_array());
            }
            ColliderShape::Capsule { a, b, radius } => {
                (e.kind, e.a, e.b, e.radius) =
                    ("capsule".into(), Some(a.to_array()), Some(b.to_array()), Some(*radius));
            }
            ColliderShape::Mesh(mesh) => {
                e.kind = "mesh".into();
                e.vertices = Some(mesh.vertices().iter().map(|v| v.to_array()).collect());
                e.triangles = Some(mesh.triangles().to_vec());
            }
        }
        e
    }
}

/// Where the scene came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneEntry {
    /// Absolute path of the scene file (empty for a scene built in memory).
    pub path: String,
    /// The copy kept in the bake.
    pub copy: String,
    pub sha256: String,
}

/// Command-line overrides the bake was started with (resume applies them again).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct OverridesEntry {
    pub integrator: Option<String>,
    pub substeps: Option<usize>,
    pub frames: Option<usize>,
}

/// `manifest.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Always "ressort-bake".
    pub format: String,
    pub format_version: u32,
    pub engine_version: String,
    pub scene: SceneEntry,
    pub overrides: OverridesEntry,
    pub settings: RunSettings,
    pub point_count: usize,
    pub objects: Vec<ObjectEntry>,
    #[serde(default)]
    pub colliders: Vec<ColliderEntry>,
    /// Frames the bake will have when complete (the initial state is frame 0).
    pub frames_planned: usize,
    pub frames_complete: usize,
    /// "running", "complete", "interrupted" or "failed".
    pub status: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    pub frames: Vec<FrameEntry>,
}

/// A bake in progress: the world and the folder it writes to.
pub struct Baker {
    dir: PathBuf,
    manifest: Manifest,
    world: World,
    last_report: FrameReport,
    /// Frames' files on their way to the disk, in order.
    queue: FileQueue,
}

fn frame_name(index: usize, what: &str) -> String {
    format!("frames/{index:06}.{what}.f32")
}

fn checkpoint_name(index: usize) -> String {
    format!("checkpoints/{index:06}.ckpt")
}

/// Little-endian bytes of a slice of numbers (a plain cast on little-endian machines).
fn le_bytes<T: bytemuck::Pod>(values: &[T], to_le: impl Fn(T) -> T) -> Vec<u8> {
    if cfg!(target_endian = "little") {
        bytemuck::cast_slice(values).to_vec()
    } else {
        let swapped: Vec<T> = values.iter().map(|v| to_le(*v)).collect();
        bytemuck::cast_slice(&swapped).to_vec()
    }
}

fn f32_bytes(points: &[glam::DVec3]) -> Vec<u8> {
    let values: Vec<f32> = ressort_core::flat(points).iter().map(|&c| c as f32).collect();
    le_bytes(&values, |v| f32::from_bits(v.to_bits().to_le()))
}

/// Checkpoint values, in order, as little-endian f64 words (integers and generator words by their bits,
/// so they come back exactly).
#[derive(Default)]
struct Words(Vec<f64>);

impl Words {
    fn real(&mut self, v: f64) {
        self.0.push(v);
    }
    fn count(&mut self, n: u64) {
        self.0.push(f64::from_bits(n));
    }
    fn reals(&mut self, v: &[f64]) {
        self.count(v.len() as u64);
        self.0.extend_from_slice(v);
    }
    fn simulation(&mut self, c: &SimulationCheckpoint) {
        let s = &c.stats;
        self.0.extend(c.state.encode());
        for n in [s.steps_accepted, s.steps_rejected, s.function_evaluations, s.cg_iterations] {
            self.count(n);
        }
        self.real(s.cg_relative_residual);
        self.real(s.last_dt);
        self.reals(&c.integrator);
    }
}

struct WordReader<'a> {
    words: std::slice::Iter<'a, f64>,
    path: &'a Path,
}

impl WordReader<'_> {
    fn corrupt(&self) -> BakeError {
        BakeError::NotABake { path: self.path.to_path_buf(), reason: "checkpoint is truncated".into() }
    }
    fn real(&mut self) -> Result<f64, BakeError> {
        self.words.next().copied().ok_or_else(|| self.corrupt())
    }
    fn count(&mut self) -> Result<u64, BakeError> {
        self.real().map(f64::to_bits)
    }
    fn reals(&mut self) -> Result<Vec<f64>, BakeError> {
        let n = self.count()? as usize;
        if n > self.words.len() {
            return Err(self.corrupt());
        }
        (0..n).map(|_| self.real()).collect()
    }
    fn simulation(&mut self) -> Result<SimulationCheckpoint, BakeError> {
        let state = State::decode(&mut self.words).ok_or_else(|| self.corrupt())?;
        let stats = StepReport {
            steps_accepted: self.count()?,
            steps_rejected: self.count()?,
            function_evaluations: self.count()?,
            cg_iterations: self.count()?,
            cg_relative_residual: self.real()?,
            last_dt: self.real()?,
        };
        Ok(SimulationCheckpoint { state, stats, integrator: self.reals()? })
    }
}

fn encode_checkpoint(c: &WorldCheckpoint) -> Vec<u8> {
    let mut w = Words::default();
    w.count(c.frame as u64);
    w.simulation(&c.simulation);
    w.count(c.particle_systems.len() as u64);
    for p in &c.particle_systems {
        w.simulation(&p.simulation);
        w.reals(&p.mass);
        w.count(p.ids.len() as u64);
        p.ids.iter().for_each(|&id| w.count(id));
        w.reals(&p.birth);
        w.reals(&p.death);
        p.rng.iter().for_each(|&word| w.count(word));
        w.real(p.accumulator);
        w.real(p.trail_accumulator);
        w.count(p.next_id);
        w.count(u64::from(p.burst_done));
        for n in [p.totals.born, p.totals.died, p.totals.dropped] {
            w.count(n);
        }
    }
    let mut bytes = CHECKPOINT_MAGIC.to_vec();
    bytes.extend(le_bytes(&w.0, |v| f64::from_bits(v.to_bits().to_le())));
    bytes.extend(sha256_hex(&bytes).as_bytes());
    bytes
}

fn decode_checkpoint(bytes: &[u8], path: &Path) -> Result<WorldCheckpoint, BakeError> {
    let corrupt = |reason: &str| BakeError::NotABake { path: path.to_path_buf(), reason: reason.into() };
    if bytes.len() < 8 + 64 || &bytes[..8] != CHECKPOINT_MAGIC {
        return Err(corrupt("checkpoint is truncated or of another format"));
    }
    let (body, digest) = bytes.split_at(bytes.len() - 64);
    if sha256_hex(body).as_bytes() != digest {
        return Err(corrupt("checkpoint fails its checksum"));
    }
    let values: Vec<f64> =
        body[8..].chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes"))).collect();
    let mut r = WordReader { words: values.iter(), path };
    let frame = r.count()? as usize;
    let simulation = r.simulation()?;
    let systems = r.count()? as usize;
    let mut particle_systems = Vec::new();
    for _ in 0..systems.min(values.len()) {
        let simulation = r.simulation()?;
        let mass = r.reals()?;
        let n = r.count()? as usize;
        if n > values.len() {
            return Err(r.corrupt());
        }
        let ids = (0..n).map(|_| r.count()).collect::<Result<Vec<_>, _>>()?;
        let birth = r.reals()?;
        let death = r.reals()?;
        let rng = [r.count()?, r.count()?, r.count()?, r.count()?];
        particle_systems.push(ParticleSystemCheckpoint {
            simulation,
            mass,
            ids,
            birth,
            death,
            rng,
            accumulator: r.real()?,
            trail_accumulator: r.real()?,
            next_id: r.count()?,
            burst_done: r.count()? != 0,
            totals: ParticleTotals { born: r.count()?, died: r.count()?, dropped: r.count()? },
        });
    }
    Ok(WorldCheckpoint { frame, simulation, particle_systems })
}

impl Baker {
    /// Starts a new bake of `scene` in `dir`. An existing non-empty `dir` is refused unless `force`, and
    /// even then only a previous bake (a folder with a manifest.json) is cleared.
    pub fn create(
        dir: &Path,
        scene: &ValidScene,
        scene_source: &[u8],
        scene_path: Option<&Path>,
        overrides: &Overrides,
        force: bool,
    ) -> Result<Self, BakeError> {
        if dir.exists() && fs::read_dir(dir).map_err(io_error(dir))?.next().is_some() {
            if !force {
                return Err(BakeError::Exists { path: dir.to_path_buf() });
            }
            if let Some(foreign) = first_foreign_entry(dir) {
                return Err(BakeError::NotABake {
                    path: dir.to_path_buf(),
                    reason: format!(
                        "it has no manifest.json and holds {foreign:?}, which no bake writes; refusing to delete it"
                    ),
                });
            }
            fs::remove_dir_all(dir).map_err(io_error(dir))?;
        }
        for sub in ["frames", "topology", "checkpoints"] {
            fs::create_dir_all(dir.join(sub)).map_err(io_error(dir))?;
        }
        let (world, settings) = build_world(scene, overrides).map_err(BakeError::Scene)?;
        let is_json = scene_source.iter().find(|b| !b.is_ascii_whitespace()) == Some(&b'{');
        let copy = if is_json { "scene.json" } else { "scene.toml" };
        write_atomic(&dir.join(copy), scene_source)?;
        let mut objects = Vec::new();
        for (k, o) in world.objects().iter().enumerate() {
            let springs = if o.springs.is_empty() {
                None
            } else {
                let file = format!("topology/{k}.springs.u32");
                let rest_lengths_file = format!("topology/{k}.rest_lengths.f32");
                let ends: Vec<u8> = o.springs.iter().flatten().flat_map(|&i| (i as u32).to_le_bytes()).collect();
                let rest: Vec<u8> = o.rest_lengths.iter().flat_map(|&r| (r as f32).to_le_bytes()).collect();
                write_atomic(&dir.join(&file), &ends)?;
                write_atomic(&dir.join(&rest_lengths_file), &rest)?;
                Some(SpringTopology { file, count: o.springs.len(), rest_lengths_file })
            };
            let triangles = if o.triangles.is_empty() {
                None
            } else {
                let file = format!("topology/{k}.triangles.u32");
                let indices: Vec<u32> = o.triangles.iter().flatten().map(|&i| i as u32).collect();
                write_atomic(&dir.join(&file), &le_bytes(&indices, u32::to_le))?;
                Some(TriangleTopology { file, count: o.triangles.len() })
            };
            objects.push(ObjectEntry {
                name: o.name.clone(),
                kind: o.kind.name().into(),
                first_point: o.first_particle,
                point_count: o.particle_count,
                max_particles: None,
                springs,
                triangles,
            });
        }
        let fixed_rows = world.state().particle_count();
        for p in world.particle_systems() {
            objects.push(ObjectEntry {
                name: p.name.clone(),
                kind: ObjectKind::ParticleSystem.name().into(),
                first_point: fixed_rows,
                point_count: 0,
                max_particles: Some(p.spec().max_particles),
                springs: None,
                triangles: None,
            });
        }
        let manifest = Manifest {
            format: "ressort-bake".into(),
            format_version: if world.particle_systems().is_empty() {
                BAKE_FORMAT_VERSION_WITHOUT_PARTICLES
            } else {
                BAKE_FORMAT_VERSION
            },
            engine_version: env!("CARGO_PKG_VERSION").into(),
            scene: SceneEntry {
                path: scene_path
                    .map(|p| fs::canonicalize(p).unwrap_or(p.to_path_buf()).display().to_string())
                    .unwrap_or_default(),
                copy: copy.into(),
                sha256: scene.source_hash.clone(),
            },
            overrides: OverridesEntry {
                integrator: overrides.integrator.clone(),
                substeps: overrides.substeps,
                frames: overrides.frames,
            },
            point_count: world.state().particle_count(),
            frames_planned: settings.frame_count + 1,
            settings,
            objects,
            colliders: world.colliders().iter().map(ColliderEntry::of).collect(),
            frames_complete: 0,
            status: "running".into(),
            failure: None,
            frames: Vec::new(),
        };
        let last_report = world.report(StepReport::default());
        let mut baker = Self { dir: dir.to_path_buf(), manifest, world, last_report, queue: FileQueue::default() };
        baker.write_current_frame()?;
        if baker.is_complete() {
            baker.finish("complete", None)?;
        }
        Ok(baker)
    }

    /// Continues the bake in `dir` from its last complete frame. Refuses, saying which, when the scene
    /// file, the settings or the engine version changed since the bake started.
    pub fn resume(dir: &Path) -> Result<Self, BakeError> {
        let mut manifest = read_manifest(dir)?;
        if manifest.engine_version != env!("CARGO_PKG_VERSION") {
            return Err(BakeError::Changed {
                what: format!(
                    "the bake was started by ressort {} and this is {}",
                    manifest.engine_version,
                    env!("CARGO_PKG_VERSION")
                ),
            });
        }
        if manifest.status == "complete" {
            return Err(BakeError::Changed { what: "the bake is already complete".into() });
        }
        let scene_path = PathBuf::from(&manifest.scene.path);
        let source = fs::read(&scene_path).map_err(|e| BakeError::Changed {
            what: format!("the scene file {} cannot be read ({e})", scene_path.display()),
        })?;
        if sha256_hex(&source) != manifest.scene.sha256 {
            return Err(BakeError::Changed { what: format!("the scene file {} changed", scene_path.display()) });
        }
        let scene = load_scene_file(&scene_path).map_err(BakeError::Scene)?;
        let o = &manifest.overrides;
        let overrides =
            Overrides { integrator: o.integrator.clone(), substeps: o.substeps, frames: o.frames, threads: None };
        let settings = run_settings(&scene, &overrides).map_err(BakeError::Scene)?;
        if settings != manifest.settings {
            return Err(BakeError::Changed { what: "the run settings differ from the manifest's".into() });
        }
        // Keep the frames that pass their checksum, up to the first that does not.
        let good = manifest.frames.iter().take_while(|f| frame_is_intact(dir, f)).count();
        manifest.frames.truncate(good);
        let Some(last) = manifest.frames.last().map(|f| f.index) else {
            return Err(BakeError::NotABake {
                path: dir.to_path_buf(),
                reason: "no complete frame to resume from".into(),
            });
        };
        let checkpoint_path = dir.join(checkpoint_name(last));
        let bytes = fs::read(&checkpoint_path).map_err(io_error(&checkpoint_path))?;
        let checkpoint = decode_checkpoint(&bytes, &checkpoint_path)?;
        let (mut world, _) = build_world(&scene, &overrides).map_err(BakeError::Scene)?;
        world.restore(&checkpoint).map_err(|e| BakeError::Changed { what: e.to_string() })?;
        // A run killed between writing a frame's manifest and removing the checkpoint two frames back, or
        // resumed from an earlier frame than it reached, leaves checkpoints an uninterrupted bake does not
        // have: keep only those of the last two frames.
        let keep = [checkpoint_name(last), checkpoint_name(last.saturating_sub(1))];
        if let Ok(entries) = fs::read_dir(dir.join("checkpoints")) {
            for entry in entries.flatten() {
                let name = format!("checkpoints/{}", entry.file_name().to_string_lossy());
                if !keep.contains(&name) {
                    let _ = fs::remove_file(entry.path());
                }
            }
        }
        manifest.frames_complete = manifest.frames.len();
        manifest.status = "running".into();
        manifest.failure = None;
        let last_report = world.report(StepReport::default());
        Ok(Self { dir: dir.to_path_buf(), manifest, world, last_report, queue: FileQueue::default() })
    }

    /// The world being baked.
    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn manifest(&self) -> &Manifest {
        &self.manifest
    }

    /// Report of the last frame computed.
    pub fn last_report(&self) -> &FrameReport {
        &self.last_report
    }

    /// Whether every planned frame is written.
    pub fn is_complete(&self) -> bool {
        self.manifest.frames_complete >= self.manifest.frames_planned
    }

    /// Computes and writes the next frame. On a failed step the manifest says so and keeps every good
    /// frame; nothing of the failed frame is written.
    pub fn step(&mut self) -> Result<&FrameReport, BakeError> {
        match self.world.step_frame() {
            Ok(report) => {
                self.last_report = report;
                self.write_current_frame()?;
                if self.is_complete() {
                    self.finish("complete", None)?;
                }
                Ok(&self.last_report)
            }
            Err(e) => {
                self.finish("failed", Some(e.to_string()))?;
                Err(BakeError::Step(e))
            }
        }
    }

    /// Records the final status ("complete", "interrupted", "failed"), once every frame queued is on the disk.
    pub fn finish(&mut self, status: &str, failure: Option<String>) -> Result<(), BakeError> {
        self.queue.flush()?;
        self.manifest.status = status.into();
        self.manifest.failure = failure;
        self.write_manifest()
    }

    fn manifest_bytes(&self) -> Vec<u8> {
        serde_json::to_vec_pretty(&self.manifest).expect("the manifest serialises")
    }

    fn write_manifest(&self) -> Result<(), BakeError> {
        write_atomic(&self.dir.join("manifest.json"), &self.manifest_bytes())
    }

    /// Frame file(s), then the checkpoint, then the manifest (see the module documentation), queued to be
    /// written while the next frames are computed ([`FileQueue`]).
    fn write_current_frame(&mut self) -> Result<(), BakeError> {
        let mut batch = Batch::default();
        let index = self.world.frame();
        let state = self.world.state();
        let systems = self.world.particle_systems();
        let rows = |pick: fn(&State) -> &Vec<glam::DVec3>| -> Vec<u8> {
            let mut bytes = f32_bytes(pick(state));
            for p in systems {
                bytes.extend(f32_bytes(pick(p.state())));
            }
            bytes
        };
        let positions = frame_name(index, "pos");
        let bytes = rows(|s| &s.points.x);
        let positions_sha256 = sha256_hex(&bytes);
        batch.writes.push((self.dir.join(&positions), bytes));
        let mut entry = FrameEntry {
            index,
            time: state.time,
            positions,
            positions_sha256,
            velocities: None,
            velocities_sha256: None,
            point_count: None,
            particles: Vec::new(),
            attributes: Default::default(),
        };
        if self.manifest.settings.velocities {
            let name = frame_name(index, "vel");
            let bytes = rows(|s| &s.points.v);
            entry.velocities_sha256 = Some(sha256_hex(&bytes));
            batch.writes.push((self.dir.join(&name), bytes));
            entry.velocities = Some(name);
        }
        if !systems.is_empty() {
            let mut first = state.particle_count();
            let (mut ids, mut age, mut size, mut color) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for p in systems {
                entry.particles.push(ParticleRows { object: p.name.clone(), first_point: first, point_count: p.len() });
                first += p.len();
                let a = p.attributes();
                ids.extend(a.ids);
                age.extend(a.age.iter().map(|&x| x as f32));
                size.extend(a.size.iter().map(|&x| x as f32));
                color.extend(a.color.iter().flatten().map(|&x| x as f32));
            }
            entry.point_count = Some(first);
            let f32_le = |v: f32| f32::from_bits(v.to_bits().to_le());
            let files = [
                ("ids", "u64", "uint64", le_bytes(&ids, u64::to_le)),
                ("age", "f32", "float32", le_bytes(&age, f32_le)),
                ("size", "f32", "float32", le_bytes(&size, f32_le)),
                ("color", "rgba.f32", "float32x4", le_bytes(&color, f32_le)),
            ];
            for (key, extension, dtype, bytes) in files {
                let file = format!("frames/{index:06}.{key}.{extension}");
                let sha256 = sha256_hex(&bytes);
                batch.writes.push((self.dir.join(&file), bytes));
                entry.attributes.insert(key.into(), AttributeFile { file, dtype: dtype.into(), sha256 });
            }
        }
        let checkpoint = self.world.checkpoint();
        batch.writes.push((self.dir.join(checkpoint_name(checkpoint.frame)), encode_checkpoint(&checkpoint)));
        self.manifest.frames.truncate(index);
        self.manifest.frames.push(entry);
        self.manifest.frames_complete = self.manifest.frames.len();
        batch.writes.push((self.dir.join("manifest.json"), self.manifest_bytes()));
        if index >= 2 {
            batch.removals.push(self.dir.join(checkpoint_name(index - 2)));
        }
        self.queue.push(batch)
    }
}

/// The first entry of `dir` that a bake does not write, if any (`--force` deletes only bakes, including
/// one killed before its first manifest).
fn first_foreign_entry(dir: &Path) -> Option<String> {
    const BAKE_ENTRIES: [&str; 7] =
        ["manifest.json", "report.json", "scene.toml", "scene.json", "frames", "topology", "checkpoints"];
    let entries = fs::read_dir(dir).ok()?;
    entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .find(|name| !(BAKE_ENTRIES.contains(&name.as_str()) || (name.starts_with('.') && name.ends_with(".tmp"))))
}

fn frame_is_intact(dir: &Path, frame: &FrameEntry) -> bool {
    let check = |file: &str, digest: &str| fs::read(dir.join(file)).is_ok_and(|b| sha256_hex(&b) == digest);
    check(&frame.positions, &frame.positions_sha256)
        && match (&frame.velocities, &frame.velocities_sha256) {
            (Some(f), Some(d)) => check(f, d),
            _ => true,
        }
        && frame.attributes.values().all(|a| check(&a.file, &a.sha256))
}

/// Reads and checks the manifest of the bake in `dir`.
pub fn read_manifest(dir: &Path) -> Result<Manifest, BakeError> {
    let path = dir.join("manifest.json");
    let not_a_bake = |reason: String| BakeError::NotABake { path: dir.to_path_buf(), reason };
    let bytes = fs::read(&path).map_err(|e| not_a_bake(format!("cannot read manifest.json ({e})")))?;
    let value: serde_json::Value =
        serde_json::from_slice(&bytes).map_err(|e| not_a_bake(format!("manifest.json is not valid JSON ({e})")))?;
    if value.get("format").and_then(|f| f.as_str()) != Some("ressort-bake") {
        return Err(not_a_bake("manifest.json has no \"format\": \"ressort-bake\"".into()));
    }
    let version = value.get("format_version").and_then(|v| v.as_u64()).unwrap_or(0);
    if !(1..=u64::from(BAKE_FORMAT_VERSION)).contains(&version) {
        return Err(not_a_bake(format!(
            "bake format version {version}; this build reads versions 1 to {BAKE_FORMAT_VERSION} (a newer ressort \
             wrote it?)"
        )));
    }
    serde_json::from_value(value).map_err(|e| not_a_bake(format!("manifest.json is malformed ({e})")))
}
