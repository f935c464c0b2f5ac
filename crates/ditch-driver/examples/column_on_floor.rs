//! A scene from parts, without a case file: a 2D column of water at rest on a rigid
//! floor face (penalty contact) between two mirrored ghost walls, a gauge at the floor
//! and the fluid's totals as probes. `cargo run --release -p ditch-driver --example
//! column_on_floor` steps it for 0.3 s and prints the floor's force against the
//! water's weight and the history columns the scene offers.

use ditch_driver::{FluidTotals, Gauge, RigidBody, Row, Scene};
use ditch_kernels::{Tait, Wendland};
use ditch_math::DVec2;
use ditch_particles::Particles;
use ditch_sph::{Fluid, FluidParams, MirrorPlane};

fn main() {
    let (dx, width, depth, rho0) = (0.01, 0.2, 0.2, 1000.0);
    let eos = Tait::water(20.0);
    let mut parts = Particles::default();
    let (nx, nz) = ((width / dx) as usize, (depth / dx) as usize);
    for k in 0..nx * nz {
        let x = DVec2::new((k % nx) as f64 + 0.5, (k / nx) as f64 + 0.5) * dx;
        parts.push(x, DVec2::ZERO, rho0, rho0 * dx * dx, 1.5 * dx);
    }
    let walls =
        vec![MirrorPlane { axis: 0, position: 0.0, side: 1.0 }, MirrorPlane { axis: 0, position: width, side: -1.0 }];
    let fluid = Fluid::<_, Wendland, _>::new(parts, eos, FluidParams::default(), DVec2::new(0.0, -9.81), walls);
    let mut scene = Scene::new(fluid, Default::default(), dx);
    // the floor drawn left to right: its normal (to the left of its direction) points up,
    // into the water
    let floor = RigidBody::polyline("floor", &[DVec2::new(-0.05, 0.0), DVec2::new(width + 0.05, 0.0)], DVec2::ZERO);
    scene.add_part(Box::new(floor));
    scene.probes.push(Box::new(Gauge { name: "bottom".into(), point: DVec2::new(0.1, 0.02), on: None, window: 0.0 }));
    scene.probes.push(Box::new(FluidTotals));
    while scene.t < 0.3 {
        scene.step().expect("a column at rest stays sane");
    }
    let floor: &RigidBody<DVec2> = scene.part(0).expect("part 0 is the floor");
    let weight = rho0 * 9.81 * width * depth;
    println!(
        "after {} steps: floor force {:.1} N/m (settling about the weight {weight:.1} N/m)",
        scene.step, -floor.force.y
    );
    let mut row = Row::with_header();
    scene.record(&mut row);
    for ((name, unit), v) in row.header().expect("a header row").iter().zip(row.values()) {
        println!("  {name:<24} {v:>12.4} {unit}");
    }
}
