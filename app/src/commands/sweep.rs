//! `cordon sweep`: many seeds in process on every core; `--shard I/N` one slice of them
//! (for a cluster), and `cordon sweep merge` the slices joined into the unsharded sweep.

use super::{model, progress_bar};
use cordon::shard::{self, MergeError, Shard, ShardMeta, SHARD_FILE};
use cordon::sweep as sw;
use cordon_bus::process::Exit;
use cordon_record::output::{write_atomic, write_resolved};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `cordon sweep`'s arguments.
#[derive(Debug, Clone, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    pub cmd: Option<SweepCmd>,
    /// Scenario file (TOML, see README "Scenario keys").
    #[arg(required = true)]
    pub scenario: Option<PathBuf>,
    /// Seeds, inclusive: A..B.
    #[arg(long, default_value = "1..20")]
    pub seeds: String,
    /// Fly only shard I of N (1-based: 1 <= I <= N <= the number of seeds), e.g. one
    /// Slurm array task. Strided: seed A+k belongs to shard (k mod N) + 1, so the shards'
    /// sizes differ by at most one and a stretch of long missions is spread over all of
    /// them. Writes the shard's seeds.csv, resolved.toml and shard.json (no aggregate,
    /// no table); `cordon sweep merge` joins the N shards into the unsharded sweep's
    /// files [default --out: runs/sweep-<name>-shard-I-of-N/].
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Override a scenario key: section.key=value (TOML value syntax). Repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Worker threads [default: every core]. The results are the same on any number.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output directory [default: runs/sweep-<name>/]. Its seeds.csv and aggregate.json
    /// are replaced (a directory holding a shard, shard.json, is refused).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Clone, clap::Subcommand)]
