//! Every figure is an SVG that holds what it claims.

use super::fixture::{full, tmp};
use cordon::replay::plot as plot_run;
use cordon_record::{FigureRecorder, RUN_BIN};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::OnceLock;

/// The figures of the full run, plotted once.
fn plotted() -> &'static BTreeMap<String, String> {
    static P: OnceLock<BTreeMap<String, String>> = OnceLock::new();
    P.get_or_init(|| {
        let f = full();
        let files = plot_run(&f.dir).unwrap();
        files
            .iter()
            .map(|p| {
                assert_eq!(p.parent().unwrap(), f.dir.join("figures"));
                (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read_to_string(p).unwrap())
            })
            .collect()
    })
}

/// Parse as SVG (XML with an svg root) and count the elements of each class.
fn classes(name: &str) -> (BTreeMap<String, usize>, Vec<String>) {
    let text = &plotted()[name];
    let doc = roxmltree::Document::parse(text).unwrap_or_else(|e| panic!("{name} is not XML: {e}"));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg", "{name}");
    assert_eq!(root.tag_name().namespace(), Some("http://www.w3.org/2000/svg"));
    let mut n = BTreeMap::new();
    let mut texts = Vec::new();
    for e in root.descendants().filter(|e| e.is_element()) {
        if let Some(c) = e.attribute("class") {
            *n.entry(c.to_string()).or_insert(0) += 1;
        }
        if e.tag_name().name() == "text" {
            texts.push(e.text().unwrap_or_default().to_string());
        }
    }
    (n, texts)
}

fn has_text(texts: &[String], s: &str) -> bool {
    texts.iter().any(|t| t.contains(s))
}

#[test]
fn seven_figures_are_written() {
    let names: Vec<&str> = plotted().keys().map(|s| s.as_str()).collect();
    assert_eq!(
        names,
        [
            "coverage.svg",
            "fig3_assignment.svg",
            "fig4_converging.svg",
            "fig5_min_distance.svg",
            "fig6_final.svg",
            "fig7_uav_paths.svg",
            "phi_g.svg"
        ]
    );
}

#[test]
fn fig3_has_38_guards_38_assignments_and_crosses() {
    let (n, t) = classes("fig3_assignment.svg");
    assert_eq!(n["guard"], 38);
    assert_eq!(n["assignment"], 38);
    assert_eq!(n["ugv"], 38);
    assert_eq!(n["sensor-ray"], 2 * 38);
    assert_eq!(n["legend-guard"], 1);
    assert!(has_text(&t, "x [m]") && has_text(&t, "y [m]"), "{t:?}");
    assert!(has_text(&t, "guard points") && has_text(&t, "Fig. 3"));
}

#[test]
fn fig4_and_fig6_show_the_ugvs() {
    let (n, t) = classes("fig4_converging.svg");
    assert_eq!(n["guard"], 38);
    assert_eq!(n["ugv"], 38);
    assert_eq!(n["ugv-trail"], 38);
    assert_eq!(n["sensor-ray"], 76);
    assert!(has_text(&t, "Fig. 4"));
    let (n, t) = classes("fig6_final.svg");
    assert_eq!(n["ugv"], 38);
    assert_eq!(n["sensor-ray"], 76);
    assert_eq!(n["column"], 4);
    for k in 1..=4 {
        assert!(has_text(&t, &format!("column {k}")));
    }
}

#[test]
fn fig5_has_the_distance_and_both_radii() {
    let (n, t) = classes("fig5_min_distance.svg");
    assert_eq!(n["min-distance"], 1);
    assert_eq!(n["protected-radius"], 1);
    assert_eq!(n["sensing-zone"], 1);
    assert_eq!(n["go"], 1);
    assert!(has_text(&t, "t [s]") && has_text(&t, "protected radius R = 100 m") && has_text(&t, "eps = 200 m"));
}

#[test]
fn fig7_marks_the_four_column_switches() {
    let (n, t) = classes("fig7_uav_paths.svg");
    assert_eq!(n["switch"], 4);
    // each UAV's path, cut where it leaves the view
    assert!(n["uav-path"] >= 3, "{n:?}");
    assert_eq!(n["legend-uav-path"], 3);
    // numbered rings, explained beside the map with each leg's column
    for k in 1..=4 {
        assert!(has_text(&t, &k.to_string()), "{t:?}");
        assert!(t.iter().any(|s| s.trim().starts_with(&format!("{k}: column "))), "{t:?}");
    }
}

#[test]
fn phi_g_has_the_threshold_and_the_go() {
    let (n, t) = classes("phi_g.svg");
    assert_eq!(n["threshold"], 1);
    assert_eq!(n["go"], 1);
    assert_eq!(n["phi-g"], 1);
    assert!(has_text(&t, "1e-3"), "{t:?}");
}

#[test]
fn coverage_matches_the_world_and_marks_the_detection() {
    let f = full();
    let (n, t) = classes("coverage.svg");
    assert_eq!(n["coverage-bar"], 4);
    assert_eq!(n["target-track"], 1);
    assert_eq!(n["target-start"], 1);
    assert_eq!(n["detection"], 1);
    assert!(has_text(&t, "found by"));
    let (v, model) = cordon::replay::open(&f.dir).unwrap();
    let mut fig = FigureRecorder::new(&model, true);
    cordon::replay::replay(v, &model, &mut [&mut fig]).unwrap();
    fig.end_of_ticks();
    let cov = &fig.coverage;
    assert_eq!(cov.fractions(), f.coverage);
    for (r, c) in cov.rasters().iter().zip(&f.coverage) {
        assert_eq!(r.fraction(), *c);
    }
    // the detection recomputed from the stream of ticks is the world's
    assert_eq!(fig.detection(), f.detection);
}

#[test]
fn a_truncated_run_still_plots() {
    let f = full();
    let d = tmp("plot-cut");
    let bytes = std::fs::read(f.dir.join(RUN_BIN)).unwrap();
    std::fs::write(d.join(RUN_BIN), &bytes[..bytes.len() / 3]).unwrap();
    let files = plot_run(&d).unwrap();
    assert_eq!(files.len(), 7);
    let s = std::fs::read_to_string(d.join("figures/fig3_assignment.svg")).unwrap();
    assert!(s.contains("(run.bin truncated)"));
    assert!(plot_run(Path::new("/nonexistent/run")).unwrap_err().to_string().contains("run.bin"));
}

#[test]
fn a_run_stopped_before_the_go_plots_without_go_marks() {
    let s = super::fixture::stopped();
    let files = plot_run(&s.dir).unwrap();
    assert_eq!(files.len(), 7);
    let read = |f: &str| std::fs::read_to_string(s.dir.join("figures").join(f)).unwrap();
    for f in &files {
        roxmltree::Document::parse(&std::fs::read_to_string(f).unwrap()).unwrap();
    }
    let go = s.go;
    if !go {
        assert!(!read("phi_g.svg").contains("class=\"go\""));
        assert!(!read("fig7_uav_paths.svg").contains("class=\"switch\""));
        assert!(read("fig6_final.svg").contains("no go"));
    }
    assert!(read("coverage.svg").contains("class=\"detection\""));
}
