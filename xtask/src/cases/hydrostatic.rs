//! Water at rest in a tank: the pressure at the floor and along a line of gauges
//! against hydrostatics, mass conservation, the level of the free surface and the
//! spurious flow.

use anyhow::bail;

use crate::analysis::{max_norm, mean_over};
use crate::suite::{Ctx, Output, col, go};

/// hydrostatic_2d, hydrostatic_3d, hydrostatic_2d_graded.
pub fn run(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let case = ctx.case()?;
    let t_end = match ctx.mode {
        crate::Mode::Quick => ctx.checks.param("quick_t_end")?,
        crate::Mode::Full => case.t_end,
    };
    let o = go(&case, Some(t_end), vec![t_end])?;
    let t = col(&o, "t")?;
    let (rho0, g, dim) = (case.water.rho0, case.gravity, case.dim);
    let h = match (case.blocks.first(), case.fills.first()) {
        (Some(b), _) => b.max[dim - 1],
        (None, Some(f)) => match f.surface {
            Some(s) => s,
            None => bail!("a hydrostatic fill needs a surface"),
        },
        _ => bail!("no water"),
    };
    // readings: means over the last tenth of the run
    let t0 = 0.9 * t_end;
    let mean = |c: &str| col(&o, c).map(|v| mean_over(&t, &v, t0, t_end));
    let floor = mean("floor_p")?;
    let (mut num, mut den) = (0.0, 0.0);
    for gs in case.gauges.iter().filter(|g| g.name != "floor") {
        let z = gs.point[dim - 1];
        let th = rho0 * g * (h - z);
        num += (mean(&format!("{}_p", gs.name))? - th).powi(2);
        den += th * th;
    }
    let rho = col(&o, "rho_mean")?;
    let drift = (rho.last().unwrap() / rho[0] - 1.0).abs();
    let zmax = mean("z_max")? + 0.5 * case.dx;
    let vmax = max_norm(&o.snapshots[0].vel);
    let c = &mut ctx.checks;
    let r = "hydrostatics p = rho g (H - z)";
    c.metric("floor_pressure_error", (floor / (rho0 * g * h) - 1.0).abs(), "-", r);
    c.metric("profile_l2_error", (num / den).sqrt(), "-", r);
    c.metric("mean_density_drift", drift, "-", "mass conservation");
    c.metric("free_surface_offset", (zmax - h).abs() / case.dx, "dx", "initial level H");
    c.metric("simulated_time", t_end, "s", "run length");
    c.metric("max_velocity", vmax / (g * h).sqrt(), "sqrt(g H)", "at rest");
    Ok(ctx.row_of(&case, &o)?.into())
}
