//! Solves the assignment benchmark instances from their coordinates and prints, per
//! instance: CPU time, total, the solver's counters (auction bids and phases, Dijkstra
//! augmentations and scanned rows), how far the dual certificate is from exact, and
//! the bottleneck assignment's time and values.
//! The numbers behind docs/assignment.md.
//!
//! `SCHEDULE="eps0,eps_end,theta;..."` (fractions of the cost scale; `0,0,0` = no
//! auction) solves with those auction schedules instead of the default one (mean CPU
//! time of repeated solves, about a second of them).
//!
//! `REPAIR=1`: instead, add 1% spares (uniform over the vehicles' bounding box), solve,
//! then lose the vehicles of 10 points one by one: the time of each repair (one
//! augmenting path; wall clock) against a fresh solve of the reduced problem (CPU).
//!
//! Usage: `cargo run --release -p cordon-core --example assignment_stats -- [NAME...]`
//! with names among bench-38, bench-200, bench-1000, swarm-1k, swarm-10k (default all).

#[path = "../benches/common/mod.rs"]
mod common;

use cordon_core::assignment::{assign_points_with_schedule, bottleneck_points, certify, Solver};
use cordon_core::V2;

/// CPU time of this thread so far, ms (Linux; 0 elsewhere). The kernel updates it at
/// scheduler ticks: use it over many solves, not one short one.
fn cpu_ms() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|t| t.parse::<f64>().ok()))
        .map_or(0.0, |ns| ns * 1e-6)
}

fn main() {
    let which: Vec<String> = std::env::args().skip(1).collect();
    let schedules: Option<Vec<(f64, f64, f64)>> = std::env::var("SCHEDULE").ok().map(|s| {
        s.split(';')
            .map(|t| {
                let v: Vec<f64> =
                    t.split(',').map(|x| x.trim().parse().expect("SCHEDULE: eps0,eps_end,theta")).collect();
                (v[0], v[1], v[2])
            })
            .collect()
    });
    let mut instances: Vec<(String, Vec<V2>, Vec<V2>)> = Vec::new();
    for n in common::ASSIGNMENT_SIZES {
        let (p, v) = common::assignment_coords(common::SEED, n);
        instances.push((format!("bench-{n}"), p, v));
    }
    for s in &common::SWARMS {
        let (p, v) = common::swarm_coords(common::SEED, s);
        instances.push((s.name.to_string(), p, v));
    }
    for (name, p, v) in &instances {
        if !which.is_empty() && !which.contains(name) {
            continue;
        }
        if std::env::var("REPAIR").is_ok() {
            repairs(name, p, v);
            continue;
        }
        if let Some(list) = &schedules {
            for &(eps0, eps_end, theta) in list {
                // the mean CPU time of about a second of solves (at least 3)
                let (t, mut runs) = (cpu_ms(), 0);
                let mut out = None;
                while runs < 3 || (cpu_ms() - t < 1000.0 && runs < 1001) {
                    out = Some(assign_points_with_schedule(p, v, eps0, eps_end, theta).expect("solvable"));
                    runs += 1;
                }
                let ms = (cpu_ms() - t) / runs as f64;
                let (a, st) = out.expect("one solve");
                println!("{name}\tschedule {eps0},{eps_end},{theta}\tcpu {ms:.3} ms\ttotal {:.6}\t{st:?}", a.total);
            }
            continue;
        }
        let t = cpu_ms();
        let s = Solver::new(p, v).expect("solvable");
        let ms = cpu_ms() - t;
        let a = s.assignment().expect("complete");
        let cert = certify(p, v, &a.vehicle_of_point, &s.duals());
        println!(
            "{name}\tcpu {ms:.1} ms\ttotal {:.6}\t{:?}\tcertificate off by {:.2e} m",
            a.total,
            s.stats(),
            cert.worst()
        );
        let t = cpu_ms();
        let b = bottleneck_points(p, v).expect("solvable");
        let ms = cpu_ms() - t;
        println!(
            "{name}\tbottleneck cpu {ms:.1} ms\tmax {:.3} (min-total max {:.3})\ttotal {:.6}",
            b.max, a.max, b.total
        );
    }
}

/// The `REPAIR=1` report of one instance.
fn repairs(name: &str, p: &[V2], v: &[V2]) {
    let mut rng = cordon_core::rng::Rng::new(common::SEED, cordon_core::rng::Stream::Target, 7);
    let (lo, hi) =
        v.iter().fold((V2::repeat(f64::INFINITY), V2::repeat(f64::NEG_INFINITY)), |(l, h), q| (l.inf(q), h.sup(q)));
    let mut v = v.to_vec();
    let spares = (p.len() / 100).max(1);
    v.extend((0..spares).map(|_| V2::new(rng.range(lo.x, hi.x), rng.range(lo.y, hi.y))));
    let t = cpu_ms();
    let mut s = Solver::new(p, &v).expect("solvable");
    println!("{name} + {spares} spares\tsolve cpu {:.1} ms", cpu_ms() - t);
    let mut removed = Vec::new();
    for k in 0..10 {
        let point = (k * 7919) % p.len();
        let lost = s.vehicle_of(point).expect("held");
        // wall clock: one repair is shorter than the CPU clock's tick
        let t = std::time::Instant::now();
        let r = s.remove_vehicle(lost).expect("a spare is left");
        let ms = t.elapsed().as_secs_f64() * 1e3;
        removed.push(lost);
        let kept: Vec<V2> = (0..v.len()).filter(|j| !removed.contains(j)).map(|j| v[j]).collect();
        let t = cpu_ms();
        let fresh = cordon_core::assignment::assign_points(p, &kept).expect("solvable");
        let fresh_ms = cpu_ms() - t;
        let total = s.assignment().expect("complete").total;
        println!(
            "{name}\trepair {k}: {ms:.2} ms ({} points moved), fresh solve {fresh_ms:.1} ms, totals {total:.6} / {:.6}",
            r.moved.len(),
            fresh.total
        );
    }
}
