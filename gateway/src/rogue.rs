//! `cordon-gateway rogue` (hidden, for tests/hosts.rs): a foreign Zenoh peer. It
//! connects to a run's endpoint and, for `--for-s` seconds, publishes on the run's keys
//! garbage and well-formed relay samples (controls of every agent id, `exiting`
//! lifecycle announcements), and asks for the run's hello. A run whose gateways check
//! the run's token (`token.rs`) drops and counts all of it and ends as without it.

use std::time::{Duration, Instant};

use cordon_bus::relay::codec::{encode_controls, encode_lifecycle};
use cordon_bus::relay::fingerprint;
use cordon_bus::wire::{Control, Lifecycle, KIND_UGV, NO_MESSAGE, STATE_EXITING};
use zenoh::Wait;

use crate::hello::Request;
use crate::session::{key, Endpoint, Security};

/// What the rogue peer does.
pub struct Rogue {
    pub endpoint: Endpoint,
    pub security: Security,
    pub run_id: String,
    /// Agent ids 0..ids get forged samples.
    pub ids: u32,
    pub duration: Duration,
}

/// Publishes until `r.duration` is over; prints how many samples it put.
pub fn run(r: &Rogue) -> Result<(), String> {
    let session = crate::session::open(&r.endpoint, &r.security)?;
    let keys = [key(&r.run_id, "up"), key(&r.run_id, "down")];
    let pid = std::process::id();
    let exiting: Vec<Lifecycle> = (0..r.ids)
        .map(|id| Lifecycle { id, kind: KIND_UGV, pid, state: STATE_EXITING, ..Default::default() })
        .collect();
    let (fp, zid) = (fingerprint(), session.zid().to_string());
    let hello = Request { fingerprint: &fp, agents: "ugv:0", zid: &zid }.encode();
    let start = Instant::now();
    let (mut sent, mut tick) = (0u64, 0u64);
    while start.elapsed() < r.duration {
        let controls: Vec<Control> = (0..r.ids)
            .map(|id| Control { tick, id, value: [1e3, -1e3], msg: NO_MESSAGE, ..Default::default() })
            .collect();
        for k in &keys {
            for bytes in [vec![0xAB; 37], encode_controls(&controls), encode_lifecycle(&exiting)] {
                session.put(k, bytes).wait().map_err(|e| format!("rogue: put {k}: {e}"))?;
                sent += 1;
            }
        }
        tick += 1;
        if tick.is_multiple_of(50) {
            if let Ok(replies) = session.get(key(&r.run_id, "hello")).payload(hello.clone()).wait() {
                while let Ok(reply) = replies.recv() {
                    if let Err(e) = reply.result() {
                        eprintln!("rogue: hello refused: {}", String::from_utf8_lossy(&e.payload().to_bytes()));
                    }
                }
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let _ = session.close().wait();
    println!("rogue: put {sent} samples on {} and {}", keys[0], keys[1]);
    Ok(())
}
