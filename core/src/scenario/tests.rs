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

/// A fresh folder for a test's start files.
fn start_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("cordon-start-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `n` points on a line `gap` m apart, as CSV rows.
fn line_rows(n: usize, gap: f64) -> String {
    (0..n).map(|i| format!("{},-500\n", i as f64 * gap)).collect()
}

#[test]
fn the_default_start_is_the_disc_at_the_origin_and_round_trips() {
    let s = parse(PAPER, "p.toml", "p", &[]).unwrap();
    assert_eq!(s.ugv.start(), UgvStart::Disc { centre: crate::V2::zeros(), radius: 4500.0 });
    assert_eq!(s.uav.start(), UavStart::Box { x: [-3000.0, 3000.0], y: [-7500.0, -1500.0] });
    let t = s.to_toml();
    assert!(t.contains("init_centre = [0.0, 0.0]") && t.contains("init_radius = 4500.0"), "{t}");
    assert!(!t.contains("init_box") && !t.contains("init_positions") && !t.contains("init_file"), "{t}");
}

#[test]
fn a_box_around_a_centre_resolves_and_round_trips() {
    let src = PAPER.replace("count = 38", "count = 38\ninit_box = [2200.0, 2200.0]\ninit_centre = [3000.0, 0.0]");
    let s = parse(&src, "p.toml", "p", &[]).unwrap();
    assert_eq!(s.ugv.start(), UgvStart::Box { centre: crate::V2::new(3000.0, 0.0), size: [2200.0, 2200.0] });
    assert_eq!(s.ugv.init_radius, None, "a box has no radius");
    assert_eq!(parse(&s.to_toml(), "r.toml", "p", &[]).unwrap(), s);
    // a --set box replaces the file's disc
    let src = PAPER.replace("count = 38", "count = 38\ninit_radius = 4000.0");
    let s = parse(&src, "p.toml", "p", &["ugv.init_box=[2200, 2200]".into()]).unwrap();
    assert!(matches!(s.ugv.start(), UgvStart::Box { .. }));
    // the centre keeps the file's radius
    let s = parse(&src, "p.toml", "p", &["ugv.init_centre=[15000, 0]".into()]).unwrap();
    assert_eq!(s.ugv.start(), UgvStart::Disc { centre: crate::V2::new(15000.0, 0.0), radius: 4000.0 });
}

#[test]
fn region_refusals_name_the_key_and_the_range() {
    let with = |extra: &str| err(&PAPER.replace("count = 38", &format!("count = 38\n{extra}")));
    let e = with("init_box = [1200.0, 1200.0]");
    assert_eq!(e.key, "ugv.init_box", "{e}");
    assert!(e.message.contains("allowed width x height >= ") && e.message.contains("2185"), "{e}");
    let e = with("init_box = [0.0, 100.0]");
    assert_eq!(e.key, "ugv.init_box", "{e}");
    assert!(e.message.contains("(0, "), "{e}");
    let e = with("init_centre = [nan, 0.0]");
    assert_eq!(e.key, "ugv.init_centre", "{e}");
    let e = with("init_centre = [9999000.0, 0.0]");
    assert_eq!(e.key, "ugv.init_radius", "{e}");
    assert!(e.message.contains("|centre| + half-size <= 10000000"), "{e}");
    let e = with("init_radius = 4500.0\ninit_box = [3000.0, 3000.0]");
    assert_eq!(e.key, "ugv.init_box", "{e}");
    assert!(e.message.contains("given with ugv.init_radius"), "{e}");
    let e = with("init_centre = [0.0, 0.0]\ninit_positions = [[0.0, 0.0]]");
    assert_eq!(e.key, "ugv.init_positions", "{e}");
    // two --set of different kinds are still an error
    let e =
        parse(PAPER, "p.toml", "p", &["ugv.init_box=[3000, 3000]".into(), "ugv.init_radius=4000".into()]).unwrap_err();
    assert_eq!(e.key, "ugv.init_box", "{e}");
}

#[test]
fn a_start_file_resolves_into_inline_positions_that_reproduce_it() {
    let d = start_dir("file");
    std::fs::write(d.join("line.csv"), format!("# a line\nx,y\n{}", line_rows(38, 250.0))).unwrap();
    std::fs::write(d.join("uav.csv"), "x, y, vx, vy\n0,-3000,1,2\n100,-3000,0,0\n\n200,-3000,-22.2,3\n").unwrap();
    let src = PAPER
        .replace("count = 38", "count = 38\ninit_file = \"line.csv\"")
        .replace("count = 3\n", "count = 3\ninit_file = \"uav.csv\"\n");
    let file = d.join("s.toml").display().to_string();
    let s = parse(&src, &file, "s", &[]).unwrap();
    let UgvStart::At(p) = s.ugv.start() else { panic!("{:?}", s.ugv.start()) };
    assert_eq!(p.len(), 38);
    assert_eq!((p[0], p[37]), ([0.0, -500.0], [9250.0, -500.0]));
    assert_eq!(s.ugv.init_file, None, "the file is read, not kept");
    let UavStart::At(rows) = s.uav.start() else { panic!() };
    assert_eq!(rows[2], vec![200.0, -3000.0, -22.2, 3.0]);
    let t = s.to_toml();
    assert!(!t.contains("init_file") && !t.contains("init_radius") && !t.contains("init_x"), "{t}");
    // the resolved form needs no file: parsed from anywhere, it is the same scenario
    assert_eq!(parse(&t, "elsewhere/resolved.toml", "s", &[]).unwrap(), s);
    // a --set file on a scenario with a disc replaces the disc; relative to the scenario's folder
    let disc = PAPER.replace("count = 38", "count = 38\ninit_radius = 4500.0");
    let s2 = parse(&disc, &file, "s", &["ugv.init_file=line.csv".into()]).unwrap();
    assert_eq!(s2.ugv.init_positions, s.ugv.init_positions);
}

#[test]
fn start_file_refusals_name_the_file_the_line_and_the_range() {
    let d = start_dir("refusals");
    let file = d.join("s.toml").display().to_string();
    let ugv = |csv: &str| {
        std::fs::write(d.join("u.csv"), csv).unwrap();
        let src = PAPER.replace("count = 38", "count = 38\ninit_file = \"u.csv\"");
        let e = parse(&src, &file, "s", &[]).unwrap_err();
        assert_eq!(e.key, "ugv.init_file", "{e}");
        assert!(e.message.contains("u.csv"), "{e}");
        e.message
    };
    let ok = format!("x,y\n{}", line_rows(38, 250.0));
    let m = ugv(&ok.replace("x,y", "a,b"));
    assert!(m.contains("line 1") && m.contains("allowed `x,y`"), "{m}");
    let m = ugv(&ok.replacen("250,-500", "250,oops", 1));
    assert!(m.contains("line 3") && m.contains("not a number"), "{m}");
    let m = ugv(&ok.replacen("250,-500", "250,-500,7", 1));
    assert!(m.contains("line 3: 3 fields: allowed 2"), "{m}");
    let m = ugv(&ok.replacen("250,-500", "inf,-500", 1));
    assert!(m.contains("line 3: x = inf is out of range: allowed [-10000000, 10000000]"), "{m}");
    let m = ugv(&ok.replacen("250,-500", "2e7,-500", 1));
    assert!(m.contains("line 3") && m.contains("out of range"), "{m}");
    let m = ugv(&ok.replacen("250,-500", "100,-500", 1));
    assert!(m.contains("line 2") && m.contains("line 3") && m.contains("allowed > ugv.sensing_zone = 200"), "{m}");
    let m = ugv(&format!("x,y\n{}", line_rows(37, 250.0)));
    assert!(m.contains("37 rows: allowed exactly ugv.count = 38"), "{m}");
    let m = ugv(&format!("x,y\n{}", line_rows(39, 250.0)));
    assert!(m.contains("line 40: more than 38 rows"), "{m}");
    let m = ugv("");
    assert!(m.contains("empty"), "{m}");
    let src = PAPER.replace("count = 38", "count = 38\ninit_file = \"missing.csv\"");
    let e = parse(&src, &file, "s", &[]).unwrap_err();
    assert!(e.to_string().contains("ugv.init_file: ") && e.message.contains("missing.csv: cannot read"), "{e}");
    // a file and a region, a file and inline positions
    let src = PAPER.replace("count = 38", "count = 38\ninit_file = \"u.csv\"\ninit_box = [3000.0, 3000.0]");
    assert_eq!(parse(&src, &file, "s", &[]).unwrap_err().key, "ugv.init_file");
    let src = PAPER.replace("count = 38", "count = 38\ninit_file = \"u.csv\"\ninit_positions = [[0.0, 0.0]]");
    assert_eq!(parse(&src, &file, "s", &[]).unwrap_err().key, "ugv.init_positions");
    // the UAVs: their separation, their speed bound, their header, their count, a box too
    let uav = |csv: &str, extra: &str| {
        std::fs::write(d.join("a.csv"), csv).unwrap();
        let src = PAPER.replace("count = 3\n", &format!("count = 3\ninit_file = \"a.csv\"\n{extra}"));
        let e = parse(&src, &file, "s", &[]).unwrap_err();
        (e.key, e.message)
    };
    let (k, m) = uav("x,y\n0,0\n40,0\n100,0\n", "");
    assert!(k == "uav.init_file" && m.contains("allowed > uav.sensing_zone = 50"), "{k}: {m}");
    let (k, m) = uav("x,y,vx,vy\n0,0,0,0\n100,0,30,0\n200,0,0,0\n", "");
    assert!(k == "uav.init_file" && m.contains("line 3: vx = 30 is out of range: allowed [-uav.init_speed"), "{m}");
    let (_, m) = uav("x,y,vx\n0,0,0\n", "");
    assert!(m.contains("allowed `x,y` or `x,y,vx,vy`"), "{m}");
    let (_, m) = uav("x,y\n0,0\n100,0\n", "");
    assert!(m.contains("2 rows: allowed exactly uav.count = 3"), "{m}");
    let (k, _) = uav("x,y\n0,0\n100,0\n200,0\n", "init_x = [0.0, 1000.0]");
    assert_eq!(k, "uav.init_file");
}

#[test]
fn inline_positions_are_checked_like_a_file() {
    let pos = |n: usize, gap: f64| {
        let rows: Vec<String> = (0..n).map(|i| format!("[{:?}, 0.0]", i as f64 * gap)).collect();
        format!("[{}]", rows.join(", "))
    };
    let ugv = |p: String| {
        parse(&PAPER.replace("count = 38", &format!("count = 38\ninit_positions = {p}")), "p.toml", "p", &[])
    };
    let s = ugv(pos(38, 250.0)).unwrap();
    assert_eq!(s.ugv.start(), UgvStart::At(&s.ugv.init_positions.clone().unwrap()));
    let e = ugv(pos(37, 250.0)).unwrap_err();
    assert!(e.key == "ugv.init_positions" && e.message.contains("37 rows: allowed exactly ugv.count = 38"), "{e}");
    let e = ugv(pos(38, 150.0)).unwrap_err();
    assert!(e.message.contains("row 1 (0, 0) and row 2 (150, 0) are 150 m apart"), "{e}");
    let e = ugv(pos(38, 250.0).replace("[250.0, 0.0]", "[inf, 0.0]")).unwrap_err();
    assert!(e.message.contains("row 2: x = inf is out of range"), "{e}");
    let uav = |p: &str| {
        parse(&PAPER.replace("count = 3\n", &format!("count = 3\ninit_positions = {p}\n")), "p.toml", "p", &[])
    };
    let s = uav("[[0.0, 0.0, 1.0, 2.0], [100.0, 0.0, 0.0, 0.0], [200.0, 0.0, 0.0, 0.0]]").unwrap();
    assert_eq!(parse(&s.to_toml(), "r.toml", "p", &[]).unwrap(), s);
    let e = uav("[[0.0, 0.0, 1.0, 2.0], [100.0, 0.0], [200.0, 0.0, 0.0, 0.0]]").unwrap_err();
    assert!(e.key == "uav.init_positions" && e.message.contains("row 2: 2 numbers"), "{e}");
    let e = uav("[[0.0, 0.0, 1.0], [100.0, 0.0, 1.0], [200.0, 0.0, 1.0]]").unwrap_err();
    assert!(e.message.contains("row 1: 3 numbers"), "{e}");
}
