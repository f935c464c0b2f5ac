//! tied_column: particles tied to an elastic-fluid hex block below them, one column of
//! water: the pressure across the interface at rest, and a pulse sent down through it.
//! far_field_window: the same interface under a translating periodic window.

use anyhow::{Context, bail};
use ditch_case::build::build;
use ditch_case::case::KernelChoice;
use ditch_case::structure::ModelSpec;
use ditch_case::{Case, RunOptions, RunOutcome, run_scene};
use ditch_kernels::{CubicSpline, EquationOfState, Kernel, Wendland};
use ditch_math::DVec3;

use crate::analysis::{interp, last, line_at, mean_over};
use crate::limits::Checks;
use crate::suite::{Ctx, Output, col, go};

/// The column's geometry: the interface (top of the hex block) and the water level.
fn column_levels(case: &Case) -> anyhow::Result<(f64, f64)> {
    let Some(ModelSpec::Solid { mesh, .. }) = case.structures.first().map(|s| &s.model) else {
        bail!("tied_column needs a Solid structure");
    };
    let level = case.blocks.first().context("tied_column needs a block")?.max[2];
    Ok((mesh.origin[2] + mesh.size[2], level))
}

/// Plan area of the column (the periodic box).
fn column_area(case: &Case) -> anyhow::Result<f64> {
    let d = case.domain.as_ref().context("tied_column needs a periodic domain")?;
    Ok(d.periodic.iter().map(|p| p.hi - p.lo).product())
}

/// far_field_window: water at rest under a window that moves one length over a tied
/// block, its particles wrapped and tied again, the block frozen outside the window.
pub fn far_field(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let case = ctx.case()?;
    let (_, level) = column_levels(&case)?;
    let p = |z: f64| case.water.rho0 * case.gravity * (level - z);
    let o = go(&case, None, vec![])?;
    let t = col(&o, "t")?;
    let gauge = case.gauges.first().context("far_field_window needs a gauge in the window")?;
    let p_window = mean_over(&t, &col(&o, &format!("{}_p", gauge.name))?, 0.5 * case.t_end, case.t_end);
    let under = case.structures[0].probes.first().context("far_field_window needs a probe in the block")?;
    let p_block = col(&o, &format!("{}_pressure", under.name))?;
    let block_error = p_block.iter().map(|q| (q - p(under.point[2])).abs()).fold(0.0, f64::max) / p(under.point[2]);
    let tied = col(&o, "pool_tied")?;
    let c = &mut ctx.checks;
    let r = "rho0 g (H - z)";
    c.metric("window_pressure_error", (p_window / p(gauge.point[2]) - 1.0).abs(), "-", r);
    c.metric("block_pressure_error", block_error, "-", &format!("{r}, largest over the run"));
    c.metric("tie_count_change", (last(&tied) / tied[1] - 1.0).abs(), "-", "every wrapped particle tied again");
    c.metric("wraps_per_particle", last(&col(&o, "wrapped")?) / o.particles as f64, "-", "the window's travel");
    c.metric("frozen_nodes", last(&col(&o, "pool_frozen")?), "-", "outside the window");
    Ok(ctx.row_of(&case, &o)?.into())
}

/// tied_column.
pub fn run(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let case = ctx.case()?;
    let (zi, level) = column_levels(&case)?;
    let rho_g = case.water.rho0 * case.gravity;
    // (1) at rest under gravity: mean readings over the last two thirds of the run
    let o = go(&case, None, vec![])?;
    let t = col(&o, "t")?;
    let t0 = case.t_end / 3.0;
    let mean = |c: &str| col(&o, c).map(|v| mean_over(&t, &v, t0, case.t_end));
    let (mut zs, mut ps) = (Vec::new(), Vec::new());
    for g in &case.gauges {
        zs.push(g.point[2]);
        ps.push(mean(&format!("{}_p", g.name))?);
    }
    let (mut zh, mut ph) = (Vec::new(), Vec::new());
    for pr in &case.structures[0].probes {
        zh.push(pr.point[2]);
        ph.push(mean(&format!("{}_pressure", pr.name))?);
    }
    let p_theory = rho_g * (level - zi);
    let (p_sph, p_hex) = (line_at(&zs, &ps, zi), line_at(&zh, &ph, zi));
    let weight = rho_g * (level - zi) * column_area(&case)?;
    let fz = mean("pool_Fz")?;
    // the profiles against p = rho g (level - z), largest gap at a gauge over the interface pressure
    let profile = |z: &[f64], p: &[f64]| {
        z.iter().zip(p).map(|(z, p)| (p - rho_g * (level - z)).abs()).fold(0.0, f64::max) / p_theory
    };
    let r = "rho0 g (H - z)";
    let c = &mut ctx.checks;
    c.metric("interface_pressure_continuity", (p_sph - p_hex).abs() / p_theory, "-", "SPH vs hex");
    c.metric("interface_pressure_sph", p_sph, "Pa", "line fit of the gauges at z = 0");
    c.metric("interface_pressure_hex", p_hex, "Pa", "line fit of the elements at z = 0");
    c.metric("interface_pressure_theory", p_theory, "Pa", r);
    c.metric("sph_profile_error", profile(&zs, &ps), "-", r);
    c.metric("hex_profile_error", profile(&zh, &ph), "-", r);
    // at rest the ties carry the particles' weight by the particles' own equations of
    // motion: a check of the bookkeeping, not of the interface, so reported only
    c.metric("interface_force_error", (-fz / weight - 1.0).abs(), "-", "weight of the particles (identity at rest)");
    // (2) a pressure pulse sent down across the interface, gravity off
    pulse_run(&case, zi, level, c)?;
    Ok(ctx.row_of(&case, &o)?.into())
}

