//! Reorder throughput: `Particles::permute` of about 100,000 particles by a cell-sort
//! permutation, the solver's reorder for memory locality, in 2D and 3D. The particles of a
//! lattice (dx = 5 mm, h = 1.3 dx) are stored in random order; the permutation sorts them by
//! cells of 2h. Every field (12 arrays) is gathered; throughput in particles.
#![allow(missing_docs)] // criterion_group! generates an undocumented function

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group, criterion_main, measurement::WallTime};
use ditch_math::{DVec2, DVec3, Vector};
use ditch_particles::Particles;

const DX: f64 = 0.005;
const H: f64 = 1.3 * DX;

/// `n_side^DIM` lattice particles pushed in a random order (a Fisher-Yates shuffle on xorshift64).
fn shuffled_lattice<V: Vector>(n_side: usize) -> Particles<V> {
    let n = n_side.pow(V::DIM as u32);
    let mut order: Vec<usize> = (0..n).collect();
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    for k in (1..n).rev() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        order.swap(k, (s % (k as u64 + 1)) as usize);
    }
    let mut p = Particles::default();
    for k in order {
        let (mut x, mut r) = (V::ZERO, k);
        for a in 0..V::DIM {
            x[a] = ((r % n_side) as f64 + 0.5) * DX;
            r /= n_side;
        }
        p.push(x, V::ZERO, 1000.0, 1000.0 * DX.powi(V::DIM as i32), H);
    }
    p
}

/// The permutation that orders `p` by cells of size 2h (x fastest), as a cell sort does.
fn cell_sort<V: Vector>(p: &Particles<V>, n_side: usize) -> Vec<u32> {
    let n_cells = (n_side as f64 * DX / (2.0 * H)).ceil() as usize;
    let cell = |x: V| (0..V::DIM).rev().fold(0, |c, a| c * n_cells + (x[a] / (2.0 * H)) as usize);
    let mut perm: Vec<u32> = (0..p.len() as u32).collect();
    perm.sort_by_key(|&k| cell(p.pos[k as usize]));
    perm
}

fn bench_dim<V: Vector>(g: &mut BenchmarkGroup<'_, WallTime>, name: &str, n_side: usize) {
    let mut p = shuffled_lattice::<V>(n_side);
    let perm = cell_sort(&p, n_side);
    g.throughput(Throughput::Elements(p.len() as u64));
    // the same permutation again and again: the order changes every time, the gather's cost not
    g.bench_function(name, |b| b.iter(|| p.permute(black_box(&perm))));
}

fn permute(c: &mut Criterion) {
    let mut g = c.benchmark_group("permute_100k");
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    bench_dim::<DVec2>(&mut g, "2d", 317);
    bench_dim::<DVec3>(&mut g, "3d", 46);
    g.finish();
}

criterion_group!(benches, permute);
criterion_main!(benches);
