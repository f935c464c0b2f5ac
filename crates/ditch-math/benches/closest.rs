//! Closest-point throughput, the inner loop of a contact search: 1,000 points against each
//! of 1,000 triangles (3D faces) and of 1,000 segments (2D faces), points around the faces so
//! that every Voronoi region of a face (inside, edge, vertex) is met. Throughput in queries.
#![allow(missing_docs)] // criterion_group! generates an undocumented function

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ditch_math::{DVec2, DVec3, Segment, Triangle};

/// Uniform numbers in [-1, 1) (xorshift64), reproducible.
fn rng(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        2.0 * ((s >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }
}

fn closest(c: &mut Criterion) {
    const N: usize = 1000;
    let mut u = rng(0x2545_F491_4F6C_DD1D);
    let mut v3 = || DVec3::new(u(), u(), u());
    let tris: Vec<Triangle> = (0..N).map(|_| Triangle::new(v3(), v3(), v3())).collect();
    let pts3: Vec<DVec3> = (0..N).map(|_| v3() * 1.5).collect();
    let mut u = rng(0x9E37_79B9_7F4A_7C15);
    let mut v2 = || DVec2::new(u(), u());
    let segs: Vec<Segment> = (0..N).map(|_| Segment::new(v2(), v2())).collect();
    let pts2: Vec<DVec2> = (0..N).map(|_| v2() * 1.5).collect();

    let mut g = c.benchmark_group("closest_point_1m");
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    g.throughput(Throughput::Elements((N * N) as u64));
    g.bench_function("triangle", |b| {
        b.iter(|| {
            let mut acc = DVec3::ZERO;
            for t in &tris {
                for &p in &pts3 {
                    acc += t.closest_point(black_box(p)).0;
                }
            }
            acc
        })
    });
    g.bench_function("segment", |b| {
        b.iter(|| {
            let mut acc = DVec2::ZERO;
            for s in &segs {
                for &p in &pts2 {
                    acc += s.closest_point(black_box(p)).0;
                }
            }
            acc
        })
    });
    g.finish();
}

criterion_group!(benches, closest);
criterion_main!(benches);
