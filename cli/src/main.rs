//! `cordon`: run the switched UGV–UAV search (see `cordon --help`).

use clap::{Parser, Subcommand};
use cordon_runner::{inproc, load};
use cordon_core::model::Model;
use cordon_world::output::{write_resolved, CsvLog, Summary};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(name = "cordon", version, about = "Switched UGV-UAV cooperative search for a moving target")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Fly a scenario's whole mission and write the run directory.
    Run {
        /// Scenario file (TOML, see README "Scenario keys").
        scenario: PathBuf,
        /// RNG seed (overrides run.seed).
        #[arg(long)]
        seed: Option<u64>,
        /// Output directory [default: runs/<name>-s<seed>/].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run world, coordinator and agents in this one process.
        #[arg(long)]
        inproc: bool,
        /// Override a scenario key: section.key=value (TOML value syntax). Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Benchmarks (release build): `mission` flies whole missions in process.
    Bench {
        #[command(subcommand)]
        what: BenchCmd,
    },
    /// Validate a scenario and print its derived layout.
    Check {
        scenario: PathBuf,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

#[derive(Subcommand)]
enum BenchCmd {
    /// Whole in-process missions, one after another on one core: ticks/s and wall time.
    Mission {
        #[arg(default_value = "scenarios/paper.toml")]
        scenario: PathBuf,
        /// Seeds, inclusive: A..B.
        #[arg(long, default_value = "1..20")]
        seeds: String,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

/// Exit code 2: bad input (scenario, arguments); 1: the run failed.
enum Failure {
    Input(String),
    Run(String),
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let r = match cli.cmd {
        Cmd::Run { scenario, seed, out, inproc, set } => run(&scenario, seed, out, inproc, set),
        Cmd::Check { scenario, set } => check(&scenario, &set),
        Cmd::Bench { what: BenchCmd::Mission { scenario, seeds, set } } => bench_mission(&scenario, &seeds, set),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
        Err(Failure::Run(m)) => {
            eprintln!("error: {m}");
            ExitCode::from(1)
        }
    }
}

fn model(path: &Path, seed: Option<u64>, mut set: Vec<String>) -> Result<Model, Failure> {
    if let Some(s) = seed {
        set.push(format!("run.seed={s}"));
    }
    load::load(path, &set).map_err(|e| Failure::Input(e.to_string()))
}

fn run(path: &Path, seed: Option<u64>, out: Option<PathBuf>, inproc: bool, set: Vec<String>) -> Result<(), Failure> {
    let model = model(path, seed, set)?;
    if !inproc {
        return Err(Failure::Input("multi-process runs are not built yet: pass --inproc".into()));
    }
    let s = &model.scenario;
    let dir = out.unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-s{}", s.run.name, s.run.seed)));
    std::fs::create_dir_all(&dir).map_err(|e| Failure::Run(format!("{}: {e}", dir.display())))?;
    write_resolved(&dir, &model).map_err(Failure::Run)?;
    let mut log = CsvLog::create(&dir, s.run.log_every).map_err(Failure::Run)?;
    let start = Instant::now();
    let world = inproc::run(&model, &mut [&mut log], |_| {}).map_err(Failure::Run)?;
    log.finish().map_err(Failure::Run)?;
    let summary = Summary::new(&model, &world.metrics, "inproc", start.elapsed().as_secs_f64());
    summary.write(&dir).map_err(Failure::Run)?;
    println!("{}", one_line(&summary, &dir));
    Ok(())
}

fn opt(v: Option<f64>) -> String {
    v.map_or("never".into(), |x| format!("{x:.1} s"))
}

fn one_line(s: &Summary, dir: &Path) -> String {
    let found = match (&s.target.by, s.target.time_s) {
        (Some(by), Some(t)) => format!("target found by {by} {} at {t:.1} s", s.target.agent.unwrap_or(0)),
        _ => "target not found".into(),
    };
    format!(
        "{}-s{}: go {} (lower bound {}), {} columns swept by {}, {}; min separation {:.1} m, {} breaches; wrote {}",
        s.scenario,
        s.seed,
        opt(s.go_time_s),
        opt(s.go_time_lower_bound_s),
        s.columns_swept,
        opt(s.sweep_end_time_s),
        found,
        s.min_ugv_separation_m,
        s.shell_breaches,
        dir.display()
    )
}

fn check(path: &Path, set: &[String]) -> Result<(), Failure> {
    let m = model(path, None, set.to_vec())?;
    let s = &m.scenario;
    let p = &m.partition;
    let points = p.guard_points.len();
    println!("{}: ok", path.display());
    println!("  area            {:.0} m x {:.0} m, {:?} layout", p.area.width(), p.area.height(), s.area.layout);
    println!(
        "  columns         {} of {:.1} m (centrelines x = {})",
        p.columns.len(),
        p.column_width(),
        m.switching.columns.iter().map(|c| format!("{:.1}", c.centre_x)).collect::<Vec<_>>().join(", ")
    );
    println!("  guard points    {points} (fenced edges: {})", p.edges.len());
    println!("  UGVs            {} ({} spare)", s.ugv.count, s.ugv.count as usize - points);
    println!(
        "  UAVs            {}, strip {:.1} m ({} x {:.1} m footprint), formation spacing {:.1} m",
        s.uav.count,
        s.uav.count as f64 * s.uav.footprint_width,
        s.uav.count,
        s.uav.footprint_width,
        s.uav.formation_spacing
    );
    println!("  nav             {:?}, assignment {:?}", s.comm.nav, s.ugv.assignment);
    Ok(())
}

/// `A..B` (inclusive) or a single seed.
fn parse_seeds(s: &str) -> Result<std::ops::RangeInclusive<u64>, Failure> {
    let bad = || Failure::Input(format!("--seeds {s:?}: expected A..B with A <= B, or one seed"));
    let (a, b) = s.split_once("..").unwrap_or((s, s));
    let a: u64 = a.trim().parse().map_err(|_| bad())?;
    let b: u64 = b.trim().parse().map_err(|_| bad())?;
    if a > b {
        return Err(bad());
    }
    Ok(a..=b)
}

fn bench_mission(path: &Path, seeds: &str, set: Vec<String>) -> Result<(), Failure> {
    let seeds = parse_seeds(seeds)?;
    let mut models = Vec::new();
    for seed in seeds.clone() {
        models.push(model(path, Some(seed), set.clone())?);
    }
    let mut ticks = 0u64;
    let mut rows = Vec::new();
    let start = Instant::now();
    for m in &models {
        let t0 = Instant::now();
        let w = inproc::run(m, &mut [], |_| {}).map_err(Failure::Run)?;
        ticks += w.tick();
        rows.push((m.scenario.run.seed, w.tick(), t0.elapsed().as_secs_f64()));
    }
    let wall = start.elapsed().as_secs_f64();
    println!("| seed | ticks | wall ms | ticks/s |");
    println!("| ---: | ---: | ---: | ---: |");
    for (seed, t, w) in &rows {
        println!("| {seed} | {t} | {:.1} | {:.0} |", w * 1e3, *t as f64 / w);
    }
    println!(
        "{} missions, {ticks} ticks in {wall:.3} s: {:.0} ticks/s, {:.1} ms per mission (1 core, in process)",
        rows.len(),
        ticks as f64 / wall,
        wall * 1e3 / rows.len() as f64
    );
    Ok(())
}
