//! `cordon`: run the switched UGV–UAV search (see `cordon --help`).

use clap::{Parser, Subcommand};
use cordon_core::model::Model;
use cordon_record::output::{write_resolved, CsvLog, Summary};
use cordon_runner::{inproc, launch, load};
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
        /// How long the world waits for a silent agent before it is lost as hung, ms.
        #[arg(long, default_value_t = 2000)]
        tick_deadline_ms: u64,
        /// How long the world waits for every process to come up, s.
        #[arg(long, default_value_t = 60)]
        ready_timeout_s: u64,
        /// Test hook: run a misbehaving agent in place of one (KIND:ID:MODE[:ARG]).
        #[arg(long, hide = true)]
        zoo: Vec<String>,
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
    /// Remove whatever crashed runs left in /dev/shm and /tmp/iceoryx2 (runs whose
    /// processes are all gone; a live run is never touched).
    Clean,
    /// Redraw the figures of a run directory (into RUN_DIR/figures/).
    Plot { run_dir: PathBuf },
    /// Rebuild the CSVs (--format csv) or write an MCAP file for Foxglove (--format mcap)
    /// from RUN_DIR/run.bin.
    Export {
        run_dir: PathBuf,
        #[arg(long, value_enum)]
        format: ExportFormat,
        /// CSV: one row every N ticks [default: the run's log_every].
        #[arg(long)]
        every: Option<u64>,
        /// CSV: output directory [default: RUN_DIR/export]; MCAP: output file
        /// [default: RUN_DIR/run.mcap].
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

#[derive(Clone, Copy, clap::ValueEnum)]
enum ExportFormat {
    Csv,
    Mcap,
}

#[derive(Subcommand)]
enum BenchCmd {
    /// Multi-process lockstep tick latency for N agent processes (dummy math), both wake
    /// strategies, broken into hops, beside the ping-pong floor: CSV + markdown table.
    Latency {
        /// Agent counts.
        #[arg(long, default_value = "8,41,128,512")]
        agents: String,
        /// Measured ticks per row [default: 5000 for N <= 64, 2000 <= 256, else 1000].
        #[arg(long)]
        ticks: Option<u64>,
        /// CSV output [default: runs/bench/latency.csv].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The paper scenario as 43 real processes with the real math: tick latency of the
    /// futex design and of the naive events design, the in-process tick cost and the
    /// iceoryx2 ping-pong floor, all in one run.
    Paper {
        #[arg(default_value = "scenarios/paper.toml")]
        scenario: PathBuf,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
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

/// Exit code 2: bad input (scenario, arguments); 1: the run failed; 130: stopped by
/// SIGINT / SIGTERM (the files are complete up to the last tick).
enum Failure {
    Input(String),
    Run(String),
    Interrupted,
}

fn main() -> ExitCode {
    // `cordon bench latency` starts this binary again as its child processes.
    if let Some(c) = cordon_bus::latency::maybe_child() {
        return c;
    }
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let r = match cli.cmd {
        Cmd::Run { scenario, seed, out, inproc, strategy, tick_deadline_ms, ready_timeout_s, zoo, set } => {
            let world_args = vec![
                "--tick-deadline-ms".to_string(),
                tick_deadline_ms.to_string(),
                "--ready-timeout-s".to_string(),
                ready_timeout_s.to_string(),
            ];
            run(&scenario, seed, out, inproc, &strategy, set, &zoo, world_args)
        }
        Cmd::Check { scenario, seed, set, resolved } => check(&scenario, seed, &set, resolved.as_deref()),
        Cmd::Plot { run_dir } => plot(&run_dir),
        Cmd::Clean => clean(),
        Cmd::Export { run_dir, format, every, out } => export(&run_dir, format, every, out),
        Cmd::Sweep { scenario, seeds, set, jobs, out } => sweep(&scenario, &seeds, set, jobs, out),
        Cmd::Bench { what: BenchCmd::Mission { scenario, seeds, set } } => bench_mission(&scenario, &seeds, set),
        Cmd::Bench { what: BenchCmd::Latency { agents, ticks, out } } => bench_latency(&agents, ticks, out),
        Cmd::Bench { what: BenchCmd::Paper { scenario, seed, set } } => bench_paper(&scenario, seed, set),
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
        Err(Failure::Interrupted) => {
            eprintln!("interrupted: the run directory is complete up to the last tick");
            ExitCode::from(130)
        }
    }
}

fn model(path: &Path, seed: Option<u64>, mut set: Vec<String>) -> Result<Model, Failure> {
    if let Some(s) = seed {
        set.push(format!("run.seed={s}"));
    }
    load::load(path, &set).map_err(|e| Failure::Input(e.to_string()))
}

#[allow(clippy::too_many_arguments)]
fn run(
    path: &Path,
    seed: Option<u64>,
    out: Option<PathBuf>,
    inproc: bool,
    strategy: &str,
    set: Vec<String>,
    zoo: &[String],
    world_args: Vec<String>,
) -> Result<(), Failure> {
    let model = model(path, seed, set)?;
    let s = &model.scenario;
    let dir = out.unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-s{}", s.run.name, s.run.seed)));
    if !inproc {
        return run_multiprocess(&model, &dir, strategy, zoo, world_args);
    }
    std::fs::create_dir_all(&dir).map_err(|e| Failure::Run(format!("{}: {e}", dir.display())))?;
    write_resolved(&dir, &model).map_err(Failure::Run)?;
    let mut log = CsvLog::create(&dir, s.run.log_every).map_err(Failure::Run)?;
    let mut bin = cordon_record::RunBinWriter::create(&dir, &model).map_err(Failure::Run)?;
    let start = Instant::now();
    let max_ticks = (s.run.max_time / s.run.dt).ceil() as u64;
    let pb = progress_bar(max_ticks, &format!("{}-s{}", s.run.name, s.run.seed));
    cordon_runner::signals::install();
    let world = inproc::run(&model, &mut [&mut log, &mut bin], |w| {
        if w.tick() % 200 == 0 {
            pb.set_position(w.tick());
        }
        !cordon_runner::signals::stop_requested()
    })
    .map_err(Failure::Run)?;
    let interrupted = cordon_runner::signals::stop_requested();
    pb.finish_and_clear();
    log.finish().map_err(Failure::Run)?;
    bin.finish(world.metrics.detection.as_ref()).map_err(Failure::Run)?;
    let mut summary =
        Summary::new(&model, &world.metrics, &world.fence_gaps(), "inproc", start.elapsed().as_secs_f64());
    summary.interrupted = interrupted;
    summary.write(&dir).map_err(Failure::Run)?;
    figures(&dir);
    println!("{}", one_line(&summary, &dir));
    if interrupted {
        return Err(Failure::Interrupted);
    }
    Ok(())
}

/// `KIND:ID:MODE[:ARG]` (test hook) -> (kind, id, "--mode MODE [--arg ARG]").
fn parse_zoo(z: &str) -> Option<(String, usize, String)> {
    let mut it = z.splitn(4, ':');
    let (kind, id, mode) = (it.next()?, it.next()?.parse().ok()?, it.next()?);
    let arg = it.next().map(|a| format!(" --arg {a}")).unwrap_or_default();
    Some((kind.to_string(), id, format!("--mode {mode}{arg}")))
}

fn run_multiprocess(
    model: &Model,
    dir: &Path,
    strategy: &str,
    zoo: &[String],
    world_args: Vec<String>,
) -> Result<(), Failure> {
    for z in zoo {
        if parse_zoo(z).is_none() {
            return Err(Failure::Input(format!("--zoo {z:?}: expected KIND:ID:MODE[:ARG]")));
        }
    }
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
        zoo: zoo.iter().filter_map(|z| parse_zoo(z)).collect(),
        world_args,
    };
    if let Err(e) = launch::launch(model, &opts) {
        if e == launch::Interrupted.to_string() {
            return Err(Failure::Interrupted);
        }
        return Err(Failure::Run(e));
    }
    figures(dir);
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
            format!("found by {}", v["target"]["by"].as_str().unwrap_or("?"))
        } else {
            "not found".into()
        },
        dir.display()
    );
    Ok(())
}

/// Draw the run's figures; a plotting problem is a warning, never a failed run.
fn figures(dir: &Path) {
    if let Err(e) = cordon_record::plot_run(dir) {
        eprintln!("warning: figures: {e}");
    }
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
        cordon_record::output::write_atomic(r, m.scenario.to_toml().as_bytes()).map_err(Failure::Run)?;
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
        let w = inproc::run(m, &mut [], |_| true).map_err(Failure::Run)?;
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
    cordon_record::output::write_atomic(&dir.join("seeds.csv"), csv.as_bytes()).map_err(Failure::Run)?;
    let agg = sw::aggregate(&rows);
    let json = serde_json::to_string_pretty(&agg).map_err(|e| Failure::Run(e.to_string()))?;
    cordon_record::output::write_atomic(&dir.join("aggregate.json"), json.as_bytes()).map_err(Failure::Run)?;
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

fn plot(dir: &Path) -> Result<(), Failure> {
    if !dir.join("run.bin").exists() {
        return Err(Failure::Input(format!("{}: no run.bin here (not a run directory?)", dir.display())));
    }
    let files = cordon_record::plot_run(dir).map_err(Failure::Run)?;
    for f in files {
        println!("{}", f.display());
    }
    Ok(())
}

fn export(dir: &Path, format: ExportFormat, every: Option<u64>, out: Option<PathBuf>) -> Result<(), Failure> {
    if !dir.join("run.bin").exists() {
        return Err(Failure::Input(format!("{}: no run.bin here (not a run directory?)", dir.display())));
    }
    if every == Some(0) {
        return Err(Failure::Input("--every: allowed >= 1 tick".into()));
    }
    let done = match format {
        ExportFormat::Csv => {
            let out = out.unwrap_or_else(|| dir.join("export"));
            std::fs::create_dir_all(&out).map_err(|e| Failure::Run(format!("{}: {e}", out.display())))?;
            cordon_record::export_csv(dir, every, &out)
        }
        ExportFormat::Mcap => cordon_record::export_mcap(dir, &out.unwrap_or_else(|| dir.join("run.mcap"))),
    }
    .map_err(Failure::Run)?;
    if let Some(t) = &done.truncated {
        eprintln!("warning: {t}");
    }
    for f in done.files {
        println!("{}", f.display());
    }
    Ok(())
}

/// Run ids that have files in /dev/shm or /tmp/iceoryx2 (names `cordon.RUN.*`).
fn stale_run_ids() -> Vec<String> {
    let mut ids = std::collections::BTreeSet::new();
    let mut dirs = vec![PathBuf::from(cordon_bus::SHM_DIR), PathBuf::from("/tmp/iceoryx2")];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p.clone());
            }
            let name = e.file_name().to_string_lossy().to_string();
            if let Some(rest) = name.strip_prefix("cordon.") {
                if let Some((run, _)) = rest.split_once('.') {
                    ids.insert(run.to_string());
                }
            }
        }
    }
    ids.into_iter().collect()
}

