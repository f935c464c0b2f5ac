//! The SPH-FE coupling cases (issue 5): particles on deformable FE parts through
//! penalty contact.

use ditch_io::case::{Case, Shape};
use ditch_io::run::RunOutcome;
use ditch_io::structure::ModelSpec;

use crate::Mode;
use crate::cases::{col, go, row};
use crate::report::{CaseRow, Metric};

/// Cases in the order they run.
pub const NAMES: &[&str] = &["floating_box_2d", "elastic_plate_slam_2d", "strip_drop_2d"];

/// Run case `name` (one of [`NAMES`]) and measure it.
pub fn run(name: &str, case: Case, mode: Mode) -> Result<CaseRow, String> {
    match name {
        "elastic_plate_slam_2d" => elastic_plate_slam(name, case, mode),
        "strip_drop_2d" => strip_drop(name, case, mode),
        "floating_box_2d" | "floating_box_3d" => floating_box(name, case, mode),
        _ => Err(format!("no analysis for {name}")),
    }
}

/// Energy and momentum bookkeeping of part `p` over a run.
struct Balance {
    /// |W_contact - (dK + internal + hourglass)| / |W_contact| at the end.
    energy_error: f64,
    /// |I_part + I_fluid| / |I_part| at the end (the exchanged momentum).
    momentum_error: f64,
    /// Energy the penalty layer holds or dissipated at the end, over |W_contact|.
    interface_share: f64,
    /// Largest plastic dissipation [J/m].
    plastic: f64,
}

fn balance(o: &RunOutcome, p: &str) -> Result<Balance, String> {
    let last = |c: &str| col(o, &format!("{p}_{c}")).map(|v| *v.last().unwrap_or(&f64::NAN));
    let first = |c: &str| col(o, &format!("{p}_{c}")).map(|v| v[0]);
    let w = last("contact_work")?;
    let de = last("kinetic")? - first("kinetic")? + last("internal")? + last("hourglass")?;
    let (iz, fz) = (last("impulse_z")?, last("fluid_impulse_z")?);
    let (ix, fx) = (last("impulse_x")?, last("fluid_impulse_x")?);
    let momentum_error = ((iz + fz).powi(2) + (ix + fx).powi(2)).sqrt() / (iz * iz + ix * ix).sqrt();
    Ok(Balance {
        energy_error: (w - de).abs() / w.abs(),
        momentum_error,
        interface_share: -(w + last("fluid_work")?) / w.abs(),
        plastic: last("plastic")?,
    })
}

/// Peak over the run of the deflection `mid_uz - edge_uz` (centre against supports) [m].
fn peak_deflection(o: &RunOutcome) -> Result<f64, String> {
    let (m, e) = (col(o, "mid_uz")?, col(o, "edge_uz")?);
    Ok(m.iter().zip(&e).map(|(m, e)| (e - m).abs()).fold(0.0, f64::max))
}

/// Elements per segment of the first strip.
fn strip_elements(case: &Case) -> Result<usize, String> {
    match case.structures.first().map(|s| &s.model) {
        Some(ModelSpec::Strip { elements, .. }) => Ok(*elements),
        _ => Err("the case needs a Strip structure".into()),
    }
}

/// The case at particle spacing `dx` with `elements` per strip segment. The strip needs
/// no move: its lower surface stays one contact thickness (dx / 2) above the top
/// particle centres, which are dx / 2 below the water level.
fn refined(case: &Case, dx: f64, elements: usize) -> Case {
    let mut c = case.clone();
    c.dx = dx;
    for s in &mut c.structures {
        if let ModelSpec::Strip { elements: e, .. } = &mut s.model {
            *e = elements;
        }
    }
    c
}

fn elastic_plate_slam(name: &str, case: Case, mode: Mode) -> Result<CaseRow, String> {
    let elements = strip_elements(&case)?;
    // coarse to fine: particles and elements refined together
    let levels: &[f64] = if mode == Mode::Quick { &[2.0, 1.0] } else { &[2.0, 1.0, 0.5] };
    let (mut defl, mut outcomes) = (Vec::new(), Vec::new());
    for &f in levels {
        let c = refined(&case, case.dx * f, (elements as f64 / f).round() as usize);
        let o = go(&c, None, vec![])?;
        defl.push(peak_deflection(&o)?);
        outcomes.push(o);
    }
    let o = &outcomes[1]; // the case's own resolution
    let b = balance(o, "strip")?;
    let r = "contact work = FE energy change";
    let mut metrics = vec![
        Metric::at_most("energy_balance_error", b.energy_error, 0.02, "-", r),
        Metric::at_most("momentum_exchange_error", b.momentum_error, 1e-9, "-", "action = reaction"),
        Metric::report("interface_energy_share", b.interface_share, "-", "penalty layer, of contact work"),
        Metric::report("plastic_dissipation", b.plastic, "J/m", "J2, Al 2024-T3"),
    ];
    for (f, d) in levels.iter().zip(&defl) {
        metrics.push(Metric::report(
            &format!("peak_deflection_dx{:.0}mm", case.dx * f * 1e3),
            d * 1e3,
            "mm",
            "mid - edge",
        ));
    }
    let change = (defl[1] - defl[0]).abs() / defl[1];
    metrics.push(Metric::report("deflection_change_coarse_to_case", change, "-", "refinement x2"));
    if defl.len() == 3 {
        let (d1, d2) = ((defl[1] - defl[0]).abs(), (defl[2] - defl[1]).abs());
        metrics.push(Metric::at_most("deflection_convergence_ratio", d2 / d1, 1.0, "-", "successive changes"));
        metrics.push(Metric::report("deflection_observed_order", (d1 / d2).log2(), "-", "Richardson"));
    }
    metrics.push(Metric::report("wall_time_all_levels", outcomes.iter().map(|o| o.wall_s).sum(), "s", "2 threads"));
    Ok(row(name, &case, o, metrics))
}

