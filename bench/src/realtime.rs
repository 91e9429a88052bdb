//! `cordon bench realtime`: the scenario's mission as real processes on the wall clock
//! (`cordon run --clock real --speed S`, docs/realtime.md) at rising speed-ups, beside
//! the lockstep run: the mission's outcome and the command ages, one row per speed,
//! until the mission fails. The headline is the largest speed at which it succeeds.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use cordon_record::output::Summary;

use crate::BenchError;

/// What to measure.
#[derive(Debug, Clone)]
pub struct RealtimeConfig {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Its seed.
    pub seed: u64,
    /// The speed-ups, in the order run.
    pub speeds: Vec<f64>,
    /// `--stale-ticks` of every run.
    pub stale_ticks: u64,
    /// Go on after the first failed speed.
    pub all: bool,
    /// `--set` overrides.
    pub set: Vec<String>,
}

/// One run's outcome.
#[derive(Debug, Clone)]
pub struct Row {
    /// None: the lockstep run.
    pub speed: Option<f64>,
    /// Wall time of the whole `cordon run`, s.
    pub wall_s: f64,
    /// The run's summary.
    pub summary: Summary,
}

impl Row {
    /// The world kept its schedule: simulated time ran at least 95 % of the speed asked
    /// for (always, in lockstep).
    pub fn on_schedule(&self) -> bool {
        self.summary.realtime.as_ref().is_none_or(|r| r.achieved_speed >= 0.95 * r.speed)
    }

    /// The mission succeeded at its speed: the world kept its schedule, the go came, no
    /// shell was breached, every column was swept with at least 99 % coverage, the target
    /// was found.
    pub fn success(&self) -> bool {
        let s = &self.summary;
        self.on_schedule()
            && s.go_time_s.is_some()
            && s.shell_breaches == 0
            && s.columns_swept as usize == s.coverage.len()
            && s.coverage.iter().all(|&c| c >= 0.99)
            && s.target.detected
    }
}

/// Every row, the lockstep first.
#[derive(Debug, Clone)]
pub struct RealtimeReport {
    /// The lockstep run, then one per speed run.
    pub rows: Vec<Row>,
}

fn one(bin: &Path, c: &RealtimeConfig, dir: &Path, speed: Option<f64>) -> Result<Row, BenchError> {
    let mut cmd = Command::new(bin.join("cordon"));
    cmd.arg("run").arg(&c.scenario).args(["--seed", &c.seed.to_string(), "--force", "--out"]).arg(dir);
    if let Some(s) = speed {
        cmd.args(["--clock", "real", "--speed", &s.to_string(), "--stale-ticks", &c.stale_ticks.to_string()]);
    }
    for s in &c.set {
        cmd.arg("--set").arg(s);
    }
    let t = Instant::now();
    let out = cmd.output().map_err(|e| BenchError::io("start cordon run", &e))?;
    let wall_s = t.elapsed().as_secs_f64();
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let last = err.lines().rfind(|l| l.starts_with("error")).unwrap_or("see its stderr").to_string();
        let what = if speed.is_some() { "real-clock" } else { "lockstep" };
        return Err(BenchError::Launch { strategy: what, detail: format!("{}: {last}", out.status) });
    }
    let summary =
        Summary::read(dir).map_err(|e| BenchError::Io { op: "read summary".into(), detail: e.to_string() })?;
    Ok(Row { speed, wall_s, summary })
}

/// Runs the lockstep, then the speeds in order (stopping after the first failure
/// unless `all`).
pub fn run(c: &RealtimeConfig) -> Result<RealtimeReport, BenchError> {
    if c.speeds.is_empty() {
        return Err(BenchError::Arg { arg: "--speeds", value: String::new(), detail: "no speed".into() });
    }
    let bin = crate::paper::bin_dir()?;
    let dir = std::env::temp_dir().join(format!("cordon-bench-realtime-{}", std::process::id()));
    let mut rows = vec![one(&bin, c, &dir, None)?];
    eprintln!("lockstep: {:.1} s", rows[0].wall_s);
    for &s in &c.speeds {
        let row = one(&bin, c, &dir, Some(s))?;
        let ok = row.success();
        eprintln!("x{s}: {:.1} s, {}", row.wall_s, if ok { "succeeded" } else { "failed" });
        rows.push(row);
        if !ok && !c.all {
            break;
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(RealtimeReport { rows })
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("never".into(), |x| format!("{x:.digits$}"))
}

impl RealtimeReport {
    /// The largest speed at which the mission succeeded (the first failure ends the
    /// count).
    pub fn headline(&self) -> Option<f64> {
        self.rows.iter().skip(1).take_while(|r| r.success()).filter_map(|r| r.speed).last()
    }

    /// The markdown table, then the headline.
    pub fn markdown(&self) -> String {
        let mut s = String::from(
            "| clock | wall s | achieved x | on schedule | late ticks | go s | go/bound | breaches | min sep m | coverage min | target | \
             age p50 ticks | age p99 ticks | age p99 ms | stale vehicle-ticks | stale vehicles | outcome |\n",
        );
        s.push_str(&"| --- ".repeat(17));
        s.push_str("|\n");
        for r in &self.rows {
            let m = &r.summary;
            let rt = m.realtime.as_ref();
            let ratio = m.go_time_s.zip(m.go_time_lower_bound_s).map(|(g, b)| g / b);
            let cov = m.coverage.iter().copied().fold(f64::INFINITY, f64::min);
            let cell = |f: &dyn Fn(&cordon_record::realtime::RealtimeSummary) -> String| rt.map_or("-".into(), f);
            s.push_str(&format!(
                "| {} | {:.1} | {} | {} | {} | {} | {} | {} | {:.1} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                r.speed.map_or("lockstep".into(), |x| format!("real x{x}")),
                r.wall_s,
                cell(&|t| format!("{:.2}", t.achieved_speed)),
                if r.on_schedule() { "yes" } else { "no" },
                cell(&|t| t.late_ticks.to_string()),
                opt(m.go_time_s, 1),
                opt(ratio, 3),
                m.shell_breaches,
                m.min_ugv_separation_m,
                if cov.is_finite() { format!("{:.2} %", cov * 100.0) } else { "-".into() },
                if m.target.detected { m.target.by.clone().unwrap_or_default() } else { "not found".into() },
                cell(&|t| format!("{:.0}", t.age_ticks.p50)),
                cell(&|t| format!("{:.0}", t.age_ticks.p99)),
                cell(&|t| format!("{:.1}", t.age_us.p99 / 1e3)),
                cell(&|t| t.stale.to_string()),
                cell(&|t| t.stale_vehicles.to_string()),
                if r.success() { "ok" } else { "FAILED" },
            ));
        }
        match self.headline() {
            Some(x) => s.push_str(&format!(
                "\nThe mission succeeds, with the world on schedule, up to x{x} on the wall clock.\n"
            )),
            None => s.push_str("\nThe mission failed at every speed tried.\n"),
        }
        s
    }
}