/// The pulse test: gravity off, the water at rest but for a cos^2 pressure pulse
/// (params `pulse`: centre and half-width as fractions of the particle layer H above the
/// interface, amplitude [Pa]) with the velocity -p / (rho0 c0) of a wave running down.
/// The same pulse also runs down a reference column of particles only (the block's place
/// filled with particles), so that what the interface changes is the difference of the
/// two runs: at the gauge a distance d (params `pulse_gauge`, a fraction of H) above the
/// interface it is the reflected wave; the element d below the interface against the
/// particles there in the reference gives the transmission. Both runs end before the echo
/// of the pulse off the bottom (fixed, or free in the reference) reaches the gauges.
fn pulse_run(case: &Case, zi: f64, level: f64, checks: &mut Checks) -> anyhow::Result<()> {
    let p = checks.params("pulse")?;
    let h = level - zi;
    let (zc, w, amplitude) = (zi + p[0] * h, p[1] * h, p[2]);
    let d = checks.param("pulse_gauge")? * h;
    let mut c = case.clone();
    c.gravity = 0.0;
    c.blocks.iter_mut().for_each(|b| b.hydrostatic = false);
    let Some(ModelSpec::Solid { hydrostatic, mesh, .. }) = c.structures.first_mut().map(|s| &mut s.model) else {
        bail!("tied_column needs a Solid structure");
    };
    *hydrostatic = None;
    let depth = mesh.size[2];
    let c0 = case.water.c0;
    c.t_end = (zc + w - zi + d + 2.0 * w) / c0;
    if zc - w - zi + 2.0 * depth - d < c.t_end * c0 {
        bail!("the hex block is too short for the pulse test");
    }
    let nearest = |pts: Vec<(String, f64)>, z: f64| {
        pts.into_iter().min_by(|a, b| (a.1 - z).abs().total_cmp(&(b.1 - z).abs())).map(|p| p.0).unwrap_or_default()
    };
    let above = nearest(c.gauges.iter().map(|g| (format!("{}_p", g.name), g.point[2])).collect(), zi + d);
    let below =
        nearest(c.structures[0].probes.iter().map(|p| (format!("{}_pressure", p.name), p.point[2])).collect(), zi - d);
    let mut reference = c.clone();
    reference.structures.clear();
    let mut fill = reference.blocks[0].clone();
    (fill.min[2], fill.max[2]) = (zi - depth, zi);
    reference.blocks.push(fill);
    let mut g = reference.gauges[0].clone();
    (g.name, g.point[2]) = ("below".into(), zi - d);
    reference.gauges.push(g);
    let run = |c: &Case| match c.kernel {
        KernelChoice::Wendland => pulse_scene::<Wendland>(c, zc, w, amplitude),
        KernelChoice::CubicSpline => pulse_scene::<CubicSpline>(c, zc, w, amplitude),
    };
    let (o, r) = (run(&c)?, run(&reference)?);
    let (pa, pb, ra, rb) = (col(&o, &above)?, col(&o, &below)?, col(&r, &above)?, col(&r, "below_p")?);
    let peak = |p: &[f64]| p.iter().map(|p| p.abs()).fold(0.0, f64::max);
    // the runs step differently: the reference read at the tied run's times
    let (t, tr) = (col(&o, "t")?, col(&r, "t")?);
    let change: Vec<f64> = t.iter().zip(&pa).map(|(t, a)| a - interp(&tr, &ra, *t)).collect();
    let incident = peak(&ra);
    checks.metric("pulse_reflection", peak(&change) / incident, "-", "tied minus all-particle run");
    checks.metric("pulse_transmission", peak(&pb) / peak(&rb), "-", "element over particles there");
    checks.metric("pulse_incident", incident, "Pa", &format!("set {amplitude} Pa, at the gauge"));
    checks.metric("pulse_wall_time", o.wall_s + r.wall_s, "s", "both runs");
    Ok(())
}

fn pulse_scene<K: Kernel>(c: &Case, zc: f64, w: f64, amplitude: f64) -> anyhow::Result<RunOutcome> {
    let mut scene = build::<DVec3, K>(c)?;
    let (eos, rho0, c0) = (scene.fluid.eos, c.water.rho0, c.water.c0);
    let p = &mut scene.fluid.parts;
    for i in 0..p.n_fluid {
        let s = (p.pos[i].z - zc) / w;
        let pi = if s.abs() < 1.0 { amplitude * (0.5 * std::f64::consts::PI * s).cos().powi(2) } else { 0.0 };
        (p.rho[i], p.rho_n[i], p.p[i]) = (eos.density(pi), eos.density(pi), pi);
        let v = DVec3::new(0.0, 0.0, -pi / (rho0 * c0));
        (p.vel[i], p.vel_n[i]) = (v, v);
    }
    let o = run_scene(c, scene, RunOptions::default())?;
    match &o.error {
        Some(e) => bail!("pulse run stopped: {e}"),
        None => Ok(o),
    }
}
