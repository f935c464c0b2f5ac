//! A 2D water column at rest: 0.2 m wide, 0.4 m deep, dx = 10 mm (800 particles),
//! Wendland kernel, Tait water with c0 = 20 m/s (ten times sqrt(g H)), delta-SPH, a mirrored
//! floor and side walls. The particles start at the hydrostatic density of their depth.
//!
//! Printed every 100 steps: the time, the pressure sampled on the floor and at mid-depth
//! against rho g H and rho g H / 2, and the largest velocity against sqrt(g H). The column
//! stays at rest (velocities well under 1 % of sqrt(g H)); the pressure breathes by a few per
//! cent with the acoustic period 4 H / c0 = 0.08 s, as the free surface settles.
//!
//! `cargo run --release -p ditch-sph --example hydrostatic`

use ditch_kernels::{EquationOfState, Tait, Wendland};
use ditch_math::DVec2;
use ditch_particles::Particles;
use ditch_sph::{Correction, Fluid, FluidError, FluidParams, MirrorPlane};

fn main() -> Result<(), FluidError> {
    let (dx, g, rho0) = (0.01, 9.81, 1000.0);
    let (nx, nz) = (20, 40);
    let (width, depth) = (nx as f64 * dx, nz as f64 * dx);
    let eos = Tait::water(20.0);
    let mut parts = Particles::default();
    for k in 0..nx * nz {
        let x = DVec2::new((k % nx) as f64 + 0.5, (k / nx) as f64 + 0.5) * dx;
        let rho = eos.density(rho0 * g * (depth - x.y));
        parts.push(x, DVec2::ZERO, rho, rho * dx * dx, 1.3 * dx);
    }
    // the floor z = 0 and the walls x = 0 and x = W, water on their positive and negative side
    let planes = vec![
        MirrorPlane { axis: 1, position: 0.0, side: 1.0 },
        MirrorPlane { axis: 0, position: 0.0, side: 1.0 },
        MirrorPlane { axis: 0, position: width, side: -1.0 },
    ];
    let params = FluidParams { correction: Correction::DeltaSph { delta: 0.1 }, ..FluidParams::default() };
    let mut f = Fluid::<_, Wendland, _>::new(parts, eos, params, DVec2::new(0.0, -g), planes);

    let (p_floor, v_ref) = (rho0 * g * depth, (g * depth).sqrt());
    println!("{} particles; rho g H = {p_floor:.0} Pa, sqrt(g H) = {v_ref:.2} m/s", f.n_fluid());
    let mut t = 0.0;
    for step in 0..=600 {
        if step % 100 == 0 {
            let floor = f.sample(DVec2::new(0.5 * width, 0.0), 0.5).map_or(f64::NAN, |s| s.p);
            let mid = f.sample(DVec2::new(0.5 * width, 0.5 * depth), 0.5).map_or(f64::NAN, |s| s.p);
            let v_max = f.parts.vel_n[..f.n_fluid()].iter().map(|v| v.length()).fold(0.0, f64::max);
            println!(
                "step {step:3}, t = {:.3} s: floor p = {floor:.0} Pa ({:.3} rho g H), mid-depth {:.3} rho g H / 2, max |v| = {:.4} sqrt(g H)",
                t,
                floor / p_floor,
                mid / (0.5 * p_floor),
                v_max / v_ref
            );
        }
        f.predict();
        f.refresh_neighbours(false);
        f.compute_rates();
        let dt = f.stable_dt();
        f.advance(dt);
        f.check(step)?;
        t += dt;
    }
    Ok(())
}
