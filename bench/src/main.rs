//! `cordon-bench` (also `cordon bench ...`): the benchmarks, apart from the production
//! crates. Flags -> the benchmark -> its markdown on stdout.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use cordon_bench::latency::{self, LatencyConfig};
use cordon_bench::scale::{self, ScaleConfig};
use cordon_bench::{hosts, live, mission, paper, realtime, BenchError};
use cordon_bus::process::Exit;
use cordon_bus::WakeStrategy;

#[derive(Parser)]
#[command(name = "cordon-bench", version, about = "cordon's benchmarks (build with --release)")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Whole in-process missions, one after another on one core: ticks/s and wall time.
    Mission {
        #[arg(default_value = "scenarios/paper.toml")]
        scenario: PathBuf,
        /// Seeds, inclusive: A..B (or one seed).
        #[arg(long, default_value = "1..20")]
        seeds: String,
        /// Override a scenario key: section.key=value (TOML value syntax). Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// The scenario's whole mission as real processes (43 for the paper): tick latency
    /// of the futex design and of the naive events design, the in-process tick cost
    /// and the ping-pong floor, all in one run.
    Paper {
        #[arg(default_value = "scenarios/paper.toml")]
        scenario: PathBuf,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Override a scenario key: section.key=value (TOML value syntax). Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// The mission with part of the agents on a second host (scripts/two-hosts.sh, root)
    /// against all on one host, alternating: tick p50/p99, and where a two-host tick goes
    /// hop by hop (docs/hosts.md).
    Hosts {
        #[arg(default_value = "scenarios/paper.toml")]
        scenario: PathBuf,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Pairs of runs (local, two hosts), the order alternating.
        #[arg(long, default_value_t = 3)]
        rounds: u32,
        /// The agents on the second host [default: the script's, half the UGVs and one UAV].
        #[arg(long)]
        remote: Option<String>,
        /// Override a scenario key: section.key=value (TOML value syntax). Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// The two-host runs over TLS (a throwaway certificate, CORDON_TLS=1 of the script).
        #[arg(long)]
        tls: bool,
        /// The two-host runs with user/password authentication (CORDON_AUTH=1).
        #[arg(long)]
        auth: bool,
    },
    /// The tick with `cordon run --live` and a Foxglove client reading every channel,
    /// against without, alternating in one session.
    Live {
        #[arg(default_value = "scenarios/paper.toml")]
        scenario: PathBuf,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Pairs of runs (without, with), the order alternating.
        #[arg(long, default_value_t = 3)]
        rounds: u32,
        /// The subprotocol the client offers: foxglove.sdk.v1 (served directly) or
        /// foxglove.websocket.v1 (its earlier name, renamed by cordon's front listener).
        #[arg(long, default_value = "foxglove.sdk.v1")]
        subprotocol: String,
    },
    /// The mission as real processes on the wall clock (`cordon run --clock real`) at
    /// rising speed-ups beside the lockstep run: outcome and command ages, until it fails.
    Realtime {
        #[arg(default_value = "scenarios/paper.toml")]
        scenario: PathBuf,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Speed-ups (simulated seconds per wall second), run in this order.
        #[arg(long, default_value = "1,4,16,32,64,128", value_delimiter = ',')]
        speeds: Vec<f64>,
        /// --stale-ticks of every run.
        #[arg(long, default_value_t = 5)]
        stale_ticks: u64,
        /// Run every speed (default: stop after the first failed one).
        #[arg(long)]
        all: bool,
        /// Override a scenario key: section.key=value (TOML value syntax). Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Synthetic multi-process lockstep of N agent processes (dummy math), both wake-up
    /// strategies, broken into hops, beside the ping-pong floor: markdown + CSV.
    Latency(LatencyArgs),
    /// The tick cost against the fleet size: cells-layout scenarios of about N UGVs, in
    /// process (each size in its own child process) and as real processes.
    Scale(ScaleArgs),
    /// One in-process size of `scale` (started by it, not by hand): one JSON line.
    #[command(hide = true)]
    ScaleChild {
        #[arg(long)]
        scenario: PathBuf,
        /// k of the k x k cells.
        #[arg(long)]
        cells: usize,
        #[arg(long)]
        ticks: u64,
        #[arg(long, default_value_t = 1)]
        threads: usize,
    },
    /// A process of the latency benchmark (started by it, not by hand).
    #[command(hide = true)]
    Child {
        #[command(subcommand)]
        role: latency::Role,
    },
}

#[derive(clap::Args)]
struct LatencyArgs {
    /// Agent counts.
    #[arg(long, default_value = "8,41,128,512", value_parser = agent_counts)]
    agents: AgentCounts,
    /// Measured ticks per row [default: 5000 for N <= 64, 2000 <= 256, else 1000].
    #[arg(long)]
    ticks: Option<u64>,
    /// Warm-up ticks per row [default: a tenth of the ticks, 20..=200].
    #[arg(long)]
    warmup: Option<u64>,
    /// futex | events | both.
    #[arg(long, default_value = "both", value_parser = strategies)]
    strategy: Strategies,
    /// No coordinator (agents do not wait for globals, like `comm.nav = "local"`).
    #[arg(long)]
    local: bool,
    /// Futex: no CPU pinning.
    #[arg(long)]
    no_pin: bool,
    /// Dummy math per agent and tick (ns).
    #[arg(long, default_value_t = 1000)]
    math_ns: u64,
    /// Round trips per ping-pong pair; 0 skips the floor.
    #[arg(long, default_value_t = 5000)]
    pingpong_iters: u32,
    /// Prefix of the run ids [default: lat<pid>].
    #[arg(long)]
    run: Option<String>,
    /// CSV output.
    #[arg(long, default_value = "runs/bench/latency.csv")]
    out: PathBuf,
}

#[derive(clap::Args)]
struct ScaleArgs {
    /// Approximate UGV counts of the in-process rows (0 or empty: none).
    #[arg(long, default_value = "250,1000,4000,10000", value_parser = counts)]
    sizes: Counts,
    /// Approximate process counts (2 + vehicles) of the multi-process rows (0: none).
    #[arg(long, default_value = "226,1016", value_parser = counts)]
    procs: Counts,
    /// Ticks per row.
    #[arg(long, default_value_t = 200)]
    ticks: u64,
    /// Threads of the in-process rows (0: every core).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// The base scenario (a cells layout; its cell side, UAVs and vehicles are kept).
    #[arg(long, default_value = "scenarios/swarm-1k.toml")]
    scenario: PathBuf,
    /// Longest one row may take before it is killed, s.
    #[arg(long, default_value_t = 900)]
    timeout_s: u64,
    /// A JSON array of the rows instead of the markdown table.
    #[arg(long)]
    json: bool,
}

#[derive(Clone)]
struct Counts(Vec<usize>);

fn counts(s: &str) -> Result<Counts, String> {
    s.split(',')
        .map(str::trim)
        .filter(|x| !x.is_empty())
        .map(|x| x.parse::<usize>().map_err(|e| format!("{x:?}: {e}")))
        .collect::<Result<Vec<_>, _>>()
        .map(Counts)
}

fn scale(a: ScaleArgs) -> Result<(), Exit> {
    let program = std::env::current_exe().map_err(|e| Exit::Run(format!("current_exe: {e}")))?;
    let cfg = ScaleConfig {
        scenario: a.scenario,
        sizes: a.sizes.0,
        procs: a.procs.0,
        ticks: a.ticks,
        threads: a.threads,
        timeout: std::time::Duration::from_secs(a.timeout_s),
        program,
    };
    let rep = scale::run(&cfg).map_err(exit)?;
    if a.json {
        println!("{}", rep.json());
    } else {
        print!("{}", rep.markdown());
    }
    if !rep.all_ok() {
        return Err(Exit::Run("some rows failed (see above)".into()));
    }
    Ok(())
}

#[derive(Clone)]
struct AgentCounts(Vec<u32>);

fn agent_counts(s: &str) -> Result<AgentCounts, String> {
    latency::parse_agents(s).map(AgentCounts)
}

#[derive(Clone)]
struct Strategies(Vec<WakeStrategy>);

fn strategies(s: &str) -> Result<Strategies, String> {
    match s {
        "both" => Ok(Strategies(vec![WakeStrategy::Futex, WakeStrategy::Events])),
        s => s.parse().map(|w| Strategies(vec![w])).map_err(|e: cordon_bus::BusError| e.to_string()),
    }
}

fn exit(e: BenchError) -> Exit {
    if e.is_input() {
        Exit::Input(e.to_string())
    } else {
        Exit::Run(e.to_string())
    }
}

fn latency(a: LatencyArgs) -> Result<(), Exit> {
    let mut cfg = LatencyConfig {
        agents: a.agents.0,
        strategies: a.strategy.0,
        ticks: a.ticks,
        warmup: a.warmup,
        central: !a.local,
        pin_cores: !a.no_pin,
        math_ns: a.math_ns,
        pingpong_iters: a.pingpong_iters,
        progress: true,
        ..Default::default()
    };
    if let Some(r) = a.run {
        cfg.run_prefix = r;
    }
    let rep = latency::run(&cfg).map_err(exit)?;
    print!("{}", rep.markdown());
    if let Some(d) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(d).map_err(|e| Exit::Run(format!("{}: {e}", d.display())))?;
    }
    rep.write_csv(&a.out).map_err(|e| Exit::Run(format!("{}: {e}", a.out.display())))?;
    eprintln!("wrote {}", a.out.display());
    if !rep.all_ok() {
        return Err(Exit::Run("some rows failed (see the table)".into()));
    }
    Ok(())
}

fn main() -> ExitCode {
    let r = match Cli::parse().cmd {
        Cmd::Child { role } => return latency::child::main(&role),
        Cmd::Mission { scenario, seeds, set } => cordon::sweep::parse_seeds(&seeds)
            .map_err(Exit::Input)
            .and_then(|seeds| mission::run(&scenario, seeds, &set).map_err(exit))
            .map(|r| print!("{}", r.markdown())),
        Cmd::Paper { scenario, seed, set } => {
            paper::run(&scenario, seed, &set).map(|r| print!("{}", r.markdown())).map_err(exit)
        }
        Cmd::Hosts { scenario, seed, rounds, remote, set, tls, auth } => {
            hosts::run(&hosts::HostsConfig { scenario, seed, rounds, remote, set, tls, auth })
                .map(|r| print!("{}", r.markdown()))
                .map_err(exit)
        }
        Cmd::Realtime { scenario, seed, speeds, stale_ticks, all, set } => {
            let c = realtime::RealtimeConfig { scenario, seed, speeds, stale_ticks, all, set };
            realtime::run(&c).map(|r| print!("{}", r.markdown())).map_err(exit)
        }
        Cmd::Live { scenario, seed, rounds, subprotocol } => {
            live::run(&scenario, seed, rounds, &subprotocol).map(|r| print!("{}", r.markdown())).map_err(exit)
        }
        Cmd::Latency(a) => latency(a),
        Cmd::Scale(a) => scale(a),
        Cmd::ScaleChild { scenario, cells, ticks, threads } => {
            scale::child(&scenario, cells, ticks, threads).map(|line| println!("{line}")).map_err(exit)
        }
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => e.report(),
    }
}
