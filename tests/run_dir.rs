//! Nothing a user wrote is lost: `cordon run` never writes over an earlier run (exit 2,
//! naming --force), writes through a temporary sibling renamed into place at the end,
//! and `cordon check --json` gives scripts the layout without parsing prose.

use cordon_testkit::{cordon, paper, tmpdir};
use std::fs;

fn short(dir: &str, extra: &[&str]) -> std::process::Output {
    let p = paper().to_string_lossy().to_string();
    let mut args = vec!["run", &p, "--inproc", "--out", dir, "--set", "run.max_time=5.0"];
    args.extend_from_slice(extra);
    cordon(&args)
}

#[test]
fn an_earlier_run_is_kept_unless_forced_and_foreign_files_never_touched() {
    let root = tmpdir("rundir");
    let dir = root.join("r");
    let d = dir.to_string_lossy().to_string();
    let first = short(&d, &[]);
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    let before = fs::read(dir.join("agents.csv")).expect("agents.csv");
    // again without --force: exit 2, one line naming --force, nothing touched
    let again = short(&d, &["--seed", "9"]);
    let err = String::from_utf8_lossy(&again.stderr);
    assert_eq!(again.status.code(), Some(2), "{err}");
    assert!(err.contains("--force") && err.trim_end().lines().count() == 1, "{err}");
    assert_eq!(fs::read(dir.join("agents.csv")).expect("agents.csv"), before);
    // with --force: replaced, no partial or old sibling left behind
    let forced = short(&d, &["--seed", "9", "--force"]);
    assert!(forced.status.success(), "{}", String::from_utf8_lossy(&forced.stderr));
    assert_ne!(fs::read(dir.join("agents.csv")).expect("agents.csv"), before);
    let names: Vec<String> =
        fs::read_dir(&root).expect("root").flatten().map(|e| e.file_name().to_string_lossy().to_string()).collect();
    assert_eq!(names, vec!["r".to_string()], "{names:?}");
    // a directory with someone else's files: refused even with --force
    let mine = root.join("mine");
    fs::create_dir_all(&mine).expect("mkdir");
    fs::write(mine.join("notes.txt"), "mine").expect("write");
    let out = short(&mine.to_string_lossy(), &["--force"]);
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(fs::read_to_string(mine.join("notes.txt")).expect("notes"), "mine");
    assert!(!mine.join("summary.json").exists());
}

#[test]
fn check_json_is_one_line_scripts_can_read() {
    let out = cordon(&["check", &paper().to_string_lossy(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.trim_end().lines().count(), 1, "{text}");
    let v: serde_json::Value = serde_json::from_str(&text).expect("json");
    assert_eq!(v["guard_points"], 38);
    assert_eq!(v["ugv_count"], 38);
    assert_eq!(v["uav_count"], 3);
    assert_eq!(v["run_dir"], "runs/paper-s1");
    assert_eq!(v["layout"], "columns");
}

#[test]
fn a_bad_flag_is_named_even_where_an_earlier_run_is_in_the_way() {
    let dir = tmpdir("rundir-flags").join("r");
    let d = dir.to_string_lossy().to_string();
    let first = short(&d, &[]);
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    let p = paper().to_string_lossy().to_string();
    for (flags, names) in [
        (&["--threads", "2"][..], "--threads"),
        (&["--strategy", "bogus"][..], "--strategy"),
        (&["--fault", "ugv:1"][..], "--fault"),
        (&["--external", "ugv:99"][..], "--external"),
        (&["--listen", "tcp/127.0.0.1:1", "--remote", "ugv:40"][..], "--remote"),
        (&["--listen", "tls/127.0.0.1:1", "--remote", "ugv:30"][..], "--tls-cert"),
        (&["--clock", "wall"][..], "--clock"),
    ] {
        let mut args = vec!["run", &p, "--out", &d];
        args.extend_from_slice(flags);
        let out = cordon(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flags:?}: {err}");
        assert!(err.contains(names) && !err.contains("earlier run"), "{flags:?}: the flag first: {err}");
    }
}
