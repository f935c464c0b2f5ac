//! plate_slam_2d: a rigid flat plate entering calm water, the first pressure peak
//! against the acoustic limit rho c0 V and the pressure noise under the plate, with
//! three density treatments.

use anyhow::bail;
use ditch_case::case::Shape;
use ditch_sph::{Correction, Shepard};

use crate::Mode;
use crate::analysis::windowed_peak;
use crate::suite::{Ctx, Output, col, go};

/// plate_slam_2d.
pub fn run(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let mut case = ctx.case()?;
    let t_snap = ctx.checks.param(if ctx.mode == Mode::Quick { "quick_snapshot" } else { "full_snapshot" })?;
    if ctx.mode == Mode::Full {
        case.dx *= 0.5;
    }
    let Some(plate) = case.bodies.first() else { bail!("plate_slam_2d needs a plate body") };
    let Shape::Plate { centre, width, .. } = &plate.shape else { bail!("plate_slam_2d needs a Plate") };
    let (width, plate_z) = (*width, centre[1]);
    let v = -plate.velocity.as_ref().map_or(0.0, |v| v[1]);
    let (rho0, c0) = (case.water.rho0, case.water.c0);
    let p_ac = rho0 * c0 * v;
    let variants = [
        ("none", Correction::None, Shepard::Off),
        ("shepard_every20", Correction::None, Shepard::Steps(ctx.checks.param("shepard_every")? as usize)),
        ("rusanov", Correction::Rusanov { xi: ctx.checks.param("rusanov_xi")? }, Shepard::Off),
    ];
    let (mut particles, mut steps, mut wall) = (0, 0, 0.0);
    let mut noise = Vec::new();
    let reference = "acoustic limit rho c0 V";
    for (label, corr, shepard) in variants {
        case.fluid.correction = corr;
        case.fluid.shepard = shepard;
        let o = go(&case, Some(t_snap), vec![t_snap])?;
        (particles, steps, wall) = (o.particles, steps + o.steps as usize, wall + o.wall_s);
        let t = col(&o, "t")?;
        let pc = col(&o, "centre_p")?;
        // The acoustic stage lasts until relief from the plate edges reaches the centre.
        let t_ac = 0.5 * width / c0;
        let (peak, _) = windowed_peak(&t, &pc, 5.0 * case.dx / c0, t_ac);
        let raw = pc.iter().zip(&t).filter(|(_, t)| **t <= t_ac).map(|(p, _)| *p).fold(f64::NEG_INFINITY, f64::max);
        let s = &o.snapshots[0];
        let depth = plate_z - v * s.t;
        let (mut sum, mut n) = (0.0, 0);
        for k in 0..s.p.len() {
            let [x, _, z] = s.pos[k];
            if x.abs() < 0.5 * width && z < depth && z > depth - 0.1 {
                sum += (s.p[k] - s.p_smooth[k]).powi(2);
                n += 1;
            }
        }
        let rms = (sum / n.max(1) as f64).sqrt();
        noise.push(rms);
        let c = &mut ctx.checks;
        c.metric(&format!("first_peak_error_{label}"), (peak / p_ac - 1.0).abs(), "-", reference);
        c.metric(&format!("raw_peak_over_rho_c0_V_{label}"), raw / p_ac, "-", reference);
        c.metric(&format!("pressure_noise_{label}"), rms, "Pa", "RMS of p minus kernel-smoothed p under the plate");
    }
    let c = &mut ctx.checks;
    c.metric("noise_reduction_rusanov", noise[0] / noise[2], "x", "issue 2: Rusanov cuts the noise");
    c.metric("noise_reduction_shepard", noise[0] / noise[1], "x", "against no correction");
    Ok(ctx.row(2, particles, steps, wall)?.into())
}
