//! A particle domain that travels with a structure: a 1 m x 0.2 m strip of water, periodic
//! along x with faces translating at 10 m/s (the structure's speed), and a damping zone over
//! its front 0.3 m. The water starts disturbed (the wake of a passage: velocities of up to
//! 0.5 m/s) and drifts with them; the domain runs past it, so particles leave at the rear
//! face, re-enter at the front and cross the zone, which brings them back to rest.
//!
//! Printed every 20 ms: how far the faces have moved, how many wraps so far, that every
//! particle is still in the box, and the RMS velocity, which falls to zero once every
//! particle has crossed the zone (after one period, 0.1 s).
//!
//! `cargo run --release -p ditch-domain --example travelling_box`

use ditch_domain::{DampingZone, Domain, PeriodicAxis, Restore};
use ditch_math::DVec2;
use ditch_particles::Particles;

fn main() {
    let (dx, speed, dt) = (0.01, 10.0, 1e-4);
    let (nx, nz) = (100, 20);
    let mut p = Particles::<DVec2>::default();
    for k in 0..nx * nz {
        let x = DVec2::new((k % nx) as f64 + 0.5, (k / nx) as f64 + 0.5) * dx;
        p.push(x, DVec2::ZERO, 1000.0, 1000.0 * dx * dx, 1.3 * dx);
    }
    // the undisturbed state is the one at rest the domain is made with
    let axis = PeriodicAxis { axis: 0, lo: 0.0, hi: nx as f64 * dx, translating: true };
    let zone = DampingZone { axis: 0, start: 0.7, end: 1.0, relaxation_time: 1e-3, restore: Restore::All };
    let mut domain = Domain::new(vec![axis], vec![zone], &p);
    for (k, v) in p.vel.iter_mut().enumerate() {
        let k = k as f64;
        *v = DVec2::new((12.9898 * k).sin(), (78.233 * k).cos()) * (0.5 / 2f64.sqrt());
    }
    p.vel_n.clone_from(&p.vel);
    let n = p.n_fluid;
    let rms = |p: &Particles<DVec2>| (p.vel.iter().map(|v| v.length_squared()).sum::<f64>() / n as f64).sqrt();
    for step in 0..=2000 {
        if step % 200 == 0 {
            let lo = domain.shift();
            let inside = p.pos.iter().all(|x| x.x >= lo && x.x < lo + axis.length());
            println!(
                "t = {:.2} s: faces moved {:.2} m, {:5} wraps, {} particles all in the box: {inside}, rms velocity {:.4} m/s",
                step as f64 * dt,
                domain.shift(),
                domain.n_wrapped(),
                p.len(),
                rms(&p)
            );
        }
        for i in 0..n {
            p.pos[i] += p.vel[i] * dt;
        }
        domain.translate(speed * dt);
        domain.apply(&mut p, dt);
    }
}