pub enum SweepCmd {
    /// Join the shard directories of one `cordon sweep --shard I/N` (all N of them, each
    /// once) into the seeds.csv, aggregate.json and table on stdout that the unsharded
    /// sweep writes, byte for byte. Shards of different scenarios, seeds or N, or missing
    /// or repeated shards, are refused (exit 2) before anything is written.
    Merge {
        /// The shard directories (each holds shard.json and seeds.csv), in any order.
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// Output directory [default: runs/sweep-<name>/, as the unsharded sweep]. Its
        /// seeds.csv and aggregate.json are replaced; a shard's directory is refused.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

pub fn sweep(a: SweepArgs) -> Result<(), Exit> {
    match (a.cmd, a.scenario) {
        (Some(SweepCmd::Merge { dirs, out }), _) => merge(&dirs, out),
        (None, Some(scenario)) => sweep_seeds(&scenario, &a.seeds, a.shard.as_deref(), a.set, a.jobs, a.out),
        (None, None) => Err(Exit::Input("cordon sweep: a SCENARIO, or `merge DIR...`".into())),
    }
}

fn sweep_seeds(
    path: &Path,
    seeds: &str,
    shard: Option<&str>,
    set: Vec<String>,
    jobs: Option<usize>,
    out: Option<PathBuf>,
) -> Result<(), Exit> {
    let range = sw::parse_seeds(seeds).map_err(Exit::Input)?;
    let count = range.end() - range.start() + 1;
    let shard = shard.map(|s| shard::parse_shard(s, count)).transpose().map_err(Exit::Input)?;
    let m = model(path, None, set)?;
    let name = &m.scenario.run.name;
    let seeds: Vec<u64> = match shard {
        Some(s) => s.seeds(&range),
        None => range.clone().collect(),
    };
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let dir = out.unwrap_or_else(|| {
        let leaf = match shard {
            Some(s) => format!("sweep-{name}-shard-{}-of-{}", s.index, s.count),
            None => format!("sweep-{name}"),
        };
        PathBuf::from("runs").join(leaf)
    });
    check_out(&dir, shard.is_some())?;
    std::fs::create_dir_all(&dir).map_err(|e| Exit::Run(format!("{}: {e}", dir.display())))?;
    let pb = progress_bar(seeds.len() as u64, "seeds");
    let start = Instant::now();
    let rows = sw::run(&m, &seeds, jobs, &|n| pb.set_position(n as u64)).map_err(|e| Exit::Run(e.to_string()))?;
    pb.finish_and_clear();
    let took = start.elapsed().as_secs_f64();
    match shard {
        Some(s) => write_shard(&dir, &ShardMeta::new(&m, &range, s), &m, &rows, s, jobs, took),
        None => {
            write_sweep(&dir, name, &rows)?;
            eprintln!(
                "{} seeds on {jobs} threads in {took:.2} s; wrote {}/seeds.csv and aggregate.json",
                rows.len(),
                dir.display()
            );
            Ok(())
        }
    }
}

/// A sweep's output directory: a shard's is never taken by a whole sweep (its rows would
/// be lost to the merge), nor a whole sweep's by a shard (its aggregate would be stale).
fn check_out(dir: &Path, shard: bool) -> Result<(), Exit> {
    let holds_shard = dir.join(SHARD_FILE).exists();
    if !shard && holds_shard {
        return Err(Exit::Input(format!(
            "{}: holds a shard of a sweep ({SHARD_FILE}): choose another --out",
            dir.display()
        )));
    }
    if shard && !holds_shard && dir.join("aggregate.json").exists() {
        return Err(Exit::Input(format!(
            "{}: holds a whole sweep (aggregate.json): give the shard its own --out",
            dir.display()
        )));
    }
    Ok(())
}

/// seeds.csv and aggregate.json, each through a temporary file; the table on stdout.
fn write_sweep(dir: &Path, label: &str, rows: &[sw::Row]) -> Result<(), Exit> {
    let r = sw::report(label, rows).map_err(|e| Exit::Run(e.to_string()))?;
    write_atomic(&dir.join("seeds.csv"), r.csv.as_bytes()).map_err(|e| Exit::Run(e.to_string()))?;
    write_atomic(&dir.join("aggregate.json"), r.json.as_bytes()).map_err(|e| Exit::Run(e.to_string()))?;
    print!("{}", r.table);
    Ok(())
}

/// A shard's directory: shard.json goes last (and an earlier one first), so a directory
/// holds a shard.json only once its rows are complete.
fn write_shard(
    dir: &Path,
    meta: &ShardMeta,
    m: &cordon_core::model::Model,
    rows: &[sw::Row],
    s: Shard,
    jobs: usize,
    took: f64,
) -> Result<(), Exit> {
    let run = |e: String| Exit::Run(e);
    let marker = dir.join(SHARD_FILE);
    match std::fs::remove_file(&marker) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(run(format!("{}: {e}", marker.display()))),
        _ => {}
    }
    write_resolved(dir, m).map_err(|e| run(e.to_string()))?;
    write_atomic(&dir.join("seeds.csv"), sw::seeds_csv(rows).as_bytes()).map_err(|e| run(e.to_string()))?;
    let json = serde_json::to_string_pretty(meta).map_err(|e| run(e.to_string()))?;
    write_atomic(&marker, json.as_bytes()).map_err(|e| run(e.to_string()))?;
    eprintln!(
        "shard {s} of seeds {}..{}: {} seeds on {jobs} threads in {took:.2} s; wrote {}/seeds.csv, resolved.toml \
         and {SHARD_FILE} (join the {} shards with cordon sweep merge DIR... --out DIR)",
        meta.seeds[0],
        meta.seeds[1],
        rows.len(),
        dir.display(),
        s.count
    );
    Ok(())
}

/// `cordon sweep merge DIR... [--out DIR]`: every check before anything is written.
fn merge(dirs: &[PathBuf], out: Option<PathBuf>) -> Result<(), Exit> {
    let input = |e: MergeError| Exit::Input(e.to_string());
    let mut seen: Vec<(PathBuf, &PathBuf)> = Vec::new();
    for d in dirs {
        let canon = std::fs::canonicalize(d).map_err(|e| Exit::Input(format!("{}: {e}", d.display())))?;
        if let Some((_, first)) = seen.iter().find(|(c, _)| *c == canon) {
            let also = if *first == d { String::new() } else { format!(" (also as {})", first.display()) };
            return Err(Exit::Input(format!("{}: given twice{also}: the seeds overlap", d.display())));
        }
        seen.push((canon, d));
    }
    let shards = dirs.iter().map(|d| shard::load(d)).collect::<Result<Vec<_>, _>>().map_err(input)?;
    let (label, rows) = shard::merge(&shards).map_err(input)?;
    let dir = out.unwrap_or_else(|| PathBuf::from("runs").join(format!("sweep-{label}")));
    check_out(&dir, false)?;
    std::fs::create_dir_all(&dir).map_err(|e| Exit::Run(format!("{}: {e}", dir.display())))?;
    write_sweep(&dir, &label, &rows)?;
    eprintln!("{} shards, {} seeds: wrote {}/seeds.csv and aggregate.json", shards.len(), rows.len(), dir.display());
    Ok(())
}
