//! The home gateway's count of foreign Zenoh samples (`cordon_bus::relay::foreign`),
//! added by the launcher to the run's `summary.json` `faults` once the world has
//! written it (the gateway outlives the world: its count is known only at its exit).

use std::path::Path;

use cordon_core::metrics::Fault;
use cordon_record::output::Summary;

use crate::error::LaunchError;

/// Adds a `gateway` fault to `out/summary.json` when the report counts any foreign
/// sample; `dt` (s) dates it at the run's last tick. No report (a gateway that never
/// got to write it): nothing.
pub fn add_to_summary(report: &Path, out: &Path, dt: f64) -> Result<(), LaunchError> {
    let n = match cordon_bus::relay::foreign::read(report) {
        Some(n) if n > 0 => n,
        _ => return Ok(()),
    };
    let mut s = Summary::read(out)?;
    s.faults.push(Fault {
        who: "gateway".into(),
        tick: s.ticks,
        time_s: s.ticks as f64 * dt,
        what: format!("dropped {n} samples from Zenoh peers other than the joined host's gateway"),
        action: "dropped and counted; the run went on".into(),
    });
    s.write(out)?;
    Ok(())
}
