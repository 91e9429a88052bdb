//! One control tick of UGV navigation math for N vehicles (DESIGN 2.2): the global
//! terms (gamma, B) plus, for every vehicle, its neighbour terms and grad_i phi_g.
//!
//! `brute`: the existing O(N^2) functions given all vehicles (`ugv_terms`, then
//! `neighbour_terms` over every vehicle). `grid`: `cordon_core::grid` neighbour lists
//! (cells of side eps), then the same functions given only the neighbours; its output
//! is bit-identical (checked before timing). Brute force is skipped at N = 10^4.
//!
//! Run: `cargo bench -p cordon-core --bench navigation`

mod common;

use std::hint::black_box;

use cordon_core::grid;
use cordon_core::navigation::{grad_phi, neighbour_terms, ugv_terms, NavParams};
use cordon_core::V2;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};

fn tick_brute(pos: &[V2], goals: &[V2], alive: &[bool], p: &NavParams, out: &mut [V2]) {
    let t = ugv_terms(pos, goals, alive, p);
    for i in 0..pos.len() {
        let nb = neighbour_terms(i, pos[i], pos.iter().copied().enumerate(), &p.shell, p.length_unit);
        let grad_gamma = (pos[i] - goals[i]) / p.length_unit * 2.0;
        out[i] = grad_phi(t.gamma, t.log_beta, grad_gamma, nb.grad_log_beta, p.k);
    }
}

fn tick_grid(pos: &[V2], goals: &[V2], alive: &[bool], p: &NavParams, out: &mut [V2]) {
    let lists = grid::neighbour_lists(pos, alive, &p.shell, p.length_unit);
    let t = grid::ugv_terms(pos, goals, alive, &lists, p);
    for i in 0..pos.len() {
        let others = lists.of(i).iter().map(|&j| (j, pos[j]));
        let nb = neighbour_terms(i, pos[i], others, &p.shell, p.length_unit);
        let grad_gamma = (pos[i] - goals[i]) / p.length_unit * 2.0;
        out[i] = grad_phi(t.gamma, t.log_beta, grad_gamma, nb.grad_log_beta, p.k);
    }
}

fn navigation(c: &mut Criterion) {
    let p = common::nav_params();
    let mut group = c.benchmark_group("ugv_tick");
    for &n in &common::NAV_SIZES {
        let (pos, goals) = common::nav_instance(n);
        let alive = vec![true; n];
        let lists = grid::neighbour_lists(&pos, &alive, &p.shell, p.length_unit);
        eprintln!(
            "N = {n}: square side {:.0} m, {:.2} neighbours within eps per vehicle",
            common::NAV_PITCH * (n as f64).sqrt(),
            lists.total() as f64 / n as f64
        );
        let mut out_grid = vec![V2::zeros(); n];
        tick_grid(&pos, &goals, &alive, &p, &mut out_grid);
        let brute_affordable = n <= 1000;
        if brute_affordable {
            let mut out_brute = vec![V2::zeros(); n];
            tick_brute(&pos, &goals, &alive, &p, &mut out_brute);
            assert_eq!(out_brute, out_grid, "grid tick differs from brute force at N = {n}");
        }
        group.throughput(Throughput::Elements(n as u64));
        if n >= 10_000 {
            group.sample_size(20);
        }
        if brute_affordable {
            group.bench_with_input(BenchmarkId::new("brute", n), &n, |b, _| {
                let mut out = vec![V2::zeros(); n];
                b.iter(|| tick_brute(black_box(&pos), black_box(&goals), &alive, &p, &mut out));
                black_box(&out);
            });
        }
        group.bench_with_input(BenchmarkId::new("grid", n), &n, |b, _| {
            let mut out = vec![V2::zeros(); n];
            b.iter(|| tick_grid(black_box(&pos), black_box(&goals), &alive, &p, &mut out));
            black_box(&out);
        });
    }
    group.finish();

    // The grid's own cost: building the neighbour lists alone.
    let mut group = c.benchmark_group("neighbour_lists");
    for &n in &common::NAV_SIZES {
        let (pos, _) = common::nav_instance(n);
        let alive = vec![true; n];
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("grid", n), &n, |b, _| {
            b.iter(|| grid::neighbour_lists(black_box(&pos), &alive, &p.shell, p.length_unit))
        });
    }
    group.finish();
}

criterion_group!(benches, navigation);
criterion_main!(benches);
