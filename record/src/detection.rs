//! The target's first detection, from a recorded run: the end record's (the world's own)
//! when the run finished, else recomputed from the track with the world's rule
//! (DESIGN 2.6, `cordon_core::sensing::detect`, the world's own):
//!
//! - by UGV i on tick t: the target's motion segment `[p(t), p(t+1)]` crosses one of i's
//!   four rays from its position at t (alive UGVs only);
//! - by UAV j on tick t: the UAVs are active (`Globals::phase`) and `p(t)` is inside j's
//!   square footprint;
//! - a UGV detection wins over a UAV detection of the same tick; the lowest id wins.
//!
//! A recomputation cannot see a UGV detection on the last recorded tick (it needs
//! `p(t+1)`): that is why [`crate::RunBinWriter::finish`] stores the world's detection.

use crate::runbin::Run;
use cordon_core::metrics::Detection;
use cordon_core::model::Model;
use cordon_core::sensing::detect;

/// The run's detection: the end record's if there is one, else [`recompute`].
pub fn detection(run: &Run, model: &Model) -> Option<Detection> {
    match &run.end {
        Some(end) => end.detection.clone(),
        None => recompute(run, model),
    }
}

/// The first detection found in the recorded track (see the module docs).
pub fn recompute(run: &Run, model: &Model) -> Option<Detection> {
    let range = model.scenario.ugv.detection_range;
    let fw = model.scenario.uav.footprint_width;
    for (i, k) in run.ticks.iter().enumerate() {
        let p1 = run.ticks.get(i + 1).map(|next| next.target);
        if let Some(agent) =
            detect(&k.frame.ugvs, None, &k.frame.uavs, k.target, p1, k.globals.phase.uavs_active(), range, fw)
        {
            return Some(Detection {
                agent,
                time_s: k.frame.t,
                tick: k.frame.tick,
                position: k.target,
                column: model.partition.column_of(k.target),
            });
        }
    }
    None
}
