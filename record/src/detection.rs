//! The target's first detection, from a recorded run: the end record's (the world's own)
//! when the run finished, else recomputed from the track with the world's rule
//! (DESIGN 2.6, `cordon_world::World::step`) and the core sensing functions:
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
use cordon_core::frame::Kind;
use cordon_core::geometry::Segment;
use cordon_core::model::Model;
use cordon_core::sensing::{footprint_contains, rays_hit};
use cordon_world::Detection;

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
        let p0 = k.target;
        let by_ugv = run.ticks.get(i + 1).and_then(|next| {
            let seg = Segment::new(p0, next.target);
            k.ugvs.iter().position(|v| v.alive && rays_hit(v.pos, range, &seg))
        });
        let by_uav = if k.phase.uavs_active() {
            k.uavs.iter().position(|v| v.alive && footprint_contains(v.pos, fw, p0))
        } else {
            None
        };
        let hit = match (by_ugv, by_uav) {
            (Some(a), _) => Some((Kind::Ugv, a)),
            (None, Some(a)) => Some((Kind::Uav, a)),
            _ => None,
        };
        if let Some((by, agent)) = hit {
            return Some(Detection {
                by,
                agent,
                time_s: k.t,
                tick: k.tick,
                position: p0,
                column: model.partition.column_of(p0),
            });
        }
    }
    None
}