fn clean() -> Result<(), Failure> {
    let mut removed = 0;
    for id in stale_run_ids() {
        let Ok(run) = cordon_bus::RunId::new(&id) else { continue };
        match cordon_bus::remove_run(&run) {
            Ok(r) => {
                removed += 1;
                println!(
                    "removed run {id}: {} dead nodes, {} services, {} files",
                    r.dead_nodes.len(),
                    r.services_removed.len(),
                    r.swept.len() + usize::from(r.tick_page_removed)
                );
            }
            Err(e) => println!("kept run {id}: {e}"),
        }
    }
    if removed == 0 {
        println!("nothing to clean");
    }
    Ok(())
}

fn bench_latency(agents: &str, ticks: Option<u64>, out: Option<PathBuf>) -> Result<(), Failure> {
    use cordon_bus::latency;
    let agents = latency::parse_agents(agents).map_err(|e| Failure::Input(format!("--agents: {e}")))?;
    let cfg = latency::LatencyConfig { agents, ticks, progress: true, ..Default::default() };
    let rep = latency::run(&cfg).map_err(|e| Failure::Run(e.to_string()))?;
    print!("{}", rep.markdown());
    let out = out.unwrap_or_else(|| PathBuf::from("runs/bench/latency.csv"));
    if let Some(d) = out.parent() {
        std::fs::create_dir_all(d).map_err(|e| Failure::Run(format!("{}: {e}", d.display())))?;
    }
    rep.write_csv(&out).map_err(|e| Failure::Run(format!("{}: {e}", out.display())))?;
    eprintln!("wrote {}", out.display());
    if !rep.all_ok() {
        return Err(Failure::Run("some rows failed (see the table)".into()));
    }
    Ok(())
}

