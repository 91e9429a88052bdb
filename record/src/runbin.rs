//! `run.bin`: every tick's full state, written as the run goes (DESIGN 5).
//!
//! ```text
//! file    = magic "CORDONRB" (8 bytes) | format version (u32 LE) | record(header) | record(tick)* | record(end)?
//! record  = length n (u32 LE) | n bytes encoded by codec.rs
//! header  = scenario TOML (model.scenario.to_toml()), name, seed, dt [s], log_every,
//!           n_ugv, n_uav, n_guard, writer ("cordon-record <version>")
//! tick    = the core's Frame (tick, t [s], phase, every UGV and UAV: pos [m], vel [m/s], alive)
//!           and Globals (phi_g, gamma, log_beta, gamma_a, log_beta_a, scaled; phase,
//!           goal_generation), min_sep_m [m], target [m], the Goals [m] (only on the first
//!           tick and whenever they change)
//! end     = ticks written, the world's Detection (agent, tick, t [s], position [m], column)
//! ```
//!
//! Each record is length-prefixed, so a run killed mid-way leaves a readable prefix:
//! [`read_run`] returns every whole tick and says where the file was cut. The end record
//! exists only when the writer was [`RunBinWriter::finish`]ed; it carries the detection
//! because a UGV detection on the very last tick needs the target's position after that
//! tick, which no tick record holds (see [`crate::detection`]).
//!
//! The writer buffers 64 KiB: a process killed with SIGKILL loses at most the last
//! few dozen ticks; the reader still returns the whole ticks before them.

use crate::codec;
use crate::error::RecordError;
use crate::output::{Recorder, TickView};
use cordon_core::frame::{Frame, Globals, Goals};
use cordon_core::metrics::Detection;
use cordon_core::model::Model;
use cordon_core::V2;
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// File name inside a run directory.
pub const RUN_BIN: &str = "run.bin";
/// The first 8 bytes of every run.bin.
pub const MAGIC: [u8; 8] = *b"CORDONRB";
/// Version of the layout above; a reader refuses any other. 2: the records are the
/// core's own types (version 1 had a mirror of them).
pub const FORMAT_VERSION: u32 = 2;
/// A record longer than this is corruption, not data (bytes).
const MAX_RECORD: usize = 256 << 20;

#[derive(Serialize, Deserialize)]
struct WireHeader {
    scenario_toml: String,
    name: String,
    seed: u64,
    dt: f64,
    log_every: u64,
    n_ugv: u32,
    n_uav: u32,
    n_guard: u32,
    writer: String,
}

/// One record after the header: the core's types as they are.
#[derive(Serialize, Deserialize)]
enum Record {
    /// frame(t), globals(t), what the world measured, and the goals when they changed.
    Tick {
        frame: Frame,
        globals: Globals,
        min_sep_m: f64,
        target: V2,
        goals: Option<Goals>,
    },
    End(End),
}

/// The header of a run.bin.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    pub version: u32,
    /// The resolved scenario (every default filled in): rebuilds the [`Model`].
    pub scenario_toml: String,
    pub name: String,
    pub seed: u64,
    /// Integration step, s.
    pub dt: f64,
    /// The run's CSV cadence, ticks.
    pub log_every: u64,
    pub n_ugv: u32,
    pub n_uav: u32,
    pub n_guard: u32,
    /// Who wrote the file ("cordon-record <version>").
    pub writer: String,
}

/// One tick as recorded: frame(t), globals(t), what the world measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Tick {
    pub frame: Frame,
    pub globals: Globals,
    /// Minimum pairwise UGV distance, m.
    pub min_sep_m: f64,
    /// Target position at t, m.
    pub target: V2,
    /// Index into [`Run::goals`] of the goals in force.
    pub goals: usize,
}

/// The end record: written by [`RunBinWriter::finish`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct End {
    /// Tick records written.
    pub ticks: u64,
    /// The world's first detection of the target.
    pub detection: Option<Detection>,
}

/// A run.bin read back.
#[derive(Debug, Clone)]
pub struct Run {
    pub header: Header,
    pub ticks: Vec<Tick>,
    /// Every distinct goal set, in the order they came into force.
    pub goals: Vec<Goals>,
    /// None when the run did not finish (killed, or the file is cut).
    pub end: Option<End>,
    /// Why the file ends early, e.g. "run.bin: truncated after tick N (M trailing bytes ignored)".
    pub truncated: Option<String>,
}

