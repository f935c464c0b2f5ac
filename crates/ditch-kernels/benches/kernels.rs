//! Kernel evaluation throughput.
#![allow(missing_docs)] // criterion_group! generates an undocumented function
use criterion::{Criterion, black_box, criterion_group, criterion_main};
use ditch_kernels::{CubicSpline, Kernel, Wendland};
use ditch_math::DVec3;

fn kernels(c: &mut Criterion) {
    let rs: Vec<f64> = (0..1000).map(|i| i as f64 * 0.002).collect();
    let mut g = c.benchmark_group("kernel_grad_1000");
    g.bench_function("wendland", |b| {
        b.iter(|| rs.iter().map(|&r| Wendland::dw::<DVec3>(black_box(r), 1.0)).sum::<f64>())
    });
    g.bench_function("cubic", |b| {
        b.iter(|| rs.iter().map(|&r| CubicSpline::dw::<DVec3>(black_box(r), 1.0)).sum::<f64>())
    });
    g.finish();
}

criterion_group!(benches, kernels);
criterion_main!(benches);
