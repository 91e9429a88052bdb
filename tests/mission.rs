//! The paper scenario end to end, in process, over seeds 1..20 (issue: core).

use cordon::inproc;
use cordon_bus::args::load_model;
use cordon_testkit::paper;
use cordon_world::Detection;

fn mission(seed: u64, extra: &[&str]) -> cordon_world::World {
    let mut set = vec![format!("run.seed={seed}"), "run.stop_on_detection=false".to_string()];
    set.extend(extra.iter().map(|s| s.to_string()));
    let model = load_model(&paper(), &set).expect("paper scenario loads");
    inproc::run(&model, &mut [], |_| true).expect("mission runs")
}

fn check_full_mission(motion: &[&str]) -> Vec<String> {
    let mut rows = Vec::new();
    for seed in 1..=20 {
        let w = mission(seed, motion);
        let m = &w.metrics;
        let go = m.go_time_s.unwrap_or_else(|| panic!("seed {seed}: phi_g never fell below 1e-3"));
        assert_eq!(m.shell_breaches, 0, "seed {seed}: shell breached");
        assert!(m.min_ugv_separation_m > 100.0, "seed {seed}");
        assert_eq!(m.legs_flown, 4, "seed {seed}: every leg flown");
        assert_eq!(m.columns_swept(), 4, "seed {seed}: columns swept");
        for (k, c) in m.coverage.iter().enumerate() {
            assert!(*c >= 0.999, "seed {seed}: column {} coverage {c}", k + 1);
        }
        let d: &Detection =
            m.detection.as_ref().unwrap_or_else(|| panic!("seed {seed} {motion:?}: target not detected"));
        let lb = m.go_time_lower_bound_s.unwrap_or(f64::NAN);
        assert!(go >= lb - 1e-9, "go before its lower bound?");
        rows.push(format!(
            "| {seed} | {go:.1} | {lb:.1} | {:.3} | {:.1} | {:.1} | {:.0} | {:.0} | {:.1} {} |",
            go / lb,
            m.sweep_end_time_s.unwrap_or(f64::NAN) - go,
            m.min_ugv_separation_m,
            m.ugv_distance_m,
            m.uav_distance_m,
            d.time_s,
            d.agent
        ));
    }
    rows
}

#[test]
fn paper_random_walk_seeds_1_to_20() {
    let rows = check_full_mission(&[]);
    println!("| seed | go s | bound s | ratio | sweep s | min sep m | UGV m | UAV m | detection |");
    for r in rows {
        println!("{r}");
    }
}

#[test]
fn paper_evasive_5_mps_seeds_1_to_20() {
    let rows = check_full_mission(&["target.motion=\"evasive\"", "target.speed=5.0"]);
    for r in rows {
        println!("{r}");
    }
}

/// Seed 70: the UAVs start in the reverse of the formation's order and are still
/// crossing each other a few hundred metres before column 1; without the slowed approach
/// (`uav.entry_tolerance = inf`, the paper's l_k) the first column keeps slivers at both
/// sides (99.56 % central, 99.39 % decentralised), with it every column is covered
/// (docs/laws.md "UAV guidance: into formation before the first column").
#[test]
fn the_formation_is_in_shape_before_the_first_column() {
    let decentralised = ["run.decentralised=true", "ugv.controller=\"dnf\"", "uav.controller=\"local\""];
    for extra in [&[][..], &decentralised[..]] {
        let w = mission(70, extra);
        for (k, c) in w.metrics.coverage.iter().enumerate() {
            assert!(*c >= 0.999, "{extra:?}: column {} coverage {c}", k + 1);
        }
        let mut paper_lk = extra.to_vec();
        paper_lk.push("uav.entry_tolerance=inf");
        let w = mission(70, &paper_lk);
        // the first leg's column, wherever the plan begins
        let first = w.model().switching.columns[0].column as usize;
        let low: Vec<usize> = (1..=4).filter(|&c| w.metrics.coverage[c - 1] < 0.999).collect();
        assert_eq!(low, vec![first], "{extra:?}: only the first column without the slowed approach");
    }
}
