//! Fuzzing the scenario parser with generated TOML (bounded: PROPTEST_CASES, default
//! 256 per property). Whatever the input, `parse` returns Ok or one clear line naming
//! the file — it never panics.

use cordon_core::scenario::parse;
use proptest::prelude::*;

const KEYS: &[(&str, &[&str])] = &[
    ("run", &["name", "seed", "dt", "max_time", "stop_on_detection", "log_every", "bogus"]),
    ("area", &["layout", "columns", "cells", "column_width", "height", "guard_spacing"]),
    (
        "ugv",
        &[
            "count",
            "max_speed",
            "detection_range",
            "sensing_zone",
            "protected_radius",
            "length_unit",
            "k",
            "gain",
            "go_threshold",
            "assignment",
            "init_radius",
        ],
    ),
    (
        "uav",
        &[
            "count",
            "footprint_width",
            "formation_spacing",
            "cruise_speed",
            "lateral_gain",
            "turn_margin",
            "sensing_zone",
            "protected_radius",
            "length_unit",
            "k",
            "gain",
            "max_accel",
            "init_x",
            "init_y",
            "init_speed",
        ],
    ),
    ("target", &["motion", "speed", "start", "turn_rate"]),
    ("comm", &["nav", "delay_ticks", "drop_prob", "range"]),
    ("extra", &["x"]),
];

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
    let entry = (0..KEYS.len(), 0usize..16, value());
    prop::collection::vec(entry, 0..30).prop_map(|entries| {
        let mut by_section: Vec<Vec<String>> = vec![Vec::new(); KEYS.len()];
        for (s, k, v) in entries {
            let keys = KEYS[s].1;
            let key = keys[k % keys.len()];
            if !by_section[s].iter().any(|l| l.starts_with(&format!("{key} ="))) {
                by_section[s].push(format!("{key} = {v}"));
            }
        }
        let mut doc = String::new();
        for (i, lines) in by_section.iter().enumerate() {
            if !lines.is_empty() {
                doc.push_str(&format!("[{}]\n{}\n", KEYS[i].0, lines.join("\n")));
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
    #[test]
    fn generated_scenarios_never_panic(doc in document()) {
        check(&doc);
    }

    #[test]
    fn valid_base_with_one_mutation_never_panics(s in 0..KEYS.len() - 1, k in 0usize..16, v in value()) {
        let keys = KEYS[s].1;
        let key = keys[k % keys.len()];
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
                if sec == KEYS[s].0 && line.starts_with(&format!("{key} =")) {
                    continue;
                }
                doc.push_str(line);
                doc.push('\n');
            }
            if sec == KEYS[s].0 {
                doc.push_str(&format!("{key} = {v}\n"));
                placed = true;
            }
        }
        if !placed {
            doc.push_str(&format!("[{}]\n{key} = {v}\n", KEYS[s].0));
        }
        check(&doc);
    }

    #[test]
    fn arbitrary_text_never_panics(src in "\\PC{0,200}") {
        check(&src);
    }
}
