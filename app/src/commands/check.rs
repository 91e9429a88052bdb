//! `cordon check`: validate a scenario and print its derived layout.

use super::model;
use cordon_bus::process::Exit;
use std::path::Path;

pub fn check(path: &Path, seed: Option<u64>, set: &[String], resolved: Option<&Path>) -> Result<(), Exit> {
    let m = model(path, seed, set.to_vec())?;
    if let Some(r) = resolved {
        cordon_record::output::write_atomic(r, m.scenario.to_toml().as_bytes())
            .map_err(|e| Exit::Run(e.to_string()))?;
    }
    let s = &m.scenario;
    let p = &m.partition;
    let points = p.guard_points.len();
    println!("{}: ok", path.display());
    println!("  area            {:.0} m x {:.0} m, {:?} layout", p.area.width(), p.area.height(), s.area.layout);
    println!(
        "  columns         {} of {:.1} m (centrelines x = {})",
        p.columns.len(),
        p.column_width(),
        m.switching.columns.iter().map(|c| format!("{:.1}", c.centre_x)).collect::<Vec<_>>().join(", ")
    );
    println!("  guard points    {points} (fenced edges: {})", p.edges.len());
    println!("  UGVs            {} ({} spare)", s.ugv.count, s.ugv.count as usize - points);
    println!(
        "  UAVs            {}, strip {:.1} m ({} x {:.1} m footprint), formation spacing {:.1} m",
        s.uav.count,
        s.uav.count as f64 * s.uav.footprint_width,
        s.uav.count,
        s.uav.footprint_width,
        s.uav.formation_spacing
    );
    println!("  nav             {:?}, assignment {:?}", s.comm.nav, s.ugv.assignment);
    println!("  run dir         runs/{}-s{}", s.run.name, s.run.seed);
    Ok(())
}
