//! Element throughput: Belytschko-Tsay shell internal forces on a 100 x 100 plate
//! (`support/plate.rs`; elastic-plastic with 5 through-thickness points, every point
//! yielding, or still elastic; elastic with 3 points), one-point hex (elastic fluid),
//! 2D co-rotational beam (elastic-plastic, 5 fibres). On one rayon thread (per core),
//! the yielding shells on all threads too: the `Melem/s` of group `bt_shell` are shell
//! updates per second (issue 13).
// the criterion macros generate undocumented public items
#![allow(missing_docs)]

#[path = "support/plate.rs"]
mod plate;

use criterion::{Bencher, Criterion, Throughput, criterion_group, criterion_main};
use ditch_fe::mesh::BoxMesh;
use ditch_fe::{BeamKind, BeamSection2d, Frame2dBuilder, Hourglass, Material, ModelBuilder};
use ditch_math::{DVec2, DVec3};
use rayon::{ThreadPool, ThreadPoolBuilder};
use std::hint::black_box;

/// A pool of `n` threads (0: one per core).
fn pool(n: usize) -> ThreadPool {
    ThreadPoolBuilder::new().num_threads(n).build().unwrap()
}

/// Time `pass` on the threads of `pool`.
fn on(pool: &ThreadPool, bch: &mut Bencher, mut pass: impl FnMut() + Send) {
    pool.install(|| bch.iter(&mut pass));
}

fn shells(c: &mut Criterion) {
    let n = 100;
    let (one, all) = (pool(1), pool(0));
    let mut g = c.benchmark_group("bt_shell");
    g.throughput(Throughput::Elements((n * n) as u64));
    for (label, mat, nip, rate) in [
        ("j2_5ip_all_points_yielding", "al2024_t3", 5, 1.0),
        ("j2_5ip_elastic_state", "al2024_t3", 5, 1e-6),
        ("elastic_3ip", "al2024_t3_elastic", 3, 1.0),
    ] {
        let mut m = plate::plate(n, Material::preset(mat).unwrap(), nip, rate);
        for _ in 0..100 {
            m.update_internal_forces(plate::DT).unwrap();
        }
        let yielding = nip == 5 && rate == 1.0;
        if yielding {
            assert!((0..n * n).all(|e| (0..5).all(|k| m.shell_plastic_strain(e, k) > 0.0)));
        }
        let mut pass = || black_box(m.update_internal_forces(plate::DT)).unwrap();
        g.bench_function(format!("{label}_1_thread"), |bch| on(&one, bch, &mut pass));
        if yielding {
            g.bench_function(format!("{label}_all_threads"), |bch| on(&all, bch, &mut pass));
        }
    }
    g.finish();
}

fn hexes(c: &mut Criterion) {
    let bm = BoxMesh { nx: 16, ny: 16, nz: 8, size: [1.0, 1.0, 0.5], origin: [0.0; 3] };
    let mut b = ModelBuilder::new();
    let s = b.add_solid_section("water", Hourglass::Viscous(0.1));
    bm.add_to(&mut b, s).unwrap();
    let mut m = b.build().unwrap();
    for n in 0..m.n_nodes() {
        let p = m.position(n);
        m.set_velocity(n, DVec3::new(-0.01 * p.x, 0.02 * p.z, 0.01 * p.x * p.y));
    }
    let mut g = c.benchmark_group("hex8");
    g.throughput(Throughput::Elements((bm.nx * bm.ny * bm.nz) as u64));
    g.bench_function("elastic_fluid", |bch| on(&pool(1), bch, || black_box(m.update_internal_forces(1e-5)).unwrap()));
    g.finish();
}

fn beams(c: &mut Criterion) {
    let n = 2000;
    let mut b = Frame2dBuilder::new();
    b.add_material(Material::preset("al2024_t3").unwrap());
    let s = b.add_section(BeamSection2d {
        thickness: 0.003,
        width: 1.0,
        integration_points: 5,
        material: "al2024_t3".into(),
        kind: BeamKind::PlateStrip,
    });
    let ids = b.add_line(DVec2::ZERO, DVec2::new(2.0, 0.0), n, s);
    let mut f = b.build().unwrap();
    // bend to curvature 4 1/m (outer fibres yield), then keep bending slowly: every
    // step runs the plastic return at the outer fibres
    for &i in &ids {
        let x = f.position(i).x;
        f.set_velocity(i, DVec2::new(0.0, 2.0 * x * x));
        f.set_angular_velocity(i, 4.0 * x);
    }
    f.step(1.0).unwrap();
    let r = 1e-3;
    for &i in &ids {
        let x = f.position(i).x;
        f.prescribe_velocity(i, 0, 0.0).unwrap();
        f.prescribe_velocity(i, 1, 2.0 * x * x * r).unwrap();
        f.prescribe_velocity(i, 2, 4.0 * x * r).unwrap();
    }
    f.step(1e-3).unwrap();
    f.step(1e-3).unwrap();
    assert!(f.fibre_plastic_strain(n / 2, 0) > 0.0);
    let mut g = c.benchmark_group("beam2d");
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function("strip_j2_5ip_step", |bch| on(&pool(1), bch, || black_box(f.step(1e-3)).unwrap()));
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = shells, hexes, beams
}
criterion_main!(benches);
