//! `cordon sweep --shard I/N` and `cordon sweep merge` (issue 12, batches over a
//! cluster): three shards merged are the unsharded sweep byte for byte; shards that are
//! not one sweep, or do not cover its seeds exactly once, exit 2 naming the directory.

use cordon_testkit::{cordon, tmpdir};
use std::fs;
use std::path::Path;
use std::process::Output;

const SEEDS: &str = "1..10";

fn ok(out: Output) -> Output {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    out
}

/// `cordon sweep` of the paper scenario over SEEDS into `dir`, with `extra` arguments.
fn sweep(dir: &Path, extra: &[&str]) -> Output {
    let d = dir.to_string_lossy().to_string();
    let mut args = vec!["sweep", "scenarios/paper.toml", "--seeds", SEEDS, "--jobs", "2", "--out", &d];
    args.extend(extra);
    cordon(&args)
}

fn merge(dirs: &[&Path], out: &Path) -> Output {
    let mut args: Vec<String> = vec!["sweep".into(), "merge".into()];
    args.extend(dirs.iter().map(|d| d.to_string_lossy().to_string()));
    args.extend(["--out".into(), out.to_string_lossy().to_string()]);
    cordon(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

/// Exit 2, and the message names `dir` (by its last component).
fn refused(out: Output, dir: &Path, what: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{what}: {err}");
    let name = dir.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    assert!(err.contains(&name), "{what}: the message does not name {name}: {err}");
}

#[test]
fn three_shards_merged_are_the_unsharded_sweep_byte_for_byte() {
    let d = tmpdir("sweep-shard");
    let whole = d.join("whole");
    let table = ok(sweep(&whole, &[])).stdout;
    let shards: Vec<_> = (1..=3).map(|i| d.join(format!("shard-{i}"))).collect();
    for (i, s) in shards.iter().enumerate() {
        let out = ok(sweep(s, &["--shard", &format!("{}/3", i + 1)]));
        assert!(out.stdout.is_empty(), "a shard prints no table (it has no aggregate)");
        assert!(!s.join("aggregate.json").exists());
    }
    // strided: shard 2 of 1..10 in 3 is seeds 2, 5, 8
    let csv = fs::read_to_string(shards[1].join("seeds.csv")).expect("seeds.csv");
    let seeds: Vec<&str> = csv.lines().skip(1).filter_map(|l| l.split(',').next()).collect();
    assert_eq!(seeds, ["2", "5", "8"]);
    // in any order
    let merged = d.join("merged");
    let out = ok(merge(&[&shards[2], &shards[0], &shards[1]], &merged));
    for f in ["seeds.csv", "aggregate.json"] {
        let (a, b) = (fs::read(whole.join(f)).expect(f), fs::read(merged.join(f)).expect(f));
        assert!(a == b, "{f}: the merged sweep differs from the unsharded one");
    }
    assert_eq!(String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&table), "the table differs");
    assert!(String::from_utf8_lossy(&table).contains("| paper | 10 |"));
    // a merge again into the same directory replaces its files, as a sweep does
    ok(merge(&[&shards[0], &shards[1], &shards[2]], &merged));
    assert!(fs::read(merged.join("aggregate.json")).ok() == fs::read(whole.join("aggregate.json")).ok());

    // a shard of another scenario (another --set), of another N, missing, twice, or repeated
    let other = d.join("other-2");
    ok(sweep(&other, &["--shard", "2/3", "--set", "run.max_time=300.0"]));
    let four = d.join("four-2");
    ok(sweep(&four, &["--shard", "2/4"]));
    let copy = d.join("copy-1");
    fs::create_dir_all(&copy).expect("mkdir");
    for f in ["seeds.csv", "shard.json", "resolved.toml"] {
        fs::copy(shards[0].join(f), copy.join(f)).expect("copy");
    }
    let bad = d.join("bad");
    refused(merge(&[&shards[0], &other, &shards[2]], &bad), &other, "different scenario");
    refused(merge(&[&shards[0], &four, &shards[2]], &bad), &four, "different N");
    refused(merge(&[&shards[0], &shards[2]], &bad), &shards[0], "shard 2 missing");
    refused(merge(&[&shards[0], &shards[1], &shards[2], &copy], &bad), &copy, "shard 1 twice");
    refused(merge(&[&shards[0], &shards[1], &shards[1], &shards[2]], &bad), &shards[1], "a dir twice");
    refused(merge(&[&shards[0], &shards[1], &whole], &bad), &whole, "not a shard");
    // a shard whose rows are not its slice (seed 4 cut from shard 1)
    let cut = d.join("cut-1");
    fs::create_dir_all(&cut).expect("mkdir");
    for f in ["shard.json", "resolved.toml"] {
        fs::copy(shards[0].join(f), cut.join(f)).expect("copy");
    }
    let rows = fs::read_to_string(shards[0].join("seeds.csv")).expect("csv");
    let kept: Vec<&str> = rows.lines().filter(|l| !l.starts_with("4,")).collect();
    fs::write(cut.join("seeds.csv"), kept.join("\n") + "\n").expect("write");
    refused(merge(&[&cut, &shards[1], &shards[2]], &bad), &cut, "a row cut");
    assert!(!bad.exists(), "a refused merge wrote {}", bad.display());
    // nothing already written is lost: a merge into a shard, a sweep over a shard, a shard
    // over a whole sweep are refused
    let before = fs::read(shards[0].join("seeds.csv")).expect("csv");
    refused(merge(&[&shards[0], &shards[1], &shards[2]], &shards[0]), &shards[0], "merge into a shard");
    refused(sweep(&shards[0], &[]), &shards[0], "a sweep over a shard");
    assert!(fs::read(shards[0].join("seeds.csv")).ok() == Some(before));
    refused(sweep(&whole, &["--shard", "1/3"]), &whole, "a shard over a whole sweep");
    assert!(fs::read(whole.join("seeds.csv")).ok() == fs::read(merged.join("seeds.csv")).ok());
}

#[test]
fn bad_shard_values_exit_2_naming_the_flag() {
    let dir = tmpdir("shard-bad").join("sweep");
    let d = dir.to_string_lossy().to_string();
    for (v, range) in [("0/3", "1 <= I <= N"), ("4/3", "1 <= I <= N"), ("x", "1 <= I <= N"), ("1/11", "1 to 10")] {
        let out = cordon(&["sweep", "scenarios/paper.toml", "--seeds", SEEDS, "--shard", v, "--out", &d]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--shard {v}: {err}");
        assert!(err.contains("--shard") && err.contains(range), "--shard {v}: {err}");
        assert!(!dir.exists(), "--shard {v}: nothing written");
    }
}
