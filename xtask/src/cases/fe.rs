//! The fe_ cases: structural verification of ditch-fe (issue 3). Each case has
//! `cases/fe_NAME.ron` (the parameters of [`harness`], `deny_unknown_fields`) and
//! `validation/fe_NAME/` (README, limits, reference tables).

use std::time::Instant;

use anyhow::{Context, bail};
use serde::de::DeserializeOwned;

use super::fe_harness as harness;
use crate::Mode;
use crate::suite::{Ctx, Output};
use harness::{CantileverCase, FirstYieldCase, PlateCase, PlateSupport, VibrationCase};

/// The case file's parameters.
pub(super) fn params<T: DeserializeOwned>(ctx: &Ctx) -> anyhow::Result<T> {
    ron::from_str(&ctx.text()?).with_context(|| ctx.case_path(ctx.name).display().to_string())
}

/// A single number from a reference table of the case's validation folder.
fn table_value(ctx: &Ctx, file: &str, column: &str) -> anyhow::Result<f64> {
    let t = ditch_io::history::read_csv(&ctx.reference(file))?;
    Ok(t.require(column)?[0])
}

/// fe_clamped_plate, fe_simply_supported_plate: the centre deflection under uniform
/// pressure by dynamic relaxation against Kirchhoff plate theory and the implicit solve.
pub fn plate(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let c: PlateCase = params(ctx)?;
    let t0 = Instant::now();
    let r = harness::plate_static(&c)?;
    let wall = t0.elapsed().as_secs_f64();
    let (column, src) = match c.support {
        PlateSupport::Clamped => ("clamped_centre_deflection", "Taylor & Govindjee 2004"),
        PlateSupport::Simple => ("simply_supported_centre_deflection", "Timoshenko & Woinowsky-Krieger 1959"),
    };
    let exact = table_value(ctx, "plate_benchmarks.csv", column)?;
    let k = &mut ctx.checks;
    k.metric("centre_deflection_error", (r.coeff / exact - 1.0).abs(), "-", &format!("{src}: {exact} q a^4/D"));
    k.metric(
        "dr_vs_implicit_same_mesh",
        (r.coeff / r.reference_coeff - 1.0).abs(),
        "-",
        "faer sparse Cholesky, same mesh",
    );
    k.metric("centre_coefficient", r.coeff, "q a^4/D", &format!("analytic {exact}"));
    Ok(ctx.row(3, r.elements, r.steps, wall)?.into())
}

/// fe_plate_frequency: the first frequency of free vibration, the energy balance and
/// the hourglass energy.
pub fn frequency(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let mut c: VibrationCase = params(ctx)?;
    if ctx.mode == Mode::Quick {
        c.periods = c.periods.min(ctx.checks.param("quick_periods")?);
    }
    let t0 = Instant::now();
    let r = harness::plate_vibration(&c)?;
    let wall = t0.elapsed().as_secs_f64();
    let f0 = c.analytic_frequency();
    let k = &mut ctx.checks;
    let kirchhoff = format!("Kirchhoff f11 = {f0:.2} Hz");
    k.metric("first_frequency_error", (r.frequency / f0 - 1.0).abs(), "-", &kirchhoff);
    k.metric("energy_drift", r.energy_drift, "E/E0", "energy balance, issue 3");
    k.metric("hourglass_over_internal", r.hourglass_ratio, "-", "issue 3");
    k.metric("first_frequency", r.frequency, "Hz", &kirchhoff);
    Ok(ctx.row(3, r.elements, r.steps, wall)?.into())
}

/// fe_cantilever_beam (2D beam) and fe_cantilever_shell (a strip of shells): the tip
/// deflection and the root gauge against beam theory.
pub fn cantilever(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let c: CantileverCase = params(ctx)?;
    let shell = ctx.name.ends_with("shell");
    let t0 = Instant::now();
    let r = if shell { harness::cantilever_shell(&c)? } else { harness::cantilever_2d(&c)? };
    let wall = t0.elapsed().as_secs_f64();
    let src = if shell { "P L^3 / (3 E I), nu = 0" } else { "P L^3 / (3 E I)" };
    let k = &mut ctx.checks;
    k.metric("tip_deflection_error", (r.ratio - 1.0).abs(), "-", src);
    k.metric(
        "dr_vs_implicit_same_mesh",
        (r.ratio / r.reference_ratio - 1.0).abs(),
        "-",
        "faer sparse Cholesky, same mesh",
    );
    k.metric("root_gauge_error", (r.gauge_ratio - 1.0).abs(), "-", "M(x) z / (E I) at the gauge depth");
    Ok(ctx.row(if shell { 3 } else { 2 }, r.elements, r.steps, wall)?.into())
}

