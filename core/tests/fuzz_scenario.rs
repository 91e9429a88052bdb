//! Fuzzing the scenario parser with generated TOML (bounded: PROPTEST_CASES, default
//! 256 per property). Whatever the input, `parse` returns Ok or one clear line naming
//! the file — it never panics.

use cordon_core::scenario::{all_keys, parse};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use std::sync::{Once, OnceLock};

/// Every declared key (`section.key`) plus keys that do not exist, per section.
fn keys() -> &'static [(String, Vec<String>)] {
    static KEYS: OnceLock<Vec<(String, Vec<String>)>> = OnceLock::new();
    KEYS.get_or_init(|| {
        let mut by: Vec<(String, Vec<String>)> = Vec::new();
        for k in all_keys() {
            let Some((sec, key)) = k.split_once('.') else { continue };
            match by.iter_mut().find(|(s, _)| s == sec) {
                Some((_, v)) => v.push(key.to_string()),
                None => by.push((sec.to_string(), vec![key.to_string()])),
            }
        }
        by.iter_mut().for_each(|(_, v)| v.push("bogus".to_string()));
        by.push(("extra".to_string(), vec!["x".to_string()]));
        by
    })
}

/// Bounded and reproducible: a fixed seed unless PROPTEST_RNG_SEED is set, and an
/// address-space cap, so that an input which makes the parser allocate without bound
/// fails this test (with a seed to replay) instead of exhausting the machine.
fn config() -> ProptestConfig {
    let base = ProptestConfig::default();
    let seeded = std::env::var_os("PROPTEST_RNG_SEED").is_some();
    ProptestConfig { rng_seed: if seeded { base.rng_seed } else { RngSeed::Fixed(20_261_215) }, ..base }
}

/// At most 4 GiB of address space for this test process (the parser needs a few MiB).
fn cap_memory() {
    static CAP: Once = Once::new();
    CAP.call_once(|| {
        let lim = libc::rlimit { rlim_cur: 4 << 30, rlim_max: 4 << 30 };
        // SAFETY: setrlimit on this process with a valid struct.
        let r = unsafe { libc::setrlimit(libc::RLIMIT_AS, &lim) };
        assert_eq!(r, 0, "setrlimit(RLIMIT_AS)");
    });
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<i64>().prop_map(|v| v.to_string()),
        (0i64..5000).prop_map(|v| v.to_string()),
        any::<f64>().prop_map(|v| if v.is_finite() { format!("{v:?}") } else { "nan".into() }),
        (-1e4f64..1e4).prop_map(|v| format!("{v:?}")),
        prop_oneof![Just("inf"), Just("-inf"), Just("nan"), Just("1e308"), Just("-0.0")].prop_map(String::from),
        any::<bool>().prop_map(|v| v.to_string()),
        "[a-z_\"]{0,12}".prop_map(|v| format!("{v:?}")),
        prop_oneof![
            Just("\"columns\""),
            Just("\"cells\""),
            Just("\"local\""),
            Just("\"evasive\""),
            Just("\"random\""),
            Just("\"auction\"")
        ]
        .prop_map(String::from),
        (any::<f64>(), any::<f64>()).prop_map(|(a, b)| format!("[{a:?}, {b:?}]").replace("NaN", "nan")),
        Just("{ a = 1 }".to_string()),
        Just("[]".to_string()),
    ]
}

fn document() -> impl Strategy<Value = String> {
    let n = keys().len();
    let entry = (0..n, 0usize..16, value());
    prop::collection::vec(entry, 0..30).prop_map(move |entries| {
        let mut by_section: Vec<Vec<String>> = vec![Vec::new(); n];
        for (s, k, v) in entries {
            let keys = &keys()[s].1;
            let key = &keys[k % keys.len()];
            if !by_section[s].iter().any(|l| l.starts_with(&format!("{key} ="))) {
                by_section[s].push(format!("{key} = {v}"));
            }
        }
        let mut doc = String::new();
        for (i, lines) in by_section.iter().enumerate() {
            if !lines.is_empty() {
                doc.push_str(&format!("[{}]\n{}\n", keys()[i].0, lines.join("\n")));
            }
        }
        doc
    })
}

fn check(src: &str) {
    match parse(src, "fuzz.toml", "fuzz", &[]) {
        Ok(s) => {
            // a valid scenario round-trips through its resolved form
            let again = parse(&s.to_toml(), "resolved.toml", "fuzz", &[]).expect("resolved form parses");
            assert_eq!(again, s);
        }
        Err(e) => {
            let line = e.to_string();
            assert!(line.starts_with("fuzz.toml") || line.starts_with("--set"), "{line}");
            assert!(!line.contains('\n'), "{line}");
        }
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn generated_scenarios_never_panic(doc in document()) {
        cap_memory();
        check(&doc);
    }

    #[test]
    fn valid_base_with_one_mutation_never_panics(s in 0..keys().len() - 1, k in 0usize..16, v in value()) {
        cap_memory();
        let (section, keys) = &keys()[s];
        let key = &keys[k % keys.len()];
        let base = [
            ("area", "columns = 4\ncolumn_width = 375.0\nheight = 1500.0"),
            ("ugv", "count = 38"),
            ("uav", "count = 3"),
        ];
        let mut doc = String::new();
        let mut placed = false;
        for (sec, body) in base {
            doc.push_str(&format!("[{sec}]\n"));
            for line in body.lines() {
                if sec == section && line.starts_with(&format!("{key} =")) {
                    continue;
                }
                doc.push_str(line);
                doc.push('\n');
            }
            if sec == section {
                doc.push_str(&format!("{key} = {v}\n"));
                placed = true;
            }
        }
        if !placed {
            doc.push_str(&format!("[{section}]\n{key} = {v}\n"));
        }
        check(&doc);
    }

    #[test]
    fn arbitrary_text_never_panics(src in "\\PC{0,200}") {
        cap_memory();
        check(&src);
    }
}

/// The input that once asked for a 4.8 GB allocation (issue 7): refused by the count.
#[test]
fn a_tiny_guard_spacing_is_refused_before_any_point_is_made() {
    cap_memory();
    let base = "[area]\ncolumns = 4\ncolumn_width = 375.0\nheight = 1500.0\n[ugv]\ncount = 38\n[uav]\ncount = 3\n";
    let e = parse(base, "paper.toml", "paper", &["area.guard_spacing=1e-5".into()]).unwrap_err();
    assert_eq!(e.key, "area.guard_spacing", "{e}");
    assert!(e.message.contains("guard points: allowed at most"), "{e}");
    let e = parse(
        "[area]\nlayout = \"cells\"\ncells = 64\ncolumn_width = 1e7\n[ugv]\ncount = 38\ndetection_range = 1e-300\n[uav]\ncount = 3\n",
        "cells.toml",
        "cells",
        &[],
    )
    .unwrap_err();
    assert_eq!(e.key, "ugv.detection_range", "{e}");
}
