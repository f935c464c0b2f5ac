//! dam_break_lobovsky_2d: the pressure peak of the surge on the far wall against
//! Lobovsky et al. (2014), sensor 1, with three density treatments.

use anyhow::Context;
use ditch_sph::{Correction, Shepard};

use crate::Mode;
use crate::analysis::windowed_peak;
use crate::suite::{Ctx, Output, col, go};

/// dam_break_lobovsky_2d.
pub fn run(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let mut case = ctx.case()?;
    if ctx.mode == Mode::Full {
        case.dx *= 0.5;
    }
    let refs = ditch_io::history::read_csv(&ctx.reference("lobovsky_2014_dam_break.csv"))?;
    let sensor = refs.require("sensor")?.iter().position(|&s| s == 1.0).context("no sensor 1 in the reference")?;
    let (p_ref, t_ref) = (refs.require("peak_p_over_rhogH")?[sensor], refs.require("t_peak_sqrt_g_over_H")?[sensor]);
    let (rho, g) = (case.water.rho0, case.gravity);
    let h = case.blocks[0].max[1];
    let window = ctx.checks.param("window")?;
    let variants = [
        ("none", Correction::None, Shepard::Off),
        ("shepard", Correction::None, Shepard::Steps(ctx.checks.param("shepard_every")? as usize)),
        ("rusanov", Correction::Rusanov { xi: ctx.checks.param("rusanov_xi")? }, Shepard::Off),
    ];
    let src = "Lobovsky et al. 2014, H = 300 mm, sensor 1";
    let (mut particles, mut steps, mut wall) = (0, 0, 0.0);
    for (label, corr, shepard) in variants {
        case.fluid.correction = corr;
        case.fluid.shepard = shepard;
        let o = go(&case, None, vec![])?;
        (particles, steps, wall) = (o.particles, steps + o.steps as usize, wall + o.wall_s);
        let t = col(&o, "t")?;
        // the sensor's face: the mean of the gauges over it
        let faces: Vec<Vec<f64>> =
            case.gauges.iter().map(|gs| col(&o, &format!("{}_p", gs.name))).collect::<Result<_, _>>()?;
        let face: Vec<f64> =
            (0..t.len()).map(|k| faces.iter().map(|f| f[k]).sum::<f64>() / faces.len() as f64).collect();
        let (peak, t_peak) = windowed_peak(&t, &face, window, f64::INFINITY);
        let (pn, tn) = (peak / (rho * g * h), t_peak * (g / h).sqrt());
        let c = &mut ctx.checks;
        c.metric(&format!("peak_error_{label}"), (pn / p_ref - 1.0).abs(), "-", src);
        c.metric(&format!("peak_over_rho_g_H_{label}"), pn, "-", &format!("experiment: {p_ref}"));
        c.metric(&format!("peak_time_error_{label}"), (tn / t_ref - 1.0).abs(), "-", src);
    }
    Ok(ctx.row(2, particles, steps, wall)?.into())
}
