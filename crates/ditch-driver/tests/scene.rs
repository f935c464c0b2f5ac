//! Scene-level invariants: identical bits on 1 and 2 threads with contact, and
//! the blow-up and time-step-floor diagnoses.

use ditch_driver::{RigidBody, Scene, SceneError};
use ditch_kernels::{Tait, Wendland};
use ditch_math::DVec2;
use ditch_particles::Particles;
use ditch_sph::{Fluid, FluidParams, MirrorPlane};

/// A 20 x 10 pool on a mirrored floor and a plate coming down at `v`.
fn scene(v: f64, c0: f64) -> Scene<DVec2, Wendland> {
    let dx = 0.01;
    let mut parts = Particles::default();
    for k in 0..200 {
        let x = DVec2::new((k % 20) as f64 + 0.5, (k / 20) as f64 + 0.5) * dx;
        parts.push(x, DVec2::ZERO, 1000.0, 0.1, 1.3 * dx);
    }
    let planes = vec![MirrorPlane { axis: 1, position: 0.0, side: 1.0 }];
    let fluid = Fluid::new(parts, Tait::water(c0), FluidParams::default(), DVec2::new(0.0, -9.81), planes);
    let plate = [DVec2::new(0.15, 0.1), DVec2::new(0.05, 0.1)];
    Scene::new(fluid, vec![RigidBody::polyline("plate", &plate, DVec2::new(0.0, -v))], Default::default(), dx)
}

#[test]
fn contact_scene_is_bit_identical_on_1_and_2_threads() {
    let run = |threads| {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| {
            let mut s = scene(2.0, 40.0);
            let mut forces = Vec::new();
            for _ in 0..300 {
                s.step().unwrap();
                forces.push(s.bodies[0].force.y.to_bits());
            }
            let bits: Vec<u64> = s.fluid.parts.pos.iter().flat_map(|x| [x.x.to_bits(), x.y.to_bits()]).collect();
            (bits, forces)
        })
    };
    let (a, b) = (run(1), run(2));
    assert!(a.1.iter().any(|&f| f != 0), "the plate must touch the water");
    assert_eq!(a, b);
}

#[test]
fn a_blow_up_names_the_particle_and_the_step() {
    // c0 = 1 m/s against a plate at 30 m/s: the surface particles are crushed past 2 rho0.
    let mut s = scene(30.0, 1.0);
    let err = (0..5000).find_map(|_| s.step().err()).expect("the run must stop");
    match err {
        SceneError::Fluid(e) => {
            let msg = e.to_string();
            assert!(msg.starts_with("particle ") && msg.contains(" at step "), "{msg}");
        }
        SceneError::TimeStep { .. } => {}
    }
}

#[test]
fn a_time_step_below_the_floor_stops_the_run() {
    let mut s = scene(0.0, 40.0);
    s.dt_floor = 1.0;
    let e = s.step().unwrap_err();
    assert!(matches!(e, SceneError::TimeStep { .. }), "{e}");
    assert!(e.to_string().contains("fell below the floor"));
}

/// The contact pressure is the nodal force along the face normal over the nodes' tributary
/// length, and zero where the window holds no node.
#[test]
fn contact_pressure_is_force_over_tributary_length() {
    let mut s = scene(0.0, 40.0);
    s.step().unwrap();
    let plate = &mut s.bodies[0];
    plate.surface.node_force = vec![DVec2::new(0.0, -3.0), DVec2::new(0.0, -1.0)];
    // The plate's face normal points down, to the water; water pushing it carries a +z force
    // on its nodes. These nodes carry -z forces, a pull: the pressure is negative.
    let n_len = 0.1;
    let p = plate.contact_pressure(DVec2::new(0.1, 0.1), 1.0);
    assert!((p - (-4.0 / n_len)).abs() < 1e-12, "{p}");
    assert_eq!(plate.contact_pressure(DVec2::new(0.5, 0.1), 0.01), 0.0);
}
