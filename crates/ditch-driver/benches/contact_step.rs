//! One scene step with a deformable part in contact: a 2D pool of 20,000 particles on
//! a mirrored floor and an aluminium plate strip pressed into it, the strip setting
//! the step (plain) or subcycled within the fluid's.
// criterion_group! generates an undocumented `pub fn`.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ditch_driver::{FePart, Scene};
use ditch_fe::{BeamKind, BeamSection2d, Frame2dBuilder};
use ditch_kernels::{Tait, Wendland};
use ditch_math::DVec2;
use ditch_particles::Particles;
use ditch_sph::{Fluid, FluidParams, MirrorPlane};

/// The pool (400 x 50 particles at dx = 5 mm) with the strip sinking into it at 2 m/s.
fn scene(subcycle: bool) -> Scene<DVec2, Wendland> {
    let (dx, nx, nz) = (0.005, 400, 50);
    let mut parts = Particles::default();
    for k in 0..nx * nz {
        let x = DVec2::new((k % nx) as f64 + 0.5, (k / nx) as f64 + 0.5) * dx;
        parts.push(x, DVec2::ZERO, 1000.0, 1000.0 * dx * dx, 1.5 * dx);
    }
    let floor = vec![MirrorPlane { axis: 1, position: 0.0, side: 1.0 }];
    let fluid = Fluid::new(parts, Tait::water(40.0), FluidParams::default(), DVec2::new(0.0, -9.81), floor);
    let mut s = Scene::new(fluid, Default::default(), dx);
    let mut b = Frame2dBuilder::new();
    let sec = b.add_section(BeamSection2d {
        thickness: 0.003,
        width: 1.0,
        integration_points: 5,
        material: "al2024_t3".into(),
        kind: BeamKind::PlateStrip,
    });
    let z = nz as f64 * dx + 0.0015;
    b.add_line(DVec2::new(0.5, z), DVec2::new(1.5, z), 100, sec);
    let mut f = b.build().unwrap();
    (0..f.n_nodes()).for_each(|i| f.set_velocity(i, DVec2::new(0.0, -2.0)));
    let mut part = FePart::new("strip", Box::new(f));
    part.subcycle = subcycle;
    s.add_fe_part(part);
    for _ in 0..50 {
        s.step().unwrap();
    }
    s
}

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("coupled_step_2d");
    g.sample_size(20);
    for (name, subcycle) in [("strip_sets_the_step", false), ("strip_subcycled", true)] {
        let mut s = scene(subcycle);
        g.throughput(Throughput::Elements(s.fluid.n_fluid() as u64));
        g.bench_function(name, |b| b.iter(|| s.step().unwrap()));
    }
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
