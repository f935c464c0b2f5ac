//! The 3D ditching strip (issue 13): `ditching_2d_6deg` with its plate extruded across
//! a periodic width, in a 3D translating periodic domain, against the 2D case at the
//! same dx and run length.

use anyhow::Context;
use ditch_case::Case;

use crate::Mode;
use crate::analysis::{impulse, interp, last, rms_rel, smooth};
use crate::cases::ditching::{normal_force, pitch, velocity};
use crate::suite::{Ctx, Output, col, go};

/// The 2D case this one is made from.
const FLAT: &str = "ditching_2d_6deg";

/// The periodic width in y [m].
fn width(case: &Case) -> anyhow::Result<f64> {
    let d = case.domain.as_ref().context("the case needs a domain")?;
    let y = d.periodic.iter().find(|p| p.axis == 1).context("the case needs a periodic y axis")?;
    Ok(y.length())
}

/// ditching_3d_strip.
pub fn run(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let case = ctx.case()?;
    let (theta, (u, _)) = (pitch(&case)?, velocity(&case)?);
    let w = width(&case)?;
    let fraction = if ctx.mode == Mode::Quick { ctx.checks.param("quick_run_fraction")? } else { 1.0 };
    let t_end = fraction * case.t_end;
    let window = ctx.checks.param("load_cell_window")?;
    let mut flat = ctx.case_named(FLAT)?;
    flat.dx = case.dx;
    let (o3, o2) = (go(&case, Some(t_end), vec![])?, go(&flat, Some(t_end), vec![])?);
    let (t3, t2) = (col(&o3, "t")?, col(&o2, "t")?);
    let f3: Vec<f64> = normal_force(&o3, "plate", theta)?.iter().map(|f| f / w).collect();
    let f2 = normal_force(&o2, "plate", theta)?;
    let (i3, i2) = (impulse(&t3, &f3), impulse(&t2, &f2));
    let peak = |t: &[f64], f: &[f64]| smooth(t, f, window).into_iter().fold(0.0, f64::max);
    let (p3, p2) = (peak(&t3, &f3), peak(&t2, &f2));
    let (g3, g2) = (col(&o3, "centre_p")?, col(&o2, "centre_p")?);
    let (gs3, gs2) = (smooth(&t3, &g3, window), smooth(&t2, &g2, window));
    let on_t3: Vec<f64> = t3.iter().map(|&t| interp(&t2, &gs2, t)).collect();
    let c = &mut ctx.checks;
    c.metric("impulse_difference", (i3 - i2).abs() / i2, "-", "2D case, same dx, normal force per unit width");
    c.metric("peak_force_difference", (p3 - p2).abs() / p2, "-", "2D case, load-cell running mean");
    c.metric("impulse_3d", i3, "N s/m", "normal force over the run, per unit width");
    c.metric("impulse_2d", i2, "N s/m", "normal force over the run");
    c.metric("peak_force_3d", p3, "N/m", "load-cell running mean");
    c.metric("peak_force_2d", p2, "N/m", "load-cell running mean");
    let gp = |g: &[f64]| g.iter().cloned().fold(0.0, f64::max);
    c.metric("centre_pressure_peak_3d", gp(&gs3), "Pa", "centre gauge, running mean");
    c.metric("centre_pressure_peak_2d", gp(&gs2), "Pa", "centre gauge, running mean");
    c.metric(
        "centre_pressure_rms_difference",
        rms_rel(&t3, &gs3, &on_t3, 0.1 * t_end, t_end),
        "-",
        "centre gauge histories",
    );
    let shift = last(&col(&o3, "domain_shift")?);
    c.metric("domain_shift_error", (shift - u * last(&t3)).abs() / (u * last(&t3)), "-", "faces follow the plate, U t");
    c.metric("wall_time_3d", o3.wall_s, "s", "2 threads");
    c.metric("wall_time_2d", o2.wall_s, "s", "2 threads");
    c.metric("particles_2d", o2.particles as f64, "-", "the 2D case at this dx");
    Ok(ctx.row_of(&case, &o3)?.into())
}
