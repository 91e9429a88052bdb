//! Guard-point assignment on random Euclidean instances (`common::assignment_instance`:
//! n points uniform in the 1.5 km square, n UGVs uniform in the 4.5 km-radius disc,
//! fixed seed, so the same matrices every run): `hungarian` (pathfinding's
//! Kuhn–Munkres), `bottleneck` and `greedy`, n = 38, 200, 1000.
//!
//! Run: `cargo bench -p cordon-core --bench assignment`
//! Against scipy on the same matrices: `scripts/bench_assignment.sh`.

mod common;

use std::hint::black_box;
use std::time::Duration;

use cordon_core::assignment::{bottleneck, greedy, hungarian, AssignError, Assignment};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode};

type Solver = fn(&[Vec<f64>]) -> Result<Assignment, AssignError>;

fn assignment(c: &mut Criterion) {
    let solvers: [(&str, Solver); 3] = [("hungarian", hungarian), ("bottleneck", bottleneck), ("greedy", greedy)];
    let instances: Vec<(usize, Vec<Vec<f64>>)> =
        common::ASSIGNMENT_SIZES.iter().map(|&n| (n, common::assignment_instance(n))).collect();
    for (n, cost) in &instances {
        let h = hungarian(cost).unwrap();
        let b = bottleneck(cost).unwrap();
        let g = greedy(cost).unwrap();
        eprintln!(
            "n = {n}: total (m) hungarian {:.3}, bottleneck {:.3}, greedy {:.3}; max (m) {:.3} / {:.3} / {:.3}",
            h.total, b.total, g.total, h.max, b.max, g.max
        );
    }
    for (name, solve) in solvers {
        let mut group = c.benchmark_group(name);
        for (n, cost) in &instances {
            if *n >= 1000 {
                // ~1 s per solve: 10 samples of one solve each
                group.sample_size(10).sampling_mode(SamplingMode::Flat).measurement_time(Duration::from_secs(15));
            } else {
                group.sample_size(30).sampling_mode(SamplingMode::Auto);
            }
            group.bench_with_input(BenchmarkId::from_parameter(n), cost, |bch, cost| {
                bch.iter(|| solve(black_box(cost)).unwrap())
            });
        }
        group.finish();
    }
}

criterion_group!(benches, assignment);
criterion_main!(benches);