fn bench_paper(path: &Path, seed: u64, mut set: Vec<String>) -> Result<(), Failure> {
    use cordon_bus::latency;
    set.push("run.stop_on_detection=false".into());
    let m = model(path, Some(seed), set)?;
    let host = latency::host_info();
    // In-process tick cost of the same mission.
    let t0 = Instant::now();
    let w = inproc::run(&m, &mut [], |_| true).map_err(Failure::Run)?;
    let inproc_us = t0.elapsed().as_secs_f64() * 1e6 / w.tick() as f64;
    let mut rows = Vec::new();
    for strategy in ["futex", "events"] {
        let dir = PathBuf::from("runs/bench").join(format!("paper-{strategy}"));
        run_multiprocess(&m, &dir, strategy, &[], vec![]).map_err(|e| match e {
            Failure::Run(x) | Failure::Input(x) => Failure::Run(format!("{strategy}: {x}")),
            Failure::Interrupted => Failure::Interrupted,
        })?;
        let text = std::fs::read_to_string(dir.join("summary.json")).map_err(|e| Failure::Run(e.to_string()))?;
        let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| Failure::Run(e.to_string()))?;
        let l = &v["tick_latency_us"];
        rows.push((
            strategy,
            l["p50"].as_f64().unwrap_or(f64::NAN),
            l["p99"].as_f64().unwrap_or(f64::NAN),
            l["max"].as_f64().unwrap_or(f64::NAN),
            v["ticks"].as_u64().unwrap_or(0),
        ));
    }
    let floor = latency::run(&latency::LatencyConfig {
        agents: vec![2],
        strategies: vec![cordon_bus::WakeStrategy::Futex],
        ticks: Some(100),
        pingpong_iters: 20_000,
        ..Default::default()
    })
    .map_err(|e| Failure::Run(e.to_string()))?;
    println!(
        "Paper scenario, seed {seed}, {} processes; {} cores ({}); one run of this command",
        2 + m.n_ugv() + m.n_uav(),
        host.cores,
        host.cpu_model
    );
    println!();
    println!("| design | ticks | tick p50 us | p99 us | max us |");
    println!("| --- | ---: | ---: | ---: | ---: |");
    for (s, p50, p99, max, ticks) in &rows {
        let name =
            if *s == "futex" { "futex wake-ups (ours)" } else { "iceoryx2 events, every agent notifies (naive)" };
        println!("| {name} | {ticks} | {p50:.0} | {p99:.0} | {max:.0} |");
    }
    println!("| in process (all roles, one thread) | {} | {inproc_us:.1} (mean) | | |", w.tick());
    for p in &floor.pingpong {
        println!(
            "| ping-pong floor: {} {} | {} round trips | {:.1} | {:.1} | {:.1} |",
            p.kind,
            if p.same_core { "same core" } else { "cross core" },
            p.rtt.n,
            p.rtt.p50,
            p.rtt.p99,
            p.rtt.max
        );
    }
    if rows.len() == 2 {
        println!();
        println!("naive / futex p50 ratio: {:.2}", rows[1].1 / rows[0].1);
    }
    Ok(())
}
