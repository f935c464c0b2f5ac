//! A clamped square plate under a point load, run to rest by the explicit integrator.
//!
//! 0.5 m x 0.5 m aluminium (elastic Al 2024-T3), 2 mm thick, 16 x 16 Belytschko-Tsay
//! shells, all edges clamped, 10 N at the centre (deflection about an eighth of the
//! thickness, so the geometrically nonlinear shells stay near the linear answer). The
//! explicit steps at 0.9 of the stable step with mass-proportional damping near critical
//! for the lowest mode (dynamic relaxation), the load applied each step as a driver applies
//! contact forces.
//!
//! Printed: the stable step and the steps run; the centre deflection against the linear
//! static solution of the same mesh (`implicit::static_solve`, sparse Cholesky) and
//! against the thin-plate value 0.0056 P a^2 / D (Timoshenko & Woinowsky-Krieger 1959,
//! table 35); the energy balance; the contact faces the plate offers.
//!
//! `cargo run --release -p ditch-fe --example clamped_plate`

use ditch_fe::{ContactFaces, FeError, Material, dof, implicit, mesh::PlateMesh};
use ditch_math::DVec3;

fn main() -> Result<(), FeError> {
    let (a, t, load) = (0.5, 0.002, 10.0);
    let mesh = PlateMesh { nx: 16, ny: 16, lx: a, ly: a, ..Default::default() };
    let mut m = mesh.builder(t, 3, "al2024_t3_elastic")?.build()?;
    for n in mesh.edge_nodes() {
        m.fix(n, dof::ALL);
    }
    let centre = mesh.node(8, 8);

    // D = E t^3 / 12 (1 - nu^2); lowest mode omega = 35.99 / a^2 sqrt(D / rho t)
    let mat = Material::preset("al2024_t3_elastic")?;
    let d = mat.young * t.powi(3) / (12.0 * (1.0 - mat.poisson * mat.poisson));
    let omega = 35.99 / (a * a) * (d / (mat.density * t)).sqrt();
    m.set_damping(1.8 * omega);
    let mut steps = 0;
    while m.time() < 0.05 {
        m.clear_forces();
        m.add_force(centre, DVec3::new(0.0, 0.0, -load));
        let dt = 0.9 * m.stable_dt();
        m.step(dt)?;
        steps += 1;
    }
    let w = -m.displacement(centre).z;
    let w_static = -implicit::static_solve(&m)?[centre].0.z;
    let w_plate = 0.0056 * load * a * a / d;
    println!("stable step {:.2e} s, {steps} steps to t = {:.3} s", m.stable_dt(), m.time());
    println!(
        "centre deflection {:.4} mm: static solve of the mesh {:.4} mm ({:+.2} %), thin-plate theory {:.4} mm ({:+.2} %)",
        w * 1e3,
        w_static * 1e3,
        100.0 * (w / w_static - 1.0),
        w_plate * 1e3,
        100.0 * (w / w_plate - 1.0)
    );
    let e = m.energies();
    println!(
        "energies: external work {:.3e} J = elastic {:.3e} + damping {:.3e} + kinetic {:.1e}, balance {:.1e}",
        e.external_work,
        e.elastic(),
        e.damping,
        e.kinetic,
        e.balance()
    );
    println!("contact faces: {} quads on {} nodes", m.surface().len(), m.n_nodes());
    Ok(())
}
