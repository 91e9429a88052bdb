//! run.bin: round trip, truncation, garbage.

use super::fixture::{full, stopped, tmp};
use cordon_core::switching::Phase;
use cordon_record::detection::{detection, recompute};
use cordon_record::{parse_run, read_run, FORMAT_VERSION, RUN_BIN};

#[test]
fn a_full_run_reads_back_whole() {
    let f = full();
    let run = read_run(&f.dir.join(RUN_BIN)).unwrap();
    assert_eq!(run.truncated, None);
    assert_eq!(run.ticks.len() as u64, f.ticks);
    assert_eq!(run.end.as_ref().unwrap().ticks, f.ticks);
    assert_eq!(run.header.n_ugv, 38);
    assert_eq!(run.header.n_uav, 3);
    assert_eq!(run.header.n_guard, 38);
    assert_eq!(run.header.version, cordon_record::FORMAT_VERSION);
    assert_eq!(run.ticks.last().unwrap().globals.phase, Phase::Done);
    for (i, k) in run.ticks.iter().enumerate() {
        assert_eq!(k.frame.tick, i as u64);
    }
    // goals written once (the paper run assigns once)
    assert_eq!(run.goals.len(), 1);
    assert_eq!(run.goals[0].points.len(), 38);
    // the scenario rebuilds the same model
    let m = run.model().unwrap();
    assert_eq!(m.scenario, f.model.scenario);
    assert_eq!(m.partition, f.model.partition);
}

#[test]
fn detection_from_the_end_record_and_from_the_track_agree_with_the_world() {
    let f = full();
    let mut run = read_run(&f.dir.join(RUN_BIN)).unwrap();
    let d = f.detection.clone().expect("the paper target is found in a full mission");
    assert_eq!(detection(&run, &f.model), Some(d.clone()));
    // a full run detects before its last tick: the track alone finds the same
    assert!(d.tick + 1 < f.ticks);
    run.end = None;
    assert_eq!(recompute(&run, &f.model), Some(d));

    let s = stopped();
    let run = read_run(&s.dir.join(RUN_BIN)).unwrap();
    assert_eq!(run.truncated, None);
    let d = s.detection.clone().expect("stop_on_detection ends at a detection");
    assert_eq!(run.ticks.last().unwrap().frame.tick, d.tick);
    assert_eq!(detection(&run, &s.model), Some(d));
}

#[test]
fn a_truncated_file_reads_to_its_last_whole_tick() {
    let f = full();
    let bytes = std::fs::read(f.dir.join(RUN_BIN)).unwrap();
    let whole = parse_run(&bytes, "run.bin").unwrap();
    let n = bytes.len();
    let header_end = 16 + u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let e = parse_run(&bytes[..header_end - 1], "run.bin").unwrap_err().to_string();
    assert!(e.contains("cut inside its header"), "{e}");
    for cut in [n - 1, n - 7, n / 2 + 3, n / 3, 40_000, header_end + 2, header_end] {
        if cut >= n {
            continue;
        }
        let run = parse_run(&bytes[..cut], "run.bin").unwrap_or_else(|e| panic!("cut {cut}: {e}"));
        let msg = run.truncated.clone().expect("a cut file says so");
        assert!(run.end.is_none());
        assert!(run.ticks.len() < whole.ticks.len() || cut >= n - 60, "cut {cut}");
        assert_eq!(&whole.ticks[..run.ticks.len()], &run.ticks[..], "cut {cut}: prefix differs");
        match run.ticks.last() {
            Some(last) => {
                assert!(msg.starts_with(&format!("run.bin: truncated after tick {} (", last.frame.tick)), "{msg}")
            }
            None => assert!(msg.contains("truncated before the first tick"), "{msg}"),
        }
        assert!(msg.ends_with("trailing bytes ignored)"), "{msg}");
    }
    // a cut right after the last tick record (end record lost): every tick, 0 trailing bytes
    let end_len = {
        // the end record is the last record: find it by walking the records
        let mut pos = 12usize;
        let mut last = 0;
        while pos < n {
            let l = u32::from_le_bytes(bytes[pos..pos + 4].try_into().unwrap()) as usize;
            last = pos;
            pos += 4 + l;
        }
        n - last
    };
    let run = parse_run(&bytes[..n - end_len], "run.bin").unwrap();
    assert_eq!(run.ticks.len(), whole.ticks.len());
    let last = whole.ticks.last().unwrap().frame.tick;
    assert_eq!(
        run.truncated.as_deref(),
        Some(format!("run.bin: truncated after tick {last} (0 trailing bytes ignored)").as_str())
    );
    // read_run on a real cut file names the file
    let d = tmp("cut");
    let p = d.join(RUN_BIN);
    std::fs::write(&p, &bytes[..n / 2]).unwrap();
    let run = read_run(&p).unwrap();
    assert!(run.truncated.unwrap().starts_with(&format!("{}: truncated after tick", p.display())));
}

#[test]
fn garbage_empty_and_wrong_version_are_clear_errors() {
    let e = parse_run(&[], "run.bin").unwrap_err().to_string();
    assert!(e.contains("empty file"), "{e}");
    let e = parse_run(b"tick,t,phase\n0,0,assign\n", "run.bin").unwrap_err().to_string();
    assert!(e.contains("not a cordon run.bin"), "{e}");
    let e = parse_run(b"CORD", "run.bin").unwrap_err().to_string();
    assert!(e.contains("not a cordon run.bin"), "{e}");
    let mut v = b"CORDONRB".to_vec();
    v.extend_from_slice(&99u32.to_le_bytes());
    let e = parse_run(&v, "run.bin").unwrap_err().to_string();
    assert!(e.contains("format version 99"), "{e}");
    let mut v = b"CORDONRB".to_vec();
    v.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    assert!(parse_run(&v, "run.bin").unwrap_err().to_string().contains("header"));
    v.extend_from_slice(&5u32.to_le_bytes());
    v.extend_from_slice(&[0xFF; 5]);
    let e = parse_run(&v, "run.bin").unwrap_err().to_string();
    assert!(e.contains("header is corrupt"), "{e}");
    // pseudo-random garbage after a valid magic and version never panics
    let mut x = 0x2545F4914F6CDD1Du64;
    for len in [16usize, 64, 1000, 100_000] {
        let mut v = b"CORDONRB".to_vec();
        v.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        for _ in 0..len {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            v.push(x as u8);
        }
        assert!(parse_run(&v, "run.bin").is_err());
    }
    // a corrupt tick after a valid header: the prefix and a message
    let f = full();
    let mut bytes = std::fs::read(f.dir.join(RUN_BIN)).unwrap();
    let hl = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let first_tick = 16 + hl;
    let l = u32::from_le_bytes(bytes[first_tick..first_tick + 4].try_into().unwrap()) as usize;
    let second = first_tick + 4 + l;
    bytes[second + 4] = 0xEE; // the record's variant tag
    let run = parse_run(&bytes, "run.bin").unwrap();
    assert_eq!(run.ticks.len(), 1);
    assert!(run.truncated.unwrap().contains("corrupt record after tick 0"));
}
