//! The sweep's footprint coverage rebuilt from a recorded run, with the world's very
//! rule and rasters (`cordon_core::coverage`): a cell is covered when its centre was
//! inside an active UAV's footprint on some tick of the sweep (`Globals::phase` =
//! `Sweep(_)`).

use crate::runbin::Run;
use cordon_core::coverage::Coverage;
use cordon_core::model::Model;
use cordon_core::switching::Phase;

/// The sweep's coverage of every column, as the world computed it.
pub fn sweep_coverage(run: &Run, model: &Model) -> Coverage {
    let fw = model.scenario.uav.footprint_width;
    let mut cov = Coverage::new(&model.partition.columns);
    for k in run.ticks.iter().filter(|k| matches!(k.globals.phase, Phase::Sweep(_))) {
        for v in &k.frame.uavs {
            cov.mark(v.pos, fw);
        }
    }
    cov
}
