//! `AuctionPort`: every agent gets every round's messages (bids and "no bid"s) in agent
//! order, the observer gets the results, a missing agent is named at the deadline
//! without hanging, two processes claiming one id are reported, and nothing is left.

use std::sync::{Arc, Barrier};
use std::time::{Duration, Instant};

use cordon_bus::wire::{AUCTION_BID, AUCTION_NONE, AUCTION_NO_BID, AUCTION_RESULT};
use cordon_bus::{remove_run, run_leftovers, AuctionMsg, AuctionPort, BusSpec, WakeStrategy};

const N: u32 = 4;
const ROUNDS: u32 = 30;

fn spec(tag: &str) -> BusSpec {
    BusSpec::new(&format!("ta{tag}{}", std::process::id()), N, 1, 1, WakeStrategy::Futex).unwrap()
}

/// Agent `i`'s message of round `r`: a bid in odd rounds for agents 0 and 2, else "no bid".
fn msg(i: u32, r: u32) -> AuctionMsg {
    let bids = !r.is_multiple_of(2) && i.is_multiple_of(2);
    AuctionMsg {
        generation: 1,
        round: r,
        agent: i,
        kind: if bids { AUCTION_BID } else { AUCTION_NO_BID },
        object: if bids { (i + r) % N } else { 0 },
        amount: if bids { f64::from(r) + f64::from(i) / 8.0 } else { 0.0 },
        digest: u64::from(r) * 1000,
        ..Default::default()
    }
}

#[test]
fn rounds_reach_every_agent_and_results_reach_the_observer() {
    let spec = spec("ok");
    let expected = vec![true; N as usize];
    // everyone's port exists before the first message (as with announce_ready)
    let ready = Arc::new(Barrier::new(N as usize + 1));
    let observer = {
        let (spec, ready, expected) = (spec.clone(), ready.clone(), expected.clone());
        std::thread::spawn(move || {
            let mut port = AuctionPort::observer(&spec).unwrap();
            assert!(port.publish_result(&msg(0, 1)).is_err(), "an observer cannot publish");
            ready.wait();
            let r = port.collect_results(1, &expected, Instant::now() + Duration::from_secs(20)).unwrap();
            assert!(r.complete(), "{r:?}");
            r.messages
        })
    };
    let agents: Vec<_> = (0..N)
        .map(|i| {
            let (spec, ready, expected) = (spec.clone(), ready.clone(), expected.clone());
            std::thread::spawn(move || {
                let mut port = AuctionPort::agent(&spec, i).unwrap();
                assert!(port.publish_bid(&msg((i + 1) % N, 1)).is_err(), "not my id");
                ready.wait();
                let start = Instant::now();
                for r in 1..=ROUNDS {
                    port.publish_bid(&msg(i, r)).unwrap();
                    let got = port.collect(1, r, &expected, Instant::now() + Duration::from_secs(20)).unwrap();
                    assert!(got.complete(), "agent {i} round {r}: {got:?}");
                    let want: Vec<AuctionMsg> = (0..N).map(|k| msg(k, r)).collect();
                    assert_eq!(got.messages, want, "agent {i} round {r}");
                }
                let result = AuctionMsg {
                    generation: 1,
                    round: ROUNDS,
                    agent: i,
                    kind: AUCTION_RESULT,
                    object: if i == 3 { AUCTION_NONE } else { i },
                    bids: 99,
                    ..Default::default()
                };
                port.publish_result(&result).unwrap();
                // keep the port (and its samples) alive until the observer has them
                std::thread::sleep(Duration::from_millis(300));
                start.elapsed()
            })
        })
        .collect();
    let times: Vec<Duration> = agents.into_iter().map(|h| h.join().unwrap()).collect();
    let results = observer.join().unwrap();
    assert_eq!(results.iter().map(|m| m.agent).collect::<Vec<_>>(), vec![0, 1, 2, 3]);
    assert_eq!(results[3].object, AUCTION_NONE);
    assert!(results.iter().all(|m| m.kind == AUCTION_RESULT && m.bids == 99));
    println!("{ROUNDS} rounds of {N} agents in one process: {:?}", times.iter().max());
    let _ = remove_run(&spec.run);
    let left = run_leftovers(&spec.run);
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn a_missing_agent_is_named_at_the_deadline_and_a_twin_is_reported() {
    let spec = spec("miss");
    let mut a0 = AuctionPort::agent(&spec, 0).unwrap();
    let mut a1 = AuctionPort::agent(&spec, 1).unwrap();
    let mut twin = AuctionPort::agent(&spec, 1).unwrap();
    let expected = vec![true, true, false, true];
    a0.publish_bid(&msg(0, 1)).unwrap();
    a1.publish_bid(&msg(1, 1)).unwrap();
    let t = Instant::now();
    let r = a0.collect(1, 1, &expected, t + Duration::from_millis(200)).unwrap();
    let waited = t.elapsed();
    assert!(waited >= Duration::from_millis(200) && waited < Duration::from_secs(2), "{waited:?}");
    assert_eq!(r.missing, vec![3], "{r:?}");
    assert_eq!(r.messages.len(), 2);
    assert!(!r.complete());
    // waiting again for the same round keeps what arrived
    let r = a0.collect(1, 1, &[true, true, false, false], Instant::now()).unwrap();
    assert!(r.complete() && r.messages.len() == 2, "{r:?}");
    // round 2: a second port claims id 1 and says something else
    a1.publish_bid(&msg(1, 2)).unwrap();
    twin.publish_bid(&AuctionMsg { digest: 7, ..msg(1, 2) }).unwrap();
    a0.publish_bid(&msg(0, 2)).unwrap();
    let r = a0.collect(1, 2, &[true, true, false, false], Instant::now() + Duration::from_millis(200)).unwrap();
    assert_eq!(r.conflicting, vec![1], "{r:?}");
    assert!(r.missing.is_empty() && !r.complete());
    assert!(a0.collect(1, 3, &[true; 3], Instant::now()).is_err(), "expected has the wrong length");
    assert!(AuctionPort::agent(&spec, N).is_err(), "agent ids are UGV ids");
    drop((a0, a1, twin));
    let _ = remove_run(&spec.run);
}
