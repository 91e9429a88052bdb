//! `cordon plot` and `cordon export`: the run directory's figures and exports.

use cordon_bus::process::Exit;
use std::path::{Path, PathBuf};

/// `--format` of `cordon export`.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum ExportFormat {
    Csv,
    Mcap,
}

pub fn plot(dir: &Path) -> Result<(), Exit> {
    if !dir.join("run.bin").exists() {
        return Err(Exit::Input(format!("{}: no run.bin here (not a run directory?)", dir.display())));
    }
    let files = cordon_record::plot_run(dir).map_err(|e| Exit::Run(e.to_string()))?;
    for f in files {
        println!("{}", f.display());
    }
    Ok(())
}

pub fn export(dir: &Path, format: ExportFormat, every: Option<u64>, out: Option<PathBuf>) -> Result<(), Exit> {
    if !dir.join("run.bin").exists() {
        return Err(Exit::Input(format!("{}: no run.bin here (not a run directory?)", dir.display())));
    }
    if every == Some(0) {
        return Err(Exit::Input("--every: allowed >= 1 tick".into()));
    }
    let done = match format {
        ExportFormat::Csv => {
            let out = out.unwrap_or_else(|| dir.join("export"));
            std::fs::create_dir_all(&out).map_err(|e| Exit::Run(format!("{}: {e}", out.display())))?;
            cordon_record::export_csv(dir, every, &out)
        }
        ExportFormat::Mcap => cordon_record::export_mcap(dir, &out.unwrap_or_else(|| dir.join("run.mcap"))),
    }
    .map_err(|e| Exit::Run(e.to_string()))?;
    if let Some(t) = &done.truncated {
        eprintln!("warning: {t}");
    }
    for f in done.files {
        println!("{}", f.display());
    }
    Ok(())
}
