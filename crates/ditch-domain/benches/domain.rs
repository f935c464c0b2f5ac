//! `Domain::apply` throughput over about 100,000 particles in 2D and 3D: a lattice
//! (dx = 5 mm) in a box periodic along x whose faces translate by dx/10 per step (a structure
//! at 5 m/s with dt = 1e-4 s: a column of particles wraps every 10 steps), with a damping
//! zone over the front fifth of the box, which relaxes the particles in it every step (the
//! same arithmetic whether they are disturbed or not). Throughput in particles; rayon's
//! default pool.
#![allow(missing_docs)] // criterion_group! generates an undocumented function

use std::time::Duration;

use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group, criterion_main, measurement::WallTime};
use ditch_domain::{DampingZone, Domain, PeriodicAxis, Restore};
use ditch_math::{DVec2, DVec3, Vector};
use ditch_particles::Particles;

const DX: f64 = 0.005;
const DT: f64 = 1e-4;

fn bench_dim<V: Vector>(g: &mut BenchmarkGroup<'_, WallTime>, name: &str, n_side: usize) {
    let mut p = Particles::<V>::default();
    for k in 0..n_side.pow(V::DIM as u32) {
        let (mut x, mut r) = (V::ZERO, k);
        for a in 0..V::DIM {
            x[a] = ((r % n_side) as f64 + 0.5) * DX;
            r /= n_side;
        }
        p.push(x, V::ZERO, 1000.0, 1000.0 * DX.powi(V::DIM as i32), 1.3 * DX);
    }
    let len = n_side as f64 * DX;
    let axis = PeriodicAxis { axis: 0, lo: 0.0, hi: len, translating: true };
    let zone = DampingZone { axis: 0, start: 0.8 * len, end: len, relaxation_time: 1e-3, restore: Restore::All };
    let mut d = Domain::new(vec![axis], vec![zone], &p);
    g.throughput(Throughput::Elements(p.len() as u64));
    g.bench_function(name, |b| {
        b.iter(|| {
            d.translate(0.1 * DX);
            d.apply(&mut p, DT);
        })
    });
    eprintln!("{name}: {} particles, {} wraps", p.len(), d.n_wrapped());
}

fn domain(c: &mut Criterion) {
    let mut g = c.benchmark_group("wrap_and_damp_100k");
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    bench_dim::<DVec2>(&mut g, "2d", 317);
    bench_dim::<DVec3>(&mut g, "3d", 46);
    g.finish();
}

criterion_group!(benches, domain);
criterion_main!(benches);
