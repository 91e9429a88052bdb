//! The hop breakdown of `cordon bench hosts`: the two gateways' hop logs
//! (`cordon_bus::relay::hops`, `CORDON_HOP_LOG`) turned into the time of each hop, per
//! tick, in microseconds.

use std::collections::HashMap;
use std::path::Path;

use cordon_bus::relay::codec::{TAG_CONTROLS, TAG_FRAME, TAG_GLOBALS};

use crate::BenchError;

/// When (ns) each (point, tag, tick) was passed: the last time, for the batches of
/// controls (a tick's controls may come in more than one batch; the last one counts).
pub type Stamps = HashMap<(String, u32, u64), u64>;

/// Reads `hops-home.csv` and `hops-away.csv` of `dir` into `stamps`.
pub fn read(dir: &Path, stamps: &mut Stamps) -> Result<(), BenchError> {
    for side in ["home", "away"] {
        let f = dir.join(format!("hops-{side}.csv"));
        let text = std::fs::read_to_string(&f).map_err(|e| BenchError::io(format!("read {}", f.display()), &e))?;
        for (n, line) in text.lines().enumerate().skip(1) {
            let bad =
                || BenchError::Io { op: format!("read {}", f.display()), detail: format!("line {}: {line:?}", n + 1) };
            let mut it = line.split(',');
            let (Some(point), Some(tag), Some(tick), Some(t)) = (it.next(), it.next(), it.next(), it.next()) else {
                return Err(bad());
            };
            let (tag, tick, t) = match (tag.parse::<u32>(), tick.parse::<u64>(), t.parse::<u64>()) {
                (Ok(a), Ok(b), Ok(c)) => (a, b, c),
                _ => return Err(bad()),
            };
            let e = stamps.entry((point.to_string(), tag, tick)).or_insert(t);
            *e = (*e).max(t);
        }
    }
    Ok(())
}

/// One hop: from a point of a sample to a point of (maybe another) sample of the same tick.
pub struct Hop {
    /// What it is, for the table.
    pub name: &'static str,
    from: (&'static str, u32),
    to: (&'static str, u32),
}

/// The hops, in the order a tick passes them.
pub const HOPS: [Hop; 11] = [
    Hop { name: "frame: home gateway in -> Zenoh put", from: ("home_in", TAG_FRAME), to: ("home_put", TAG_FRAME) },
    Hop { name: "frame: Zenoh, host 1 -> host 2", from: ("home_put", TAG_FRAME), to: ("away_recv", TAG_FRAME) },
    Hop { name: "frame: away gateway re-publishes", from: ("away_recv", TAG_FRAME), to: ("away_pub", TAG_FRAME) },
    Hop {
        name: "globals: home gateway in -> Zenoh put",
        from: ("home_in", TAG_GLOBALS),
        to: ("home_put", TAG_GLOBALS),
    },
    Hop { name: "globals: Zenoh, host 1 -> host 2", from: ("home_put", TAG_GLOBALS), to: ("away_recv", TAG_GLOBALS) },
    Hop { name: "globals here after the frame (host 2)", from: ("away_pub", TAG_FRAME), to: ("away_pub", TAG_GLOBALS) },
    Hop {
        name: "host 2's agents: frame out -> last control in",
        from: ("away_pub", TAG_FRAME),
        to: ("away_in", TAG_CONTROLS),
    },
    Hop {
        name: "controls: away gateway in -> Zenoh put",
        from: ("away_in", TAG_CONTROLS),
        to: ("away_put", TAG_CONTROLS),
    },
    Hop {
        name: "controls: Zenoh, host 2 -> host 1",
        from: ("away_put", TAG_CONTROLS),
        to: ("home_recv", TAG_CONTROLS),
    },
    Hop {
        name: "controls: home gateway publishes to the world",
        from: ("home_recv", TAG_CONTROLS),
        to: ("home_pub", TAG_CONTROLS),
    },
    Hop {
        name: "round trip: frame in -> controls out (home)",
        from: ("home_in", TAG_FRAME),
        to: ("home_pub", TAG_CONTROLS),
    },
];

/// Each hop's times (us), one per tick that has both ends, tick 0 (the assignment) left out.
pub fn durations(stamps: &Stamps) -> Vec<Vec<f64>> {
    let mut ticks: Vec<u64> = stamps.keys().map(|k| k.2).filter(|&t| t > 0).collect();
    ticks.sort_unstable();
    ticks.dedup();
    HOPS.iter()
        .map(|h| {
            ticks
                .iter()
                .filter_map(|&t| {
                    let a = stamps.get(&(h.from.0.to_string(), h.from.1, t))?;
                    let b = stamps.get(&(h.to.0.to_string(), h.to.1, t))?;
                    Some((*b as f64 - *a as f64) / 1e3)
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_hop_is_timed_per_tick_from_the_last_batch_and_tick_0_is_left_out() {
        let dir = std::env::temp_dir().join(format!("cordon-bench-hops-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (f, c) = (TAG_FRAME, TAG_CONTROLS);
        std::fs::write(
            dir.join("hops-home.csv"),
            format!("point,tag,tick,t_ns\nhome_in,{f},0,0\nhome_pub,{c},0,9000000\nhome_in,{f},1,1000000\nhome_put,{f},1,1010000\nhome_recv,{c},1,1400000\nhome_pub,{c},1,1420000\n"),
        )
        .unwrap();
        std::fs::write(
            dir.join("hops-away.csv"),
            format!("point,tag,tick,t_ns\naway_recv,{f},1,1060000\naway_pub,{f},1,1070000\naway_in,{c},1,1200000\naway_in,{c},1,1300000\naway_put,{c},1,1310000\n"),
        )
        .unwrap();
        let mut s = Stamps::new();
        read(&dir, &mut s).unwrap();
        let d = durations(&s);
        let of = |name: &str| d[HOPS.iter().position(|h| h.name == name).unwrap()].clone();
        assert_eq!(of("frame: home gateway in -> Zenoh put"), vec![10.0]);
        assert_eq!(of("frame: Zenoh, host 1 -> host 2"), vec![50.0]);
        // the second batch of tick 1 is the last
        assert_eq!(of("host 2's agents: frame out -> last control in"), vec![230.0]);
        assert_eq!(of("controls: Zenoh, host 2 -> host 1"), vec![90.0]);
        assert_eq!(of("round trip: frame in -> controls out (home)"), vec![420.0], "tick 0 left out");
        assert!(of("globals: Zenoh, host 1 -> host 2").is_empty());
        std::fs::write(dir.join("hops-away.csv"), "point,tag,tick,t_ns\naway_in,x,1,2\n").unwrap();
        assert!(read(&dir, &mut s).is_err(), "a malformed row is an error naming the file");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
