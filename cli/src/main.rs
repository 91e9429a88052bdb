//! `cordon`: run the switched UGV–UAV search (see `cordon --help`).

use clap::{Parser, Subcommand};
use cordon_core::model::Model;
use cordon_runner::{inproc, launch, load};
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
        /// Multi-process wake-up strategy: futex (fast) or events (iceoryx2 events, naive).
        #[arg(long, default_value = "futex")]
        strategy: String,
        /// Override a scenario key: section.key=value (TOML value syntax). Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Many seeds in process on every core: per-seed rows (CSV), aggregate (JSON) and a
    /// markdown table on stdout.
    Sweep {
        scenario: PathBuf,
        /// Seeds, inclusive: A..B.
        #[arg(long, default_value = "1..20")]
        seeds: String,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Worker threads [default: every core].
        #[arg(long)]
        jobs: Option<usize>,
        /// Output directory [default: runs/sweep-<name>/].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Benchmarks (release build): `mission` flies whole missions in process.
    Bench {
        #[command(subcommand)]
        what: BenchCmd,
    },
    /// Validate a scenario and print its derived layout.
    Check {
        scenario: PathBuf,
        /// RNG seed (overrides run.seed).
        #[arg(long)]
        seed: Option<u64>,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Also write the complete effective scenario (every default filled in) here.
        #[arg(long, value_name = "FILE")]
        resolved: Option<PathBuf>,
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
        Cmd::Run { scenario, seed, out, inproc, strategy, set } => run(&scenario, seed, out, inproc, &strategy, set),
        Cmd::Check { scenario, seed, set, resolved } => check(&scenario, seed, &set, resolved.as_deref()),
        Cmd::Sweep { scenario, seeds, set, jobs, out } => sweep(&scenario, &seeds, set, jobs, out),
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

fn run(
    path: &Path,
    seed: Option<u64>,
    out: Option<PathBuf>,
    inproc: bool,
    strategy: &str,
    set: Vec<String>,
) -> Result<(), Failure> {
    let model = model(path, seed, set)?;
    let s = &model.scenario;
    let dir = out.unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-s{}", s.run.name, s.run.seed)));
    if !inproc {
        return run_multiprocess(&model, &dir, strategy);
    }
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

fn run_multiprocess(model: &Model, dir: &Path, strategy: &str) -> Result<(), Failure> {
    let strategy = strategy.parse().map_err(|e: cordon_bus::BusError| Failure::Input(format!("--strategy: {e}")))?;
    let bin_dir = std::env::current_exe()
        .ok()
        .and_then(|p| p.parent().map(Path::to_path_buf))
        .ok_or_else(|| Failure::Run("cannot locate the cordon binaries".into()))?;
    let opts = launch::LaunchOpts {
        bin_dir,
        out: dir.to_path_buf(),
        run_id: launch::default_run_id(model),
        strategy,
        grace: std::time::Duration::from_secs(2),
    };
    launch::launch(model, &opts).map_err(Failure::Run)?;
    let text =
        std::fs::read_to_string(dir.join("summary.json")).map_err(|e| Failure::Run(format!("summary.json: {e}")))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| Failure::Run(format!("summary.json: {e}")))?;
    println!(
        "{}-s{}: {} processes, tick latency p50 {:.0} us p99 {:.0} us; go {}, {} columns swept, target {}; wrote {}",
        model.scenario.run.name,
        model.scenario.run.seed,
        v["processes"],
        v["tick_latency_us"]["p50"].as_f64().unwrap_or(f64::NAN),
        v["tick_latency_us"]["p99"].as_f64().unwrap_or(f64::NAN),
        opt(v["go_time_s"].as_f64()),
        v["columns_swept"],
        if v["target"]["detected"].as_bool() == Some(true) {
            format!("found by {}", v["target"]["by"])
        } else {
            "not found".into()
        },
        dir.display()
    );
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

fn check(path: &Path, seed: Option<u64>, set: &[String], resolved: Option<&Path>) -> Result<(), Failure> {
    let m = model(path, seed, set.to_vec())?;
    if let Some(r) = resolved {
        cordon_world::output::write_atomic(r, m.scenario.to_toml().as_bytes()).map_err(Failure::Run)?;
    }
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
    println!("  run dir         runs/{}-s{}", s.run.name, s.run.seed);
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

fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    let style = indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} {elapsed}<{eta}")
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    pb.set_style(style.progress_chars("=> "));
    pb.set_message(what.to_string());
    pb
}

fn sweep(path: &Path, seeds: &str, set: Vec<String>, jobs: Option<usize>, out: Option<PathBuf>) -> Result<(), Failure> {
    use cordon_runner::sweep as sw;
    let range = parse_seeds(seeds)?;
    let m = model(path, None, set)?;
    let seeds: Vec<u64> = range.collect();
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let dir = out.unwrap_or_else(|| PathBuf::from("runs").join(format!("sweep-{}", m.scenario.run.name)));
    std::fs::create_dir_all(&dir).map_err(|e| Failure::Run(format!("{}: {e}", dir.display())))?;
    let pb = progress_bar(seeds.len() as u64, "seeds");
    let start = Instant::now();
    let rows = sw::run(&m, &seeds, jobs, &|n| pb.set_position(n as u64)).map_err(Failure::Run)?;
    pb.finish_and_clear();
    let mut csv = String::from(sw::CSV_HEADER);
    csv.push('\n');
    for r in &rows {
        csv.push_str(&r.csv());
        csv.push('\n');
    }
    cordon_world::output::write_atomic(&dir.join("seeds.csv"), csv.as_bytes()).map_err(Failure::Run)?;
    let agg = sw::aggregate(&rows);
    let json = serde_json::to_string_pretty(&agg).map_err(|e| Failure::Run(e.to_string()))?;
    cordon_world::output::write_atomic(&dir.join("aggregate.json"), json.as_bytes()).map_err(Failure::Run)?;
    let (head, row) = sw::markdown(&m.scenario.run.name, &agg);
    println!("{head}\n{row}");
    eprintln!(
        "{} seeds on {jobs} threads in {:.2} s; wrote {}/seeds.csv and aggregate.json",
        rows.len(),
        start.elapsed().as_secs_f64(),
        dir.display()
    );
    Ok(())
}
