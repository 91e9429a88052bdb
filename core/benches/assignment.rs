//! Guard-point assignment on the benchmark instances of `common` (fixed seeds, the same
//! numbers every run): the benchmark geometry (n points uniform in the 1.5 km square,
//! n UGVs uniform in the 4.5 km-radius disc; n = 38, 200, 1000) and swarm-1k (the cells
//! layout, 1,012 points and UGVs).
//!
//! Groups: `assign_points` (the solver on the coordinates, costs on the fly),
//! `hungarian` (the same solver on the stored matrix), `bottleneck_points`,
//! `bottleneck` (matrix) and `greedy` (matrix). swarm-10k (n = 9,940) is left to
//! `scripts/bench_assignment.sh`, which also runs scipy on the same instances.
//!
//! Run: `cargo bench -p cordon-core --bench assignment`

mod common;

use std::hint::black_box;
use std::time::Duration;

use cordon_core::assignment::{
    assign_points, bottleneck, bottleneck_points, distance_matrix, greedy, hungarian, AssignError, Assignment,
};
use cordon_core::V2;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode};

type MatrixSolver = fn(&[Vec<f64>]) -> Result<Assignment, AssignError>;
type PointSolver = fn(&[V2], &[V2]) -> Result<Assignment, AssignError>;

/// One instance: its name, the coordinates and the matrix.
struct Instance {
    name: String,
    points: Vec<V2>,
    vehicles: Vec<V2>,
    cost: Vec<Vec<f64>>,
}

fn instances() -> Vec<Instance> {
    let mut all: Vec<(String, Vec<V2>, Vec<V2>)> = common::ASSIGNMENT_SIZES
        .iter()
        .map(|&n| {
            let (p, v) = common::assignment_coords(common::SEED, n);
            (n.to_string(), p, v)
        })
        .collect();
    let (p, v) = common::swarm_coords(common::SEED, &common::SWARMS[0]);
    all.push((common::SWARMS[0].name.to_string(), p, v));
    all.into_iter()
        .map(|(name, points, vehicles)| {
            let cost = distance_matrix(&points, &vehicles);
            Instance { name, points, vehicles, cost }
        })
        .collect()
}

fn assignment(c: &mut Criterion) {
    let all = instances();
    for i in &all {
        let a = assign_points(&i.points, &i.vehicles).unwrap();
        let b = bottleneck_points(&i.points, &i.vehicles).unwrap();
        let g = greedy(&i.cost).unwrap();
        eprintln!(
            "{}: total (m) optimal {:.3}, bottleneck {:.3}, greedy {:.3}; max (m) {:.3} / {:.3} / {:.3}",
            i.name, a.total, b.total, g.total, a.max, b.max, g.max
        );
    }
    let long = |group: &mut criterion::BenchmarkGroup<'_, _>, n: usize| {
        if n >= 1000 {
            group.sample_size(20).sampling_mode(SamplingMode::Flat).measurement_time(Duration::from_secs(5));
        } else {
            group.sample_size(30).sampling_mode(SamplingMode::Auto).measurement_time(Duration::from_secs(3));
        }
    };
    let on_points: [(&str, PointSolver); 2] =
        [("assign_points", assign_points), ("bottleneck_points", bottleneck_points)];
    for (name, solve) in on_points {
        let mut group = c.benchmark_group(name);
        for i in &all {
            long(&mut group, i.points.len());
            group.bench_with_input(BenchmarkId::from_parameter(&i.name), i, |bch, i| {
                bch.iter(|| solve(black_box(&i.points), black_box(&i.vehicles)).unwrap())
            });
        }
        group.finish();
    }
    let on_matrix: [(&str, MatrixSolver); 3] =
        [("hungarian", hungarian), ("bottleneck", bottleneck), ("greedy", greedy)];
    for (name, solve) in on_matrix {
        let mut group = c.benchmark_group(name);
        for i in &all {
            long(&mut group, i.points.len());
            group.bench_with_input(BenchmarkId::from_parameter(&i.name), i, |bch, i| {
                bch.iter(|| solve(black_box(&i.cost)).unwrap())
            });
        }
        group.finish();
    }
}

criterion_group!(benches, assignment);
criterion_main!(benches);
