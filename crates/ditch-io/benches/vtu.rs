//! Writing one 100k-particle fluid frame with the standard arrays
//! (velocity, pressure, density, mass, h, id).
// criterion_group! generates an undocumented `pub fn`.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ditch_io::vtu::{Field, write_points};

fn frame(c: &mut Criterion) {
    let n = 100_000;
    let points: Vec<[f64; 3]> = (0..n)
        .map(|i| {
            let i = i as f64;
            [(i % 316.0) * 1e-3, 0.0, (i / 316.0).floor() * 1e-3]
        })
        .collect();
    let velocity: Vec<[f64; 3]> = (0..n).map(|i| [1.0, 0.0, -(i as f64) * 1e-5]).collect();
    let pressure: Vec<f64> = (0..n).map(|i| 1e3 * (i as f64).sin()).collect();
    let density: Vec<f64> = (0..n).map(|i| 1000.0 + (i % 7) as f64).collect();
    let mass = vec![1e-3; n];
    let h = vec![1.3e-3; n];
    let id: Vec<i64> = (0..n as i64).collect();
    let dir = std::env::temp_dir().join(format!("ditch-io-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("fluid_000000.vtu");

    let mut g = c.benchmark_group("vtu");
    g.throughput(Throughput::Elements(n as u64));
    g.sample_size(10);
    g.bench_function("write_points_100k", |b| {
        b.iter(|| {
            write_points(
                &path,
                &points,
                &[
                    Field::vector("velocity", &velocity),
                    Field::scalar("pressure", &pressure),
                    Field::scalar("density", &density),
                    Field::scalar("mass", &mass),
                    Field::scalar("h", &h),
                    Field::int("id", &id),
                ],
            )
            .unwrap()
        })
    });
    g.finish();
    eprintln!("frame size: {:.1} MB", std::fs::metadata(&path).unwrap().len() as f64 / 1e6);
    std::fs::remove_dir_all(&dir).unwrap();
}

criterion_group!(benches, frame);
criterion_main!(benches);
