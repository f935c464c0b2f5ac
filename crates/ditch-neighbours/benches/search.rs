//! Criterion benchmarks of the neighbour search: about 100k particles on a
//! jittered lattice (spacing dx = 1), interaction radius R = 2.6 dx, skin 0.1 R,
//! in 2D and 3D; and a two-scale cloud (radius ratio 4) against a uniform one
//! and against a single grid sized by the largest radius.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_main};
use ditch_math::{DVec2, DVec3, Vector};
use ditch_neighbours::{CellGrid, VerletSearch, apply_permutation, cell_sort_permutation};

#[path = "support/clouds.rs"]
mod clouds;
use clouds::{rng, two_scale};

const R: f64 = 2.6;
const SKIN: f64 = 0.26;

/// `n_side^DIM` points on a unit lattice, each jittered by up to ±0.2 dx.
fn jittered<V: Vector>(n_side: usize) -> Vec<V> {
    let mut u = rng(0x9E37_79B9_7F4A_7C15);
    (0..n_side.pow(V::DIM as u32))
        .map(|k| {
            let (mut x, mut k) = (V::ZERO, k);
            for a in 0..V::DIM {
                x[a] = (k % n_side) as f64 + 0.4 * (u() - 0.5);
                k /= n_side;
            }
            x
        })
        .collect()
}

fn bench_dim<V: Vector>(c: &mut Criterion, name: &str, n_side: usize) {
    let pos = jittered::<V>(n_side);
    let n = pos.len();
    let radius = vec![R; n];
    let mut s = VerletSearch::new(SKIN);
    s.rebuild(&pos, &radius);
    eprintln!("{name}: {n} particles, {:.1} neighbours per particle", s.list().n_pairs() as f64 / n as f64);

    let mut g = c.benchmark_group(format!("neighbours_{name}"));
    g.sample_size(10);
    g.bench_function(BenchmarkId::new("verlet_rebuild", n), |b| b.iter(|| s.rebuild(black_box(&pos), &radius)));
    g.bench_function(BenchmarkId::new("verlet_update_noop", n), |b| {
        b.iter(|| assert!(!s.update(black_box(&pos), &radius)))
    });

    // The same particles sorted in the search grid's cell order, as the
    // solver keeps them: the neighbours then come out already ascending.
    let perm = s.grid().sorted_indices().to_vec();
    let (mut sorted, mut scratch) = (pos.clone(), Vec::new());
    apply_permutation(&perm, &mut sorted, &mut scratch);
    g.bench_function(BenchmarkId::new("verlet_rebuild_cell_sorted", n), |b| {
        b.iter(|| s.rebuild(black_box(&sorted), &radius))
    });

    let mut grid = CellGrid::from_points(&pos, R);
    g.bench_function(BenchmarkId::new("grid_build", n), |b| b.iter(|| grid.build(black_box(&pos), R)));

    // 10k gauge-like queries at random points inside the block.
    let mut u = rng(42);
    let queries: Vec<V> = (0..10_000)
        .map(|_| {
            let mut x = V::ZERO;
            for a in 0..V::DIM {
                x[a] = u() * (n_side - 1) as f64;
            }
            x
        })
        .collect();
    g.bench_function(BenchmarkId::new("for_each_within_10k_queries", n), |b| {
        b.iter(|| {
            let mut hits = 0usize;
            for &q in &queries {
                grid.for_each_within(&pos, q, R, |_| hits += 1);
            }
            black_box(hits)
        })
    });

    // A neighbour sum over the list (what an SPH rate loop costs at least).
    let list = s.list().clone();
    g.bench_function(BenchmarkId::new("list_sum_pass", n), |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for i in 0..n {
                let xi = pos[i];
                for &j in list.neighbours(i) {
                    acc += (pos[j as usize] - xi).norm2();
                }
            }
            black_box(acc)
        })
    });

    let (mut perm, mut data, mut scratch) = (Vec::new(), pos.clone(), Vec::new());
    g.bench_function(BenchmarkId::new("cell_sort_and_apply", n), |b| {
        b.iter(|| {
            cell_sort_permutation(black_box(&data), R, &mut perm);
            apply_permutation(&perm, &mut data, &mut scratch);
        })
    });
    g.finish();
}

