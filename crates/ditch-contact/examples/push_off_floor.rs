//! A particle thrown at a floor is pushed back off it by the penalty contact.
//!
//! One slave (a 2D water particle, dx = 10 mm) moves down at 1 m/s onto a floor of two
//! segments; leap-frog at a tenth of `Contact::stable_dt`. Printed: the deepest penetration
//! into the contact layer against the undamped v0 / omega of the spring (omega = c / t), the
//! rebound velocity (the restitution that the damping of 10 % of critical leaves), and the
//! impulse the floor took against the particle's change of momentum (action equals reaction).
//!
//! `cargo run --release -p ditch-contact --example push_off_floor`

use ditch_contact::{Contact, ContactParams, MasterSurface, Slaves};
use ditch_math::DVec2;

fn main() {
    let (dx, c0, v0) = (0.01, 50.0, 1.0);
    let mass = [1000.0 * dx * dx];
    // From (-1, 0) to (1, 0) in two faces: normals up, +z of the x-z plane.
    let mut floor =
        MasterSurface::new(vec![DVec2::new(-1.0, 0.0), DVec2::ZERO, DVec2::new(1.0, 0.0)], vec![[0, 1, 0], [1, 2, 0]]);
    let t = 0.5 * dx;
    let mut contact = Contact::new(ContactParams { thickness: t, ..ContactParams::default() }, c0);
    let dt = 0.1 * contact.stable_dt();
    let z0 = 2.0 * t;
    let (mut x, mut v) = ([DVec2::new(0.3, z0)], [DVec2::new(0.0, -v0)]);
    let (mut z_min, mut impulse, mut steps) = (f64::INFINITY, DVec2::ZERO, 0);
    // until the particle is back where it started
    while steps == 0 || x[0].y < z0 {
        let mut f = [DVec2::ZERO];
        contact.apply(Slaves { pos: &x, vel: &v, mass: &mass }, &[0], &mut floor, &mut f);
        impulse += floor.total_force() * dt;
        v[0] += f[0] * (dt / mass[0]);
        x[0] += v[0] * dt;
        z_min = z_min.min(x[0].y);
        steps += 1;
    }
    println!(
        "contact thickness t = {:.1} mm, stable step {:.2e} s, {steps} steps of {dt:.2e} s",
        t * 1e3,
        contact.stable_dt()
    );
    println!(
        "deepest point {:.4} mm into the layer (undamped, v0 t / c = {:.4} mm)",
        (t - z_min) * 1e3,
        v0 * t / c0 * 1e3
    );
    let zeta = contact.params.damping;
    let e_linear = (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp();
    println!(
        "rebound {:.3} m/s: restitution {:.3} (a linear spring-dashpot at zeta = {zeta}: {e_linear:.3}; the contact never pulls)",
        v[0].y,
        v[0].y / v0
    );
    let dp = (v[0] - DVec2::new(0.0, -v0)) * mass[0];
    println!("impulse on the floor {:.3e} N s, particle momentum change {:.3e} N s", impulse.y, dp.y);
}
