//! `cordon sweep`: many seeds in process on every core.

use super::{model, progress_bar};
use cordon_bus::process::Exit;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub fn sweep(
    path: &Path,
    seeds: &str,
    set: Vec<String>,
    jobs: Option<usize>,
    out: Option<PathBuf>,
) -> Result<(), Exit> {
    use cordon::sweep as sw;
    let range = sw::parse_seeds(seeds).map_err(Exit::Input)?;
    let m = model(path, None, set)?;
    let seeds: Vec<u64> = range.collect();
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let dir = out.unwrap_or_else(|| PathBuf::from("runs").join(format!("sweep-{}", m.scenario.run.name)));
    std::fs::create_dir_all(&dir).map_err(|e| Exit::Run(format!("{}: {e}", dir.display())))?;
    let pb = progress_bar(seeds.len() as u64, "seeds");
    let start = Instant::now();
    let rows = sw::run(&m, &seeds, jobs, &|n| pb.set_position(n as u64)).map_err(|e| Exit::Run(e.to_string()))?;
    pb.finish_and_clear();
    let r = sw::report(&m.scenario.run.name, &rows).map_err(|e| Exit::Run(e.to_string()))?;
    cordon_record::output::write_atomic(&dir.join("seeds.csv"), r.csv.as_bytes())
        .map_err(|e| Exit::Run(e.to_string()))?;
    cordon_record::output::write_atomic(&dir.join("aggregate.json"), r.json.as_bytes())
        .map_err(|e| Exit::Run(e.to_string()))?;
    print!("{}", r.table);
    eprintln!(
        "{} seeds on {jobs} threads in {:.2} s; wrote {}/seeds.csv and aggregate.json",
        rows.len(),
        start.elapsed().as_secs_f64(),
        dir.display()
    );
    Ok(())
}
