//! A 2D water column in the particle store: the fluid sums against their closed forms,
//! mirrored ghosts below the floor (that the sums leave out), and a reorder by cells that
//! keeps every particle's id with its fields.
//!
//! `cargo run --release -p ditch-particles --example column`

use ditch_math::{DVec2, Vector};
use ditch_particles::Particles;

fn main() {
    let (rho, g, dx) = (1000.0, 9.81, 0.01);
    let (nx, nz) = (20, 40);
    let (w, depth, h) = (nx as f64 * dx, nz as f64 * dx, 1.3 * dx);
    let mut p = Particles::<DVec2>::default();
    // rows from the floor up, x fastest; all moving at 0.5 m/s along x
    for j in 0..nz {
        for i in 0..nx {
            let x = DVec2::new(i as f64 + 0.5, j as f64 + 0.5) * dx;
            p.push(x, DVec2::new(0.5, 0.0), rho, rho * dx * dx, h);
        }
    }
    println!("{} particles in a {w} m x {depth} m column (2D: per metre of width)", p.len());
    println!("  mass {:.4} kg (rho W H = {:.4})", p.total_mass(), rho * w * depth);
    println!(
        "  potential energy {:.4} J (rho g W H^2 / 2 = {:.4})",
        p.potential_energy(g),
        rho * g * w * depth * depth / 2.0
    );
    let m = p.momentum();
    println!("  kinetic energy {:.4} J, momentum ({:.4}, {:.4}) kg m/s", p.kinetic_energy(), m.x, m.y);

    // Ghosts: mirror images below the floor z = 0 of the particles within the support 2h.
    let mirror = |x: DVec2| DVec2::new(x.x, -x.y);
    for i in 0..p.n_fluid {
        if p.pos[i].vertical() < 2.0 * h {
            p.push_ghost(i, mirror(p.pos[i]), mirror(p.vel[i]));
        }
    }
    println!(
        "{} ghosts after the {} fluid particles; the fluid mass is still {:.4} kg",
        p.len() - p.n_fluid,
        p.n_fluid,
        p.total_mass()
    );
    p.truncate_ghosts();

    // Reorder by cells of 2h, column by column (the solver sorts by its search grid's cells).
    let cell = |x: DVec2| ((x.x / (2.0 * h)) as usize, (x.y / (2.0 * h)) as usize);
    let mut perm: Vec<u32> = (0..p.len() as u32).collect();
    perm.sort_by_key(|&k| cell(p.pos[k as usize]));
    p.permute(&perm);
    println!("sorted by cells: entries 0..6 hold ids {:?}", &p.id[..6]);
    let whole = (0..p.len()).all(|k| {
        let id = p.id[k] as usize;
        p.pos[k] == DVec2::new((id % nx) as f64 + 0.5, (id / nx) as f64 + 0.5) * dx
    });
    println!("  every particle's position still matches its id: {whole}; mass {:.4} kg", p.total_mass());
}
