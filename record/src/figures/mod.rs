//! The paper's figures (and two of our own) as SVG, drawn with plotters from run.bin and
//! the model rebuilt from its header. Text is plain SVG `<text>` (plotters' built-in
//! font estimate, no font files); shapes carry `class` markers (see [`style`]).
//!
//! | file | what |
//! | --- | --- |
//! | `fig3_assignment.svg` | paper Fig. 3: initial UGVs, guard points, assignment, sensor crosses |
//! | `fig4_converging.svg` | paper Fig. 4: UGVs half-way to the go |
//! | `fig5_min_distance.svg` | paper Fig. 5: min pairwise UGV distance vs time, R and eps |
//! | `fig6_final.svg` | paper Fig. 6: UGVs at their guard points with rays, the columns |
//! | `fig7_uav_paths.svg` | paper Fig. 7: UAV paths, column switches |
//! | `phi_g.svg` | phi_g (log) vs time, threshold and go |
//! | `coverage.svg` | footprint coverage raster and bars, the target's track and detection |

mod common;
mod coverage;
mod fig3_assignment;
mod fig4_converging;
mod fig5_min_distance;
mod fig6_final;
mod fig7_uav_paths;
mod phi_g;
pub mod raster;
pub mod style;

use crate::error::RecordError;
use crate::runbin::{read_run, Run, RUN_BIN};
use cordon_core::model::Model;
use std::path::{Path, PathBuf};

/// Folder of the figures inside a run directory.
pub const FIGURES_DIR: &str = "figures";

type Figure = (&'static str, fn(&Run, &Model) -> Result<String, String>);

const FIGURES: [Figure; 7] = [
    (fig3_assignment::FILE, fig3_assignment::svg),
    (fig4_converging::FILE, fig4_converging::svg),
    (fig5_min_distance::FILE, fig5_min_distance::svg),
    (fig6_final::FILE, fig6_final::svg),
    (fig7_uav_paths::FILE, fig7_uav_paths::svg),
    (phi_g::FILE, phi_g::svg),
    (coverage::FILE, coverage::svg),
];

/// Read `run_dir/run.bin` and write every figure into `run_dir/figures/`. A truncated
/// run.bin is plotted up to its last whole tick, and the titles say "(run.bin truncated)".
pub fn plot_run(run_dir: &Path) -> Result<Vec<PathBuf>, RecordError> {
    let run = read_run(&run_dir.join(RUN_BIN))?;
    let model = run.model()?;
    plot_run_to(&run, &model, &run_dir.join(FIGURES_DIR))
}

/// Every figure of a run already read, into `out_dir` (created if needed).
pub fn plot_run_to(run: &Run, model: &Model, out_dir: &Path) -> Result<Vec<PathBuf>, RecordError> {
    if run.ticks.is_empty() {
        return Err(RecordError::Invalid("run.bin holds no whole tick: nothing to plot".into()));
    }
    std::fs::create_dir_all(out_dir).map_err(|e| RecordError::io(out_dir, e))?;
    let mut out = Vec::new();
    for (file, draw) in FIGURES {
        let svg = draw(run, model).map_err(|why| RecordError::Figure { file: file.to_string(), why })?;
        let p = out_dir.join(file);
        crate::output::write_atomic(&p, svg.as_bytes())?;
        out.push(p);
    }
    Ok(out)
}
