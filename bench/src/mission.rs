//! `cordon-bench mission`: whole missions in process (`cordon::inproc::run`, every role
//! in one thread), one seed after another: ticks/s and wall time.

use std::fmt::Write as _;
use std::ops::RangeInclusive;
use std::path::Path;
use std::time::Instant;

use cordon::inproc;

use crate::BenchError;

/// One mission.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionRow {
    /// Its seed.
    pub seed: u64,
    /// Ticks it ran.
    pub ticks: u64,
    /// Wall time (s).
    pub wall_s: f64,
}

/// Every mission, and the wall time of them all.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionReport {
    /// One row per seed, in order.
    pub rows: Vec<MissionRow>,
    /// Wall time of all missions (s).
    pub wall_s: f64,
}

/// Flies the scenario at `path` once per seed (`set`: scenario overrides). Every
/// scenario is loaded before the first mission starts.
pub fn run(path: &Path, seeds: RangeInclusive<u64>, set: &[String]) -> Result<MissionReport, BenchError> {
    let models = seeds.map(|seed| crate::load(path, seed, set)).collect::<Result<Vec<_>, _>>()?;
    let mut rows = Vec::new();
    let start = Instant::now();
    for m in &models {
        let seed = m.scenario.run.seed;
        let t0 = Instant::now();
        let w = inproc::run(m, &mut [], |_| true).map_err(|e| BenchError::Mission { seed, detail: e.to_string() })?;
        rows.push(MissionRow { seed, ticks: w.tick(), wall_s: t0.elapsed().as_secs_f64() });
    }
    Ok(MissionReport { rows, wall_s: start.elapsed().as_secs_f64() })
}

impl MissionReport {
    /// The per-seed table and a line over all missions.
    pub fn markdown(&self) -> String {
        let mut s = String::from("| seed | ticks | wall ms | ticks/s |\n| ---: | ---: | ---: | ---: |\n");
        for r in &self.rows {
            let _ =
                writeln!(s, "| {} | {} | {:.1} | {:.0} |", r.seed, r.ticks, r.wall_s * 1e3, r.ticks as f64 / r.wall_s);
        }
        let ticks: u64 = self.rows.iter().map(|r| r.ticks).sum();
        let _ = writeln!(
            s,
            "{} missions, {ticks} ticks in {:.3} s: {:.0} ticks/s, {:.1} ms per mission (1 core, in process)",
            self.rows.len(),
            self.wall_s,
            ticks as f64 / self.wall_s,
            self.wall_s * 1e3 / self.rows.len().max(1) as f64
        );
        s
    }
}