impl Run {
    /// The model rebuilt from the header's scenario TOML.
    pub fn model(&self) -> Result<Model, RecordError> {
        let s = cordon_core::scenario::parse(&self.header.scenario_toml, RUN_BIN, &self.header.name, &[])
            .map_err(|e| RecordError::Scenario(e.to_string()))?;
        Model::new(&s).map_err(|e| RecordError::Scenario(e.to_string()))
    }

    /// The goals in force on a tick.
    pub fn goals_of(&self, tick: &Tick) -> &Goals {
        &self.goals[tick.goals]
    }
}

/// Writes run.bin as the run goes; a [`Recorder`] for the runner and the world process.
pub struct RunBinWriter {
    out: BufWriter<File>,
    path: PathBuf,
    n_ugv: usize,
    n_uav: usize,
    last_goals: Option<Goals>,
    ticks: u64,
    buf: Vec<u8>,
    finished: bool,
}

impl RunBinWriter {
    /// Create `dir/run.bin` and write its header.
    pub fn create(dir: &Path, model: &Model) -> Result<Self, RecordError> {
        Self::create_at(&dir.join(RUN_BIN), model)
    }

    /// Create the file at `path` and write its header.
    pub fn create_at(path: &Path, model: &Model) -> Result<Self, RecordError> {
        let file = File::create(path).map_err(|e| RecordError::io(path, e))?;
        let s = &model.scenario;
        let header = WireHeader {
            scenario_toml: s.to_toml(),
            name: s.run.name.clone(),
            seed: s.run.seed,
            dt: s.run.dt,
            log_every: s.run.log_every,
            n_ugv: s.ugv.count,
            n_uav: s.uav.count,
            n_guard: model.partition.guard_points.len() as u32,
            writer: format!("cordon-record {}", env!("CARGO_PKG_VERSION")),
        };
        let mut w = RunBinWriter {
            out: BufWriter::with_capacity(64 << 10, file),
            path: path.to_path_buf(),
            n_ugv: model.n_ugv(),
            n_uav: model.n_uav(),
            last_goals: None,
            ticks: 0,
            buf: Vec::new(),
            finished: false,
        };
        let mut start = MAGIC.to_vec();
        start.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        w.out.write_all(&start).map_err(|e| w.io(e))?;
        w.write_record(&header)?;
        Ok(w)
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn io(&self, e: std::io::Error) -> RecordError {
        RecordError::io(&self.path, e)
    }

    fn write_record<T: Serialize>(&mut self, value: &T) -> Result<(), RecordError> {
        self.buf.clear();
        codec::encode_into(value, &mut self.buf)?;
        let n = u32::try_from(self.buf.len()).ok().filter(|&n| (n as usize) <= MAX_RECORD).ok_or_else(|| {
            RecordError::Encode {
                what: self.path.display().to_string(),
                why: format!("a record of {} bytes is too long", self.buf.len()),
            }
        })?;
        self.out.write_all(&n.to_le_bytes()).map_err(|e| self.io(e))?;
        let buf = std::mem::take(&mut self.buf);
        let r = self.out.write_all(&buf).map_err(|e| self.io(e));
        self.buf = buf;
        r
    }

    /// Write the end record (with the world's detection, `world.metrics.detection`)
    /// and flush. Later calls and later ticks are errors.
    pub fn finish(&mut self, detection: Option<&Detection>) -> Result<(), RecordError> {
        if self.finished {
            return Err(RecordError::Invalid(format!("{}: already finished", self.path.display())));
        }
        self.write_record(&Record::End(End { ticks: self.ticks, detection: detection.cloned() }))?;
        self.finished = true;
        self.out.flush().map_err(|e| self.io(e))
    }
}

impl Recorder for RunBinWriter {
    fn record(&mut self, v: &TickView) -> Result<(), RecordError> {
        if self.finished {
            return Err(RecordError::Invalid(format!("{}: a tick after finish()", self.path.display())));
        }
        let f = v.frame;
        if f.ugvs.len() != self.n_ugv || f.uavs.len() != self.n_uav {
            return Err(RecordError::Invalid(format!(
                "{}: tick {} has {} UGVs and {} UAVs, the header says {} and {}",
                self.path.display(),
                f.tick,
                f.ugvs.len(),
                f.uavs.len(),
                self.n_ugv,
                self.n_uav
            )));
        }
        let goals = if self.last_goals.as_ref() != Some(v.goals) {
            self.last_goals = Some(v.goals.clone());
            Some(v.goals.clone())
        } else {
            None
        };
        let rec =
            Record::Tick { frame: f.clone(), globals: *v.globals, min_sep_m: v.min_sep_m, target: v.target, goals };
        self.write_record(&rec)?;
        self.ticks += 1;
        Ok(())
    }
}

/// Read a run.bin. A file cut mid-way (or never finished) gives every whole tick and a
/// message in [`Run::truncated`]; a file that is not a run.bin is an error.
pub fn read_run(path: &Path) -> Result<Run, RecordError> {
    let bytes = std::fs::read(path).map_err(|e| RecordError::io(path, e))?;
    parse_run(&bytes, &path.display().to_string())
}

/// One length-prefixed record at `pos`, or how many bytes are left when none is whole.
fn next_record<'a>(bytes: &'a [u8], pos: &mut usize) -> Result<&'a [u8], usize> {
    let rest = &bytes[*pos..];
    let Some(len) = rest.get(..4) else { return Err(rest.len()) };
    let mut l = [0u8; 4];
    l.copy_from_slice(len);
    let n = u32::from_le_bytes(l) as usize;
    match rest.get(4..4 + n) {
        Some(r) if n <= MAX_RECORD => {
            *pos += 4 + n;
            Ok(r)
        }
        _ => Err(rest.len()),
    }
}

