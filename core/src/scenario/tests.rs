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

/// A law's own keys (`[ugv.<law>]`) are kept as written, set with `--set
/// ugv.<law>.key=v`, and written back after the rest by `to_toml`.
#[test]
fn law_tables_are_kept_overridden_and_round_trip() {
    let src = format!("{PAPER}controller = \"dnf\"\n[ugv.dnf]\ngain = 1.0\n");
    let s = parse(&src, "p.toml", "p", &["ugv.dnf.k=8".into(), "uav.mine.x=2".into()]).unwrap();
    assert_eq!(s.uav.controller, "dnf");
    assert_eq!(s.ugv.controller, "paper");
    let dnf = &s.laws["ugv.dnf"];
    assert_eq!(dnf.get("gain"), Some(&toml::Value::Float(1.0)));
    assert_eq!(dnf.get("k"), Some(&toml::Value::Integer(8)));
    assert!(s.laws.contains_key("uav.mine"));
    let again = parse(&s.to_toml(), "r.toml", "p", &[]).unwrap();
    assert_eq!(again, s);
    // no law table: the resolved form ends with the declared sections
    assert!(!parse(PAPER, "p.toml", "p", &[]).unwrap().to_toml().contains("[ugv."));
    let e = err(&format!("{PAPER}[ugv.\"Bad Name\"]\nx = 1\n"));
    assert_eq!(e.key, "ugv.Bad Name", "{e}");
    let e = err(&PAPER.replace("count = 38", "count = 38\ncontroller = \"\""));
    assert_eq!(e.key, "ugv.controller", "{e}");
    // a table given to a declared key is that key's error, not a law
    let e = err(&PAPER.replace("count = 38", "count = 38\nk = { a = 1 }"));
    assert_eq!(e.key, "ugv.k", "{e}");
}
