//! `cordon check`: validate a scenario and print its derived layout, for people or
//! (`--json`) for scripts.

use super::model;
use cordon_bus::process::Exit;
use cordon_core::model::Model;
use serde::Serialize;
use std::path::Path;

/// The derived layout of a scenario (`cordon check --json`, one line).
#[derive(Debug, Serialize)]
pub struct Layout {
    pub file: String,
    pub layout: String,
    pub area_m: [f64; 2],
    pub columns: usize,
    pub column_width_m: f64,
    pub centrelines_m: Vec<f64>,
    pub guard_points: usize,
    pub fenced_edges: usize,
    pub ugv_count: usize,
    pub spares: usize,
    pub uav_count: usize,
    pub strip_m: f64,
    pub footprint_m: f64,
    pub formation_spacing_m: f64,
    pub nav: String,
    pub assignment: String,
    pub run_dir: String,
}

impl Layout {
    fn of(path: &Path, m: &Model) -> Self {
        let s = &m.scenario;
        let p = &m.partition;
        let word = |v: &dyn Word| v.word();
        Layout {
            file: path.display().to_string(),
            layout: word(&s.area.layout),
            area_m: [p.area.width(), p.area.height()],
            columns: p.columns.len(),
            column_width_m: p.column_width(),
            centrelines_m: m.switching.columns.iter().map(|c| c.centre_x).collect(),
            guard_points: p.guard_points.len(),
            fenced_edges: p.edges.len(),
            ugv_count: m.n_ugv(),
            spares: m.n_ugv() - p.guard_points.len(),
            uav_count: m.n_uav(),
            strip_m: (s.uav.count as f64 - 1.0) * s.uav.formation_spacing + s.uav.footprint_width,
            footprint_m: s.uav.footprint_width,
            formation_spacing_m: s.uav.formation_spacing,
            nav: word(&s.comm.nav),
            assignment: word(&s.ugv.assignment),
            run_dir: format!("runs/{}-s{}", s.run.name, s.run.seed),
        }
    }
}

/// A scenario enum as the word the file uses.
trait Word {
    fn word(&self) -> String;
}

impl<T: Serialize> Word for T {
    fn word(&self) -> String {
        serde_json::to_value(self).ok().and_then(|v| v.as_str().map(String::from)).unwrap_or_default()
    }
}

pub fn check(path: &Path, seed: Option<u64>, set: &[String], resolved: Option<&Path>, json: bool) -> Result<(), Exit> {
    let m = model(path, seed, set.to_vec())?;
    if let Some(r) = resolved {
        cordon_record::output::write_atomic(r, m.scenario.to_toml().as_bytes())
            .map_err(|e| Exit::Run(e.to_string()))?;
    }
    let l = Layout::of(path, &m);
    if json {
        println!("{}", serde_json::to_string(&l).map_err(|e| Exit::Run(e.to_string()))?);
        return Ok(());
    }
    let centres: Vec<String> = l.centrelines_m.iter().map(|c| format!("{c:.1}")).collect();
    println!("{}: ok", l.file);
    println!("  area            {:.0} m x {:.0} m, {} layout", l.area_m[0], l.area_m[1], l.layout);
    println!("  columns         {} of {:.1} m (centrelines x = {})", l.columns, l.column_width_m, centres.join(", "));
    println!("  guard points    {} (fenced edges: {})", l.guard_points, l.fenced_edges);
    println!("  UGVs            {} ({} spare)", l.ugv_count, l.spares);
    println!(
        "  UAVs            {}, strip {:.1} m ({:.1} m footprints, formation spacing {:.1} m)",
        l.uav_count, l.strip_m, l.footprint_m, l.formation_spacing_m
    );
    println!("  nav             {}, assignment {}", l.nav, l.assignment);
    println!("  run dir         {}", l.run_dir);
    Ok(())
}
