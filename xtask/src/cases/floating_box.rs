//! floating_box_2d and floating_box_3d: a free rigid box settles in a tank; its draft
//! against Archimedes.

use anyhow::{Context, bail};
use ditch_case::case::Shape;
use ditch_case::structure::ModelSpec;

use crate::Mode;
use crate::analysis::mean_over;
use crate::suite::{Ctx, Output, col, go};

/// Water depth from a snapshot: the volume of the particles whose distance from the box
/// axis (|x - xc| in 2D, max(|x - xc|, |y - yc|) in 3D) lies in `[r0, r1)`, over the plan
/// area of that band (per unit width in 2D), robust to a disordered surface layer.
fn depth_over(s: &ditch_case::Snapshot, dim: usize, c: [f64; 2], r0: f64, r1: f64) -> f64 {
    let r = |p: &[f64; 3]| if dim == 3 { (p[0] - c[0]).abs().max((p[1] - c[1]).abs()) } else { (p[0] - c[0]).abs() };
    let area = if dim == 3 { 4.0 * (r1 * r1 - r0 * r0) } else { 2.0 * (r1 - r0) };
    s.pos.iter().zip(&s.volume).filter(|(p, _)| (r0..r1).contains(&r(p))).map(|(_, v)| v).sum::<f64>() / area
}

/// floating_box_2d, floating_box_3d.
pub fn run(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let case = ctx.case()?;
    let t_end = if ctx.mode == Mode::Quick { case.t_end.min(ctx.checks.param("quick_t_end")?) } else { case.t_end };
    let st = case.structures.first().context("no structure")?;
    let ModelSpec::Rigid { shape: Shape::Box { min, max }, mass, .. } = &st.model else {
        bail!("floating_box needs a Rigid Box");
    };
    let dim = case.dim;
    let (w, depth) = (max[0] - min[0], if dim == 3 { max[1] - min[1] } else { 1.0 });
    let centre = [0.5 * (min[0] + max[0]), if dim == 3 { 0.5 * (min[1] + max[1]) } else { 0.0 }];
    let o = go(&case, Some(t_end), vec![t_end])?;
    let t = col(&o, "t")?;
    // readings: means over the last part of the run, once the heave has settled
    let t0 = t_end - ctx.checks.param("reading_window")?;
    let bottom = min[dim - 1] + mean_over(&t, &col(&o, "bottom_uz")?, t0, t_end);
    let fz = mean_over(&t, &col(&o, "box_Fz")?, t0, t_end);
    let s = &o.snapshots[0];
    let dx = case.dx;
    let tank = case.tank.as_ref().context("floating_box needs a tank")?;
    // a square box centred in a square tank in 3D (the bands are square rings); the far
    // field from 5 dx beside the box, the water under it to 2 dx from its sides
    let half = 0.5 * (tank.max[0] - tank.min[0]);
    let far = tank.min[dim - 1] + depth_over(s, dim, centre, 0.5 * w + 5.0 * dx, half);
    let under = tank.min[dim - 1] + depth_over(s, dim, centre, 0.0, 0.5 * w - 2.0 * dx);
    let draft = mass / (case.water.rho0 * w * depth);
    let r = "Archimedes, m / (rho w)";
    let c = &mut ctx.checks;
    c.metric("draft_error", ((far - bottom) - draft).abs() / dx, "dx", r);
    // the mean contact force on a body at rest is its weight by its own equation of
    // motion: a check of the bookkeeping, not of the water, so reported only
    c.metric("vertical_force_error", (fz / (mass * case.gravity) - 1.0).abs(), "-", "weight m g (identity at rest)");
    c.metric("draft", (far - bottom) * 1e3, "mm", r);
    c.metric("gap_under_box", (bottom - under) / dx, "dx", "water top + dx/2 to box bottom");
    c.metric("far_field_level", far, "m", "particle volume over plan area");
    Ok(ctx.row_of(&case, &o)?.into())
}
