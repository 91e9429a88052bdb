//! `cordon`: run the switched UGV–UAV search (see `cordon --help`).

mod commands;

use clap::{Parser, Subcommand};
use commands::{check, clean, files, join, run, sweep};
use cordon_bus::process::{init_tracing, Exit};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "cordon", version, about = "Switched UGV-UAV cooperative search for a moving target")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Fly a scenario's whole mission and write the run directory.
    Run(Box<run::RunArgs>),
    /// Run this host's agents of a run whose world is on another host (started there
    /// with `cordon run --listen`): a gateway and the agents of --agents (docs/hosts.md).
    Join(join::JoinArgs),
    /// Many seeds in process on every core: per-seed rows (CSV), aggregate (JSON) and a
    /// markdown table on stdout. On a cluster: `--shard I/N` flies one slice of the seeds,
    /// `cordon sweep merge` joins the slices into the same files (docs/cluster.md).
    Sweep(sweep::SweepArgs),
    /// Remove whatever crashed runs left in /dev/shm, iceoryx2's root
    /// /dev/shm/cordon-iceoryx2 included (runs whose processes are all gone; a live
    /// run is never touched).
    Clean,
    /// Redraw the figures of a run directory (into RUN_DIR/figures/), re-simulating
    /// RUN_DIR/run.bin in this process (every tick checked against it).
    Plot {
        /// A run directory (holds run.bin).
        run_dir: PathBuf,
    },
    /// Rebuild the CSVs (--format csv) or write an MCAP file for Foxglove (--format mcap)
    /// by re-simulating RUN_DIR/run.bin in this process (every tick checked against it).
    Export {
        /// A run directory (holds run.bin).
        run_dir: PathBuf,
        #[arg(long, value_enum)]
        format: files::ExportFormat,
        /// CSV: one row every N ticks [default: the run's log_every].
        #[arg(long)]
        every: Option<u64>,
        /// CSV: output directory [default: RUN_DIR/export]; MCAP: output file
        /// [default: RUN_DIR/run.mcap].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Benchmarks (release build): runs `cordon-bench` with the same arguments
    /// (`cordon bench --help` lists them).
    #[command(disable_help_flag = true)]
    Bench {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// Validate a scenario and print its derived layout.
    Check {
        /// Scenario file (TOML, see README "Scenario keys").
        scenario: PathBuf,
        /// RNG seed (overrides run.seed).
        #[arg(long)]
        seed: Option<u64>,
        /// Override a scenario key: section.key=value (TOML value syntax). Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Also write the complete effective scenario (every default filled in) here.
        #[arg(long, value_name = "FILE")]
        resolved: Option<PathBuf>,
        /// Print the layout as one line of JSON (for scripts).
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    init_tracing();
    let cli = Cli::parse();
    let r = match cli.cmd {
        Cmd::Run(a) => run::run(&a),
        Cmd::Join(a) => join::join(&a),
        Cmd::Check { scenario, seed, set, resolved, json } => {
            check::check(&scenario, seed, &set, resolved.as_deref(), json)
        }
        Cmd::Plot { run_dir } => files::plot(&run_dir),
        Cmd::Clean => clean::clean(),
        Cmd::Export { run_dir, format, every, out } => files::export(&run_dir, format, every, out),
        Cmd::Sweep(a) => sweep::sweep(a),
        Cmd::Bench { args } => bench(&args),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => e.report(),
    }
}

/// `cordon bench ARGS...` is `cordon-bench ARGS...` from beside this binary.
fn bench(args: &[String]) -> Result<(), Exit> {
    let exe = std::env::current_exe()
        .ok()
        .and_then(|p| p.parent().map(|d| d.join("cordon-bench")))
        .ok_or_else(|| Exit::Run("cannot locate the cordon binaries".into()))?;
    let status = std::process::Command::new(&exe)
        .args(args)
        .status()
        .map_err(|e| Exit::Run(format!("{}: {e} (build it: cargo build --release -p cordon-bench)", exe.display())))?;
    match status.code() {
        Some(0) => Ok(()),
        Some(2) => Err(Exit::Input("cordon-bench: bad arguments (see above)".into())),
        _ => Err(Exit::Run(format!("cordon-bench failed ({status})"))),
    }
}