fn strip_drop(name: &str, case: Case, mode: Mode) -> Result<CaseRow, String> {
    let t_end = if mode == Mode::Quick { 0.5 * case.t_end } else { case.t_end };
    let o = go(&case, Some(t_end), vec![])?;
    let b = balance(&o, "strip")?;
    let t = col(&o, "t")?;
    Ok(row(
        name,
        &case,
        &o,
        vec![
            Metric::at_least("simulated_time", *t.last().unwrap(), t_end * (1.0 - 1e-9), "s", "runs to the end"),
            Metric::at_most("energy_balance_error", b.energy_error, 0.02, "-", "contact work = FE energy change"),
            Metric::report("peak_deflection", peak_deflection(&o)? * 1e3, "mm", "mid - edge"),
            Metric::report("plastic_dissipation", b.plastic, "J/m", "J2, Al 2024-T3"),
        ],
    ))
}

/// Water depth from a snapshot: the volume of the particles at |x - xc| in `[r0, r1)`
/// over the plan area of that region (`area`), robust to a disordered surface layer.
fn depth_over(s: &ditch_io::run::Snapshot, xc: f64, r0: f64, r1: f64, area: f64) -> f64 {
    let inside = |p: &[f64; 3]| (r0..r1).contains(&(p[0] - xc).abs());
    s.pos.iter().zip(&s.volume).filter(|(p, _)| inside(p)).map(|(_, v)| v).sum::<f64>() / area
}

fn floating_box(name: &str, case: Case, mode: Mode) -> Result<CaseRow, String> {
    let t_end = if mode == Mode::Quick { 4.0 } else { case.t_end };
    let Some(st) = case.structures.first() else { return Err("no structure".into()) };
    let ModelSpec::Rigid { shape: Shape::Box { min, max }, mass, .. } = &st.model else {
        return Err("floating_box needs a Rigid Box".into());
    };
    let (w, depth) = (max[0] - min[0], if case.dim == 3 { max[1] - min[1] } else { 1.0 });
    let (xc, bottom0) = (0.5 * (min[0] + max[0]), min[case.dim - 1]);
    let o = go(&case, Some(t_end), vec![t_end])?;
    let t = col(&o, "t")?;
    let t0 = t_end - 1.0;
    let bottom = bottom0 + crate::cases::mean_over(&t, &col(&o, "bottom_uz")?, t0, t_end);
    let fz = crate::cases::mean_over(&t, &col(&o, "box_Fz")?, t0, t_end);
    let weight = mass * case.gravity;
    let s = &o.snapshots[0];
    let dx = case.dx;
    let tank = case.tank.as_ref().ok_or("floating_box needs a tank")?;
    let (half, across) =
        (0.5 * (tank.max[0] - tank.min[0]), if case.dim == 3 { tank.max[1] - tank.min[1] } else { 1.0 });
    let r0 = 0.5 * w + 5.0 * dx;
    let far = tank.min[case.dim - 1] + depth_over(s, xc, r0, half, 2.0 * (half - r0) * across);
    let r1 = 0.5 * w - 2.0 * dx;
    let under = tank.min[case.dim - 1] + depth_over(s, xc, 0.0, r1, 2.0 * r1 * depth);
    let draft = mass / (case.water.rho0 * w * depth);
    let r = "Archimedes, m / (rho w)";
    Ok(row(
        name,
        &case,
        &o,
        vec![
            Metric::at_most("draft_error", ((far - bottom) - draft).abs() / dx, 0.2, "dx", r),
            Metric::at_most("vertical_force_error", (fz / weight - 1.0).abs(), 0.01, "-", "weight m g"),
            Metric::report("draft", (far - bottom) * 1e3, "mm", r),
            Metric::report("gap_under_box", (bottom - under) / dx, "dx", "water top + dx/2 to box bottom"),
            Metric::report("far_field_level", far, "m", "particle volume over plan area"),
        ],
    ))
}
