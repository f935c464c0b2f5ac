//! One fluid step (predict, amortised neighbour refresh, rates, time step, leap-frog)
//! of a collapsing water block of about 100k particles, h = 1.3 dx, in 2D and 3D.
//! Throughput in particle-steps: divide 100k by the time per step for MIPPS.
//! `cgs_vs_rates_100k`: one colour-gradient shifting application (`Fluid::regularize`,
//! its neighbour refresh included) against one `Fluid::compute_rates` on the same fluid.
#![allow(missing_docs)] // criterion_group! generates an undocumented function

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ditch_kernels::{Tait, Wendland};
use ditch_math::{DVec2, DVec3, Vector};
use ditch_particles::Particles;
use ditch_sph::{Fluid, FluidParams, MirrorPlane, Regularization};

fn block<V: Vector>(n_side: usize, dx: f64) -> Fluid<V, Wendland, Tait> {
    let eos = Tait::water(30.0);
    let mut parts = Particles::default();
    let n = n_side.pow(V::DIM as u32);
    for k in 0..n {
        let mut x = V::ZERO;
        let mut r = k;
        for a in 0..V::DIM {
            x[a] = ((r % n_side) as f64 + 0.5) * dx;
            r /= n_side;
        }
        parts.push(x, V::ZERO, 1000.0, 1000.0 * dx.powi(V::DIM as i32), 1.3 * dx);
    }
    let planes = (0..V::DIM).map(|a| MirrorPlane { axis: a, position: 0.0, side: 1.0 }).collect();
    let g = V::unit(V::DIM - 1) * -9.81;
    Fluid::new(parts, eos, FluidParams::default(), g, planes)
}

fn step<V: Vector>(f: &mut Fluid<V, Wendland, Tait>) {
    f.predict();
    f.refresh_neighbours(false);
    f.compute_rates();
    let dt = f.stable_dt();
    f.advance(dt);
}

fn fluid_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("fluid_step_100k");
    g.sample_size(10);
    let mut f2 = block::<DVec2>(316, 0.01);
    g.throughput(Throughput::Elements(f2.n_fluid() as u64));
    g.bench_function("2d", |b| b.iter(|| step(&mut f2)));
    let mut f3 = block::<DVec3>(46, 0.01);
    g.throughput(Throughput::Elements(f3.n_fluid() as u64));
    g.bench_function("3d", |b| b.iter(|| step(&mut f3)));
    g.finish();
}

fn cgs_vs_rates(c: &mut Criterion) {
    let mut g = c.benchmark_group("cgs_vs_rates_100k");
    g.sample_size(10);
    let cgs = Regularization::Cgs { alpha: 0.3, every: 1, surface: 0.8 };
    let mut f2 = block::<DVec2>(316, 0.01);
    f2.params.regularization = cgs;
    step(&mut f2);
    g.throughput(Throughput::Elements(f2.n_fluid() as u64));
    g.bench_function("2d/compute_rates", |b| b.iter(|| f2.compute_rates()));
    g.bench_function("2d/regularize", |b| b.iter(|| f2.regularize(1)));
    let mut f3 = block::<DVec3>(46, 0.01);
    f3.params.regularization = cgs;
    step(&mut f3);
    g.throughput(Throughput::Elements(f3.n_fluid() as u64));
    g.bench_function("3d/compute_rates", |b| b.iter(|| f3.compute_rates()));
    g.bench_function("3d/regularize", |b| b.iter(|| f3.regularize(1)));
    g.finish();
}

criterion_group!(benches, fluid_step, cgs_vs_rates);
criterion_main!(benches);