/// [`read_run`] on bytes already in memory; `name` is used in messages.
pub fn parse_run(bytes: &[u8], name: &str) -> Result<Run, RecordError> {
    let bad = |why: String| RecordError::RunBin { file: name.to_string(), why };
    if bytes.is_empty() {
        return Err(bad("empty file, not a cordon run.bin".into()));
    }
    if bytes.len() < MAGIC.len() || bytes[..MAGIC.len()] != MAGIC {
        return Err(bad(format!("not a cordon run.bin (its first bytes are not {:?})", "CORDONRB")));
    }
    let Some(vb) = bytes.get(8..12) else {
        return Err(bad("run.bin cut inside its header (format version missing)".into()));
    };
    let version = u32::from_le_bytes([vb[0], vb[1], vb[2], vb[3]]);
    if version != FORMAT_VERSION {
        return Err(bad(format!("run.bin format version {version}, this build reads version {FORMAT_VERSION} only")));
    }
    let mut pos = 12;
    let hb = next_record(bytes, &mut pos).map_err(|_| bad("run.bin cut inside its header".into()))?;
    let h: WireHeader = codec::decode(hb).map_err(|e| bad(format!("run.bin header is corrupt: {e}")))?;
    let header = Header {
        version,
        scenario_toml: h.scenario_toml,
        name: h.name,
        seed: h.seed,
        dt: h.dt,
        log_every: h.log_every,
        n_ugv: h.n_ugv,
        n_uav: h.n_uav,
        n_guard: h.n_guard,
        writer: h.writer,
    };
    let mut run = Run { header, ticks: Vec::new(), goals: Vec::new(), end: None, truncated: None };
    let after = |run: &Run| match run.ticks.last() {
        Some(t) => format!("after tick {}", t.frame.tick),
        None => "before the first tick".to_string(),
    };
    loop {
        if pos == bytes.len() && run.end.is_some() {
            return Ok(run);
        }
        if run.end.is_some() {
            let n = bytes.len() - pos;
            run.truncated = Some(format!("{name}: {n} bytes after the end record ignored"));
            return Ok(run);
        }
        let start = pos;
        let rec = match next_record(bytes, &mut pos) {
            Ok(r) => r,
            Err(left) => {
                run.truncated = Some(format!("{name}: truncated {} ({left} trailing bytes ignored)", after(&run)));
                return Ok(run);
            }
        };
        match codec::decode::<Record>(rec).and_then(|r| accept(&mut run, r)) {
            Ok(()) => {}
            Err(e) => {
                let n = bytes.len() - start;
                run.truncated =
                    Some(format!("{name}: corrupt record {} ({e}); {n} trailing bytes ignored", after(&run)));
                return Ok(run);
            }
        }
    }
}

/// Check one decoded record against the header and add it to the run.
fn accept(run: &mut Run, r: Record) -> Result<(), String> {
    match r {
        Record::Tick { frame, globals, min_sep_m, target, goals } => {
            let h = &run.header;
            if frame.ugvs.len() != h.n_ugv as usize || frame.uavs.len() != h.n_uav as usize {
                return Err(format!(
                    "{} UGVs and {} UAVs, the header says {} and {}",
                    frame.ugvs.len(),
                    frame.uavs.len(),
                    h.n_ugv,
                    h.n_uav
                ));
            }
            if let Some(g) = goals {
                run.goals.push(g);
            }
            if run.goals.is_empty() {
                return Err("the first tick carries no goals".into());
            }
            run.ticks.push(Tick { frame, globals, min_sep_m, target, goals: run.goals.len() - 1 });
        }
        Record::End(e) => run.end = Some(e),
    }
    Ok(())
}