/// fe_uniaxial_hardening: one element in uniaxial tension, unloading and reloading; its
/// stress against the curve's stress of the imposed strain.
pub fn uniaxial(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let m: ditch_fe::Material = params(ctx)?;
    m.validate()?;
    let curve = m.hardening().cloned().context("the uniaxial case needs a J2 material")?;
    let t0 = Instant::now();
    let r = harness::uniaxial_shell(m, &curve)?;
    let wall = t0.elapsed().as_secs_f64();
    let k = &mut ctx.checks;
    k.metric("stress_error", r.stress_error, "sigma/sigma_y", "the input curve at the imposed total strain");
    k.metric("unloading_error", r.unload_error, "sigma/sigma_y", "elastic slope E");
    k.metric("reloading_error", r.reload_error, "sigma/sigma_y", "elastic slope E");
    k.metric("curve_error", r.curve_error, "sigma/sigma_y", "sigma_y(eps_p) at the element's own eps_p");
    k.metric("lateral_stress", r.lateral_stress, "sigma/sigma_y", "s_yy, uniaxial by iteration");
    k.metric("max_plastic_strain", r.max_plastic_strain, "-", "at the end");
    Ok(ctx.row(3, 1, r.steps, wall)?.into())
}

/// fe_clamped_plate_first_yield: the load at which the clamped plate first yields.
///
/// Plate theory [A]: `|M| = k q a^2` at the middle of the edges (k from
/// `plate_edge_moment.csv`: Timoshenko & Woinowsky-Krieger 1959, Table 35, nu = 0.3),
/// `s_x = 6 M / h^2`, `s_y = nu s_x` (eps_y = 0 along a clamped edge), so the surface
/// yields at `q_y = sigma_y h^2 / (6 k a^2 sqrt(1 - nu + nu^2))`; the stress falls
/// linearly to the mid-plane, so a point at depth z (of h / 2) yields at q_y / z. The
/// explicit J2 run yields first at its outermost integration point: its load is held to
/// q_y / z there. The linear solve of the surface stresses is the second row.
pub fn first_yield(ctx: &mut Ctx) -> anyhow::Result<Output> {
    let c: FirstYieldCase = params(ctx)?;
    let k_edge = table_value(ctx, "plate_edge_moment.csv", "edge_moment_coeff")?;
    let nu_table = table_value(ctx, "plate_edge_moment.csv", "nu")?;
    if c.poisson != nu_table {
        bail!("the edge moment is tabulated for nu = {nu_table}, the case has {}", c.poisson);
    }
    let (a, h, nu) = (c.side, c.thickness, c.poisson);
    let q_y = c.yield_stress * h * h / (6.0 * k_edge * a * a * (1.0 - nu + nu * nu).sqrt());
    let t0 = Instant::now();
    let (q_lin, n_lin) = harness::first_yield_linear(&c)?;
    let e = harness::first_yield_explicit(&c, q_y)?;
    let wall = t0.elapsed().as_secs_f64();
    let src = "Timoshenko & Woinowsky-Krieger 1959, Table 35";
    let k = &mut ctx.checks;
    k.metric(
        "first_yield_load_error",
        (e.load / (q_y / e.depth) - 1.0).abs(),
        "-",
        &format!("{src}, at the outer point"),
    );
    k.metric("first_yield_load_error_linear", (q_lin / q_y - 1.0).abs(), "-", &format!("{src}, surface, faer"));
    k.metric("first_yield_load", e.load, "Pa", "explicit J2, first plastic point");
    k.metric("outer_point_depth", e.depth, "h/2", "Gauss point");
    k.metric("elements_linear", n_lin as f64, "-", "faer solve");
    Ok(ctx.row(3, e.elements, e.steps, wall)?.into())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::limits::{Checks, LimitsFile};
    use std::path::Path;

    fn ctx<'a>(
        root: &'a Path,
        name: &'a str,
        products: &'a std::collections::HashMap<String, Box<dyn std::any::Any>>,
    ) -> Ctx<'a> {
        let checks = Checks::new(name, LimitsFile::load(root, name).unwrap(), Mode::Quick);
        Ctx::new(root, Mode::Quick, name, checks, products)
    }

    #[test]
    fn every_fe_case_file_parses() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let p = Default::default();
        let _: PlateCase = params(&ctx(&root, "fe_clamped_plate", &p)).unwrap();
        let _: PlateCase = params(&ctx(&root, "fe_simply_supported_plate", &p)).unwrap();
        let _: VibrationCase = params(&ctx(&root, "fe_plate_frequency", &p)).unwrap();
        let _: CantileverCase = params(&ctx(&root, "fe_cantilever_beam", &p)).unwrap();
        let _: CantileverCase = params(&ctx(&root, "fe_cantilever_shell", &p)).unwrap();
        let _: FirstYieldCase = params(&ctx(&root, "fe_clamped_plate_first_yield", &p)).unwrap();
        let m: ditch_fe::Material = params(&ctx(&root, "fe_uniaxial_hardening", &p)).unwrap();
        m.validate().unwrap();
    }

    /// The uniaxial case file passes its limits (the failing input is the 1 %-off curve
    /// of the harness's `one_element_uniaxial_tension_follows_hardening_curve`).
    #[test]
    fn the_uniaxial_case_passes_its_limits() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let p = Default::default();
        let row = uniaxial(&mut ctx(&root, "fe_uniaxial_hardening", &p)).unwrap().row;
        assert!(row.pass, "{:?}", row.metrics);
    }
}
