//! Element throughput: Belytschko-Tsay shell internal forces (elastic-plastic, 5
//! through-thickness points, every point yielding), one-point hex (elastic fluid),
//! 2D co-rotational beam (elastic-plastic, 5 fibres). Serial: per core.
// the criterion macros generate undocumented public items
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ditch_fe::mesh::{BoxMesh, PlateMesh};
use ditch_fe::{BeamKind, BeamSection2d, Frame2dBuilder, Hourglass, Material, ModelBuilder, ShellSection};
use ditch_math::{DVec2, DVec3};
use std::hint::black_box;

fn shells(c: &mut Criterion) {
    let mesh = PlateMesh { nx: 32, ny: 32, lx: 0.32, ly: 0.32, origin: [0.0; 3] };
    let mut g = c.benchmark_group("bt_shell");
    g.throughput(Throughput::Elements((mesh.nx * mesh.ny) as u64));
    for (label, mat, nip, rate) in [
        ("j2_5ip_all_points_yielding", Material::preset("al2024_t3").unwrap(), 5, 1.0),
        ("j2_5ip_elastic_state", Material::preset("al2024_t3").unwrap(), 5, 1e-6),
        ("elastic_3ip", Material::preset("al2024_t3_elastic").unwrap(), 3, 1.0),
    ] {
        let mut b = ModelBuilder::new();
        b.add_material(mat.clone());
        let s = b.add_shell_section(ShellSection {
            thickness: 0.002,
            integration_points: nip,
            material: mat.name.clone(),
            hourglass: Hourglass::Stiffness(0.05),
        });
        mesh.add_to(&mut b, s).unwrap();
        let mut m = b.build().unwrap();
        // a stretching + bending velocity field: every point yields after a few passes
        for j in 0..=mesh.ny {
            for i in 0..=mesh.nx {
                let n = mesh.node(i, j);
                let p = m.position(n);
                m.set_velocity(n, DVec3::new(p.x, 0.3 * p.y, 0.1 * p.x * p.y) * rate);
                m.set_angular_velocity(n, DVec3::new(0.2 * p.y, -0.5 * p.x, 0.0) * rate);
            }
        }
        let dt = 1e-4;
        for _ in 0..100 {
            m.update_internal_forces(dt).unwrap();
        }
        if nip == 5 && rate == 1.0 {
            assert!(m.shell_plastic_strain(0, 0) > 0.0 && m.shell_plastic_strain(500, 2) > 0.0);
        }
        g.bench_function(label, |bch| bch.iter(|| black_box(m.update_internal_forces(dt)).unwrap()));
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
    g.bench_function("elastic_fluid", |bch| bch.iter(|| black_box(m.update_internal_forces(1e-5)).unwrap()));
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
    g.bench_function("strip_j2_5ip_step", |bch| bch.iter(|| black_box(f.step(1e-3)).unwrap()));
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = shells, hexes, beams
}
criterion_main!(benches);
