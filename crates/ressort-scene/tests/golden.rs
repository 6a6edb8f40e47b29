//! Golden frame hashes: every scene of `scenes/`, with its own settings (every frame) and under each of the
//! seven integrators (its first [`OTHER_INTEGRATOR_FRAMES`] frames, or fewer once [`OTHER_INTEGRATOR_STEPS`]
//! steps are taken), frame by frame, against the table in `tests/golden/frame_hashes.txt`.
//!
//! A frame's hash covers the exact f64 state of every simulation of the world (the mechanical one and each
//! particle system's, with the particles' ids) and the frame's step statistics, so any change of result, to
//! the last bit, shows here. A run that fails records the frame it failed at and its message; a
//! configuration the scene refuses records the refusal.
//!
//! A change of results is a deliberate act: re-mint the table with `make golden` (which runs this test
//! with `RESSORT_GOLDEN=update`) and say in the commit why the results changed.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ressort_core::{FrameReport, IntegratorKind, World};
use ressort_scene::{build_world, load_scene_file, Overrides};

mod common;
use common::{repo_scenes, scene_files_in};

fn table_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/frame_hashes.txt")
}

/// 64-bit FNV-1a over a stream of words.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    fn word(&mut self, w: u64) {
        for byte in w.to_le_bytes() {
            self.0 ^= u64::from(byte);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// The hash of a world after a frame: every simulation's exact state, the particles' ids, the statistics.
fn frame_hash(world: &World, report: &FrameReport) -> u64 {
    let mut h = Fnv::new();
    h.word(world.state().state_hash());
    for system in world.particle_systems() {
        h.word(system.state().state_hash());
        for &id in system.ids() {
            h.word(id);
        }
    }
    let s = &report.steps;
    for w in [s.steps_accepted, s.steps_rejected, s.function_evaluations, s.cg_iterations] {
        h.word(w);
    }
    h.word(s.cg_relative_residual.to_bits());
    h.word(s.last_dt.to_bits());
    h.0
}

/// Frames of a scene run under an integrator other than its own: enough for any change of result to show
/// (the scene's own configuration runs every frame).
const OTHER_INTEGRATOR_FRAMES: usize = 30;

/// A run under another integrator also stops after the frame in which its steps (accepted and rejected)
/// pass this many: a bound on the stiff scenes under the adaptive explicit schemes, which take steps of
/// microseconds (a soft body under step doubling: minutes a second of simulation). Step counts are the same
/// on every machine, so where a run stops is too.
const OTHER_INTEGRATOR_STEPS: u64 = 20_000;

/// The table's lines for one scene under one configuration (`default` or an integrator's name).
fn run(path: &Path, integrator: Option<IntegratorKind>) -> String {
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let label = integrator.map_or("default", IntegratorKind::name);
    let mut out = String::new();
    let scene = load_scene_file(path).unwrap_or_else(|e| panic!("{name} does not load: {e}"));
    let overrides =
        Overrides { integrator: integrator.map(|k| k.name().into()), threads: Some(1), ..Overrides::default() };
    let (mut world, settings) = match build_world(&scene, &overrides) {
        Ok(built) => built,
        Err(e) => {
            let message = e.to_string().replace('\n', " | ");
            writeln!(out, "{name} {label} refused: {message}").unwrap();
            return out;
        }
    };
    let frames =
        if integrator.is_some() { settings.frame_count.min(OTHER_INTEGRATOR_FRAMES) } else { settings.frame_count };
    let mut steps = 0;
    for frame in 1..=frames {
        match world.step_frame() {
            Ok(report) => {
                writeln!(out, "{name} {label} {frame} {:016x}", frame_hash(&world, &report)).unwrap();
                steps += report.steps.steps_accepted + report.steps.steps_rejected;
                if integrator.is_some() && steps > OTHER_INTEGRATOR_STEPS {
                    writeln!(out, "{name} {label} stopped after {steps} steps").unwrap();
                    break;
                }
            }
            Err(e) => {
                let message = e.to_string().replace('\n', " | ");
                writeln!(out, "{name} {label} {frame} failed: {message}").unwrap();
                break;
            }
        }
    }
    out
}

/// Every configuration's lines, computed on two threads, in a fixed order.
fn table() -> String {
    let mut jobs: Vec<(PathBuf, Option<IntegratorKind>)> = Vec::new();
    for path in scene_files_in(&repo_scenes()) {
        jobs.push((path.clone(), None));
        for kind in IntegratorKind::ALL {
            jobs.push((path.clone(), Some(kind)));
        }
    }
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut results: Vec<Option<String>> = vec![None; jobs.len()];
    let done = std::sync::Mutex::new(&mut results);
    std::thread::scope(|scope| {
        for _ in 0..2 {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some((path, kind)) = jobs.get(k) else { break };
                let lines = run(path, *kind);
                done.lock().unwrap()[k] = Some(lines);
            });
        }
    });
    let mut table = String::from(
        "# Frame hashes of every scene of scenes/, by configuration (`default`: the scene's own settings).\n\
         # Regenerate with `make golden`; a change of results is explained in its commit.\n",
    );
    for lines in results {
        table.push_str(&lines.expect("every job ran"));
    }
    table
}

#[test]
fn every_scene_under_every_integrator_matches_the_golden_frame_hashes() {
    let actual = table();
    let path = table_path();
    if std::env::var("RESSORT_GOLDEN").as_deref() == Ok("update") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &actual).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}; mint the table with `make golden`", path.display()));
    let differences: Vec<String> = expected
        .lines()
        .zip(actual.lines())
        .filter(|(e, a)| e != a)
        .take(20)
        .map(|(e, a)| format!("  expected {e}\n  actual   {a}"))
        .collect();
    assert!(
        differences.is_empty() && expected.lines().count() == actual.lines().count(),
        "frame hashes differ from {} ({} lines expected, {} computed); first differences:\n{}\n\
         if the change is deliberate, run `make golden` and explain it in the commit",
        path.display(),
        expected.lines().count(),
        actual.lines().count(),
        differences.join("\n")
    );
}