/// Rebuild benchmarks of one cloud, in its own order and sorted by the
/// search grid's cell order; prints its pairs so that the time per pair can be
/// read off.
fn bench_rebuilds<V: Vector>(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    pos: &[V],
    radius: &[f64],
    max_levels: usize,
) {
    let n = pos.len();
    let mut s = VerletSearch::new(SKIN);
    s.set_max_levels(max_levels);
    s.rebuild(pos, radius);
    let pairs = s.list().n_pairs();
    eprintln!(
        "{name}: {n} particles, {pairs} entries ({:.1} per particle), {} levels",
        pairs as f64 / n as f64,
        s.grid().n_levels()
    );
    g.bench_function(BenchmarkId::new(format!("{name}_rebuild"), pairs), |b| {
        b.iter(|| s.rebuild(black_box(pos), radius))
    });
    let perm = s.grid().sorted_indices().to_vec();
    let (mut sorted, mut rs, mut scratch, mut scratch_r) = (pos.to_vec(), radius.to_vec(), Vec::new(), Vec::new());
    apply_permutation(&perm, &mut sorted, &mut scratch);
    apply_permutation(&perm, &mut rs, &mut scratch_r);
    g.bench_function(BenchmarkId::new(format!("{name}_rebuild_cell_sorted"), pairs), |b| {
        b.iter(|| s.rebuild(black_box(&sorted), &rs))
    });
}

/// A fine block (spacing 1, R = 2.6) beside a coarse one (spacing 4,
/// R = 10.4), against a uniform cloud of about as many pairs (R = 2.6
/// everywhere) and against the two-scale cloud on a single grid sized by the
/// largest radius.
fn bench_multiscale<V: Vector>(c: &mut Criterion, name: &str, fine: &[usize], coarse: &[usize], uniform: &[usize]) {
    let ((pos, radius), (uni, uni_r)) = two_scale::<V>(fine, coarse, uniform, R, 4.0);

    let mut g = c.benchmark_group(format!("multiscale_{name}"));
    g.sample_size(10);
    bench_rebuilds(&mut g, "uniform", &uni, &uni_r, VerletSearch::<V>::MAX_LEVELS);
    bench_rebuilds(&mut g, "two_level", &pos, &radius, VerletSearch::<V>::MAX_LEVELS);
    bench_rebuilds(&mut g, "single_grid", &pos, &radius, 1);
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench_dim::<DVec2>(c, "2d", 317);
    bench_dim::<DVec3>(c, "3d", 47);
    // Equal areas: a fine square 307 x 307 beside a coarse one of the same
    // size (77 x 77 particles), 100 178 particles; uniform 317 x 317.
    bench_multiscale::<DVec2>(c, "2d_equal_area", &[307, 307], &[77, 77], &[317, 317]);
    // Equal counts: a fine strip 56 x 896 beside a coarse square 896 x 896
    // (224 x 224 particles), 100 352 particles.
    bench_multiscale::<DVec2>(c, "2d_equal_count", &[56, 896], &[224, 224], &[317, 317]);
    // 3D, equal volumes: a fine cube 40^3 beside a coarse one (10^3
    // particles), 65 000 particles; uniform 40^3.
    bench_multiscale::<DVec3>(c, "3d_equal_volume", &[40, 40, 40], &[10, 10, 10], &[40, 40, 40]);
    // 3D, equal counts: a fine cube 30^3 beside a coarse cube 120^3 (30^3
    // particles); uniform 38^3.
    bench_multiscale::<DVec3>(c, "3d_equal_count", &[30, 30, 30], &[30, 30, 30], &[38, 38, 38]);
}

mod group {
    #![allow(missing_docs)]
    criterion::criterion_group!(search, super::benches);
}
criterion_main!(group::search);
