//! The 3D ditching strips (issue 13): `ditching_2d_6deg` with its plate extruded across
//! a periodic width, in a 3D translating periodic domain, and `ditching_2d_elastic` with
//! its strip a shell across that width, each against the 2D case at the same dx, run
//! length and time integration.

use anyhow::Context;
use ditch_case::Case;
use ditch_case::structure::ModelSpec;

use crate::Mode;
use crate::analysis::{impulse, interp, last, peak_abs, peak_of_mean, rms_rel, smooth};
use crate::cases::ditching::{normal_force, pitch, velocity};
use crate::cases::ditching_elastic::peak_deflection;
use crate::cases::periodic_width;
use crate::suite::{Ctx, Output, col, go};

/// The 2D cases these are made from.
const FLAT: &str = "ditching_2d_6deg";
const FLAT_ELASTIC: &str = "ditching_2d_elastic";

/// The run's end: `quick_run_fraction` of t_end in --quick, t_end in --full.
fn run_end(ctx: &Ctx, case: &Case) -> anyhow::Result<f64> {
    let fraction = if ctx.mode == Mode::Quick { ctx.checks.param("quick_run_fraction")? } else { 1.0 };
    Ok(fraction * case.t_end)
}

/// ditching_3d_strip.
pub fn run(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let case = ctx.case()?;
    let (theta, (u, _)) = (pitch(&case)?, velocity(&case)?);
    let (w, t_end) = (periodic_width(&case)?, run_end(ctx, &case)?);
    let window = ctx.checks.param("load_cell_window")?;
    let mut flat = ctx.case_named(FLAT)?;
    flat.dx = case.dx;
    let (o3, o2) = (go(&case, Some(t_end), vec![])?, go(&flat, Some(t_end), vec![])?);
    let (t3, t2) = (col(&o3, "t")?, col(&o2, "t")?);
    let f3: Vec<f64> = normal_force(&o3, "plate", theta)?.iter().map(|f| f / w).collect();
    let f2 = normal_force(&o2, "plate", theta)?;
    let (i3, i2) = (impulse(&t3, &f3), impulse(&t2, &f2));
    let (p3, p2) = (peak_of_mean(&t3, &f3, window), peak_of_mean(&t2, &f2, window));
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
    c.metric("centre_pressure_peak_3d", peak_of_mean(&t3, &g3, window), "Pa", "centre gauge, running mean");
    c.metric("centre_pressure_peak_2d", peak_of_mean(&t2, &g2, window), "Pa", "centre gauge, running mean");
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

/// ditching_3d_strip_elastic.
pub fn elastic(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let case = ctx.case()?;
    let (theta, uv) = (pitch_of_shell(&case)?, velocity(&case)?);
    let (w, t_end) = (periodic_width(&case)?, run_end(ctx, &case)?);
    let st = case.structures.first().context("the case needs a structure")?;
    let (ModelSpec::Plate { nx, section, .. }, subcycle) = (&st.model, st.subcycle) else {
        anyhow::bail!("the case needs a Plate structure")
    };
    let mut flat = ctx.case_named(FLAT_ELASTIC)?;
    flat.dx = case.dx;
    for s in &mut flat.structures {
        s.subcycle = subcycle;
        if let ModelSpec::Strip { elements, thickness, .. } = &mut s.model {
            (*elements, *thickness) = (*nx, section.thickness);
        }
    }
    let (o3, o2) = (go(&case, Some(t_end), vec![])?, go(&flat, Some(t_end), vec![])?);
    let c = &mut ctx.checks;
    for p in ["rear", "centre", "front"] {
        let (d3, d2) = (peak_deflection(&o3, p, theta, uv)?, peak_deflection(&o2, p, theta, uv)?);
        c.metric(
            &format!("deflection_difference_{p}"),
            (d3 - d2).abs() / d2,
            "-",
            "2D case, same dx, normal to the plate",
        );
        c.metric(&format!("peak_deflection_3d_{p}"), d3 * 1e3, "mm", "relative to the frames");
        c.metric(&format!("peak_deflection_2d_{p}"), d2 * 1e3, "mm", "relative to the frames");
    }
    let (t3, t2) = (col(&o3, "t")?, col(&o2, "t")?);
    let f3: Vec<f64> = normal_force(&o3, "strip", theta)?.iter().map(|f| f / w).collect();
    let (i3, i2) = (impulse(&t3, &f3), impulse(&t2, &normal_force(&o2, "strip", theta)?));
    c.metric("impulse_difference", (i3 - i2).abs() / i2, "-", "2D case, normal force per unit width");
    let ey = peak_abs(&col(&o3, "centre_strain_y_outer")?).max(peak_abs(&col(&o3, "centre_strain_y_inner")?));
    c.metric("y_strain_ratio_centre", ey / peak_abs(&col(&o3, "centre_strain_x_outer")?), "-", "plane strain");
    c.metric("crossings", last(&col(&o3, "strip_crossings")?), "-", "particles behind the shell");
    c.metric("plastic_dissipation_3d", last(&col(&o3, "strip_plastic")?) / w, "J/m", "per unit width");
    c.metric("plastic_dissipation_2d", last(&col(&o2, "strip_plastic")?), "J/m", "J2, Al 2024-T3");
    c.metric("wall_time_3d", o3.wall_s, "s", "2 threads");
    c.metric("wall_time_2d", o2.wall_s, "s", "2 threads");
    Ok(ctx.row_of(&case, &o3)?.into())
}

/// The pitch of a placed shell plate: its placement's angle [rad].
pub fn pitch_of_shell(case: &Case) -> anyhow::Result<f64> {
    let p = case.structures.first().and_then(|s| s.place.as_ref()).context("the plate needs a placement")?;
    Ok(p.angle_deg.to_radians().abs())
}
