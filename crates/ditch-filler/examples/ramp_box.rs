//! Fill a 2D box of 0.6 m x 0.3 m with particles whose size doubles along x (h from 6 mm to
//! 12 mm, dx = h / 1.5 from 4 mm to 8 mm): lattice start, EWVT, then colour-gradient shifting,
//! all with the defaults.
//!
//! Printed: the particle count against `particle_count`'s estimate and the time; the quality
//! figures (colour RMS overall and inside, the largest colour deviation, the volume error,
//! the smallest pair and wall distances in local spacings, particles outside); and, in four
//! slices along x, the particles per unit area against the size field's 1 / dx^2.
//!
//! `cargo run --release -p ditch-filler --example ramp_box`

use std::time::Instant;

use ditch_filler::{DomainSpec, FillError, FillSpec, SizeSpec, fill, particle_count};
use ditch_math::DVec2;

fn main() -> Result<(), FillError> {
    let (lx, lz, h0) = (0.6, 0.3, 0.006);
    let size = SizeSpec::Ramp { from: h0, to: 2.0 * h0, origin: vec![0.0, 0.0], direction: vec![1.0, 0.0], length: lx };
    let spec = FillSpec::new(DomainSpec::Box { min: vec![0.0, 0.0], max: vec![lx, lz] }, size);
    let t = Instant::now();
    let f = fill::<DVec2>(&spec)?;
    let q = &f.quality;
    println!(
        "{} particles ({} estimated), {} ghosts, in {:.2} s: {} EWVT + {} CGS iterations",
        q.particles,
        particle_count::<DVec2>(&spec)?,
        q.ghosts,
        t.elapsed().as_secs_f64(),
        q.ewvt_iterations,
        q.cgs_iterations
    );
    println!(
        "colour RMS {:.4} ({:.4} over {} interior particles), max |C - 1| {:.4}",
        q.colour_rms, q.colour_rms_interior, q.interior_particles, q.colour_max_deviation
    );
    println!(
        "volume error {:.1e}, smallest pair distance {:.3} dx, smallest wall distance {:.3} dx, {} outside",
        q.volume_error, q.min_distance, q.min_wall_distance, q.outside
    );
    // dx(x) = h(x) / h_factor, h linear in x: the density of the field in each slice
    for k in 0..4 {
        let (a, b) = (k as f64 * lx / 4.0, (k + 1) as f64 * lx / 4.0);
        let n = f.pos.iter().filter(|x| x.x >= a && x.x < b).count();
        let dx = |x: f64| h0 * (1.0 + x / lx) / spec.h_factor;
        // the integral of dx^-2 over the slice, divided by its width
        let target = (1.0 / dx(a) - 1.0 / dx(b)) * lx / (h0 / spec.h_factor) / (b - a);
        println!("x in [{a:.2}, {b:.2}): {:7.0} particles per m^2 (1/dx^2: {target:7.0})", n as f64 / ((b - a) * lz));
    }
    Ok(())
}
