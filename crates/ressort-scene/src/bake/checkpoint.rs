//! The checkpoint codec: a world's exact state and integrator values, as little-endian f64 words with a
//! magic number in front and a SHA-256 behind, so a resumed bake continues bit for bit.

use std::path::Path;

use ressort_core::particles::{ParticleSystemCheckpoint, ParticleTotals};
use ressort_core::{SimulationCheckpoint, State, StepReport, WorldCheckpoint};

use super::{le_bytes, BakeError};
use crate::parse::sha256_hex;

const CHECKPOINT_MAGIC: &[u8; 8] = b"RSCKPT03";

/// The checkpoint file of frame `index`, relative to the bake's folder.
pub(crate) fn checkpoint_name(index: usize) -> String {
    format!("checkpoints/{index:06}.ckpt")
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

pub(crate) fn encode_checkpoint(c: &WorldCheckpoint) -> Vec<u8> {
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
    w.reals(&c.rigid_contacts);
    let mut bytes = CHECKPOINT_MAGIC.to_vec();
    bytes.extend(le_bytes(&w.0, |v| f64::from_bits(v.to_bits().to_le())));
    bytes.extend(sha256_hex(&bytes).as_bytes());
    bytes
}

pub(crate) fn decode_checkpoint(bytes: &[u8], path: &Path) -> Result<WorldCheckpoint, BakeError> {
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
    let rigid_contacts = r.reals()?;
    Ok(WorldCheckpoint { frame, simulation, particle_systems, rigid_contacts })
}
