//! Unit tests of parsing, defaults, overrides and errors.

use super::*;

const PAPER: &str = r#"
[area]
columns = 4
column_width = 375.0
height = 1500.0
[ugv]
count = 38
[uav]
count = 3
"#;

fn err(src: &str) -> ScenarioError {
    parse(src, "bad.toml", "bad", &[]).unwrap_err()
}

#[test]
fn defaults_fill_in_and_round_trip_through_resolved_toml() {
    let s = parse(PAPER, "p.toml", "p", &[]).unwrap();
    assert_eq!(s.run.name, "p");
    assert_eq!(s.ugv.length_unit, 100.0);
    assert_eq!(s.uav.footprint_width, 125.0);
    assert_eq!(s.partition().unwrap().guard_points.len(), 38);
    let again = parse(&s.to_toml(), "r.toml", "other", &[]).unwrap();
    assert_eq!(again, s);
}

#[test]
fn overrides_apply_and_bad_ones_are_named() {
    let s =
        parse(PAPER, "p.toml", "p", &["comm.nav=local".into(), "run.seed=9".into(), "target.start=[1.0, 2.0]".into()])
            .unwrap();
    assert_eq!(s.comm.nav, Nav::Local);
    assert_eq!(s.run.seed, 9);
    assert_eq!(s.target.start.point(), Some([1.0, 2.0]));
    let e = parse(PAPER, "p.toml", "p", &["nonsense".into()]).unwrap_err();
    assert_eq!(e.file, "--set");
}

#[test]
fn errors_name_file_and_key() {
    let e = err(&format!("{PAPER}\n[comm]\nfoo = 1\n"));
    assert!(e.to_string().starts_with("bad.toml: comm"), "{e}");
    assert!(e.to_string().contains("foo"), "{e}");
    let e = err(&PAPER.replace("count = 38", "count = \"many\""));
    assert_eq!(e.key, "ugv.count", "{e}");
    let e = err(&PAPER.replace("count = 38", "count = -3"));
    assert_eq!(e.key, "ugv.count", "{e}");
    let e = err(&PAPER.replace("count = 38", "count = 30"));
    assert_eq!(e.key, "ugv.count", "{e}");
    assert!(e.message.contains("38"), "{e}");
    let e = err(&PAPER.replace("count = 3\n", "count = 3\nfootprint_width = 100.0\n"));
    assert_eq!(e.key, "uav.footprint_width", "{e}");
    let e = err(&PAPER.replace("count = 38", "count = 38\nprotected_radius = 200.0"));
    assert_eq!(e.key, "ugv.protected_radius", "{e}");
    let e = err(&PAPER.replace("height = 1500.0", "height = -1.0"));
    assert_eq!(e.key, "area.height", "{e}");
    let e = err(&PAPER.replace("height = 1500.0", "height = nan"));
    assert_eq!(e.key, "area.height", "{e}");
    let e = err(&PAPER.replace("columns = 4\n", ""));
    assert_eq!(e.key, "area.columns", "{e}");
    let e = err("[area\ncolumns = 4");
    assert!(e.message.contains("line 1"), "{e}");
    assert!(!e.to_string().contains('\n'));
}
