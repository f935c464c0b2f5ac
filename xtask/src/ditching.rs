//! The 2D flat-plate ditching cases (issue 6): a rigid plate strip at pitch theta,
//! U = 40 m/s, V = 1.5 m/s, in a translating periodic SPH domain with a damping zone.

use std::f64::consts::PI;

use ditch_io::case::Case;
use ditch_io::run::RunOutcome;

use crate::Mode;
use crate::cases::{col, go, mean_over, row};
use crate::report::{CaseRow, Metric};

/// Cases in the order they run.
pub const NAMES: &[&str] = &["ditching_2d_6deg", "ditching_2d_10deg"];

/// All ditching cases, for the case list.
pub const ALL: &[&str] = &["ditching_2d_6deg", "ditching_2d_10deg", "ditching_2d_elastic"];

/// Pitch [rad] of a case, from its name.
fn pitch(name: &str) -> f64 {
    if name.contains("10deg") { 10f64.to_radians() } else { 6f64.to_radians() }
}

/// The plate's velocity (U, V down) [m/s].
fn velocity(case: &Case) -> Result<(f64, f64), String> {
    let v = case.bodies.first().and_then(|b| b.velocity.clone()).ok_or("the plate needs a velocity")?;
    Ok((v[0], -v[1]))
}

/// Three history columns.
type Columns = (Vec<f64>, Vec<f64>, Vec<f64>);

/// Time, the normal force per unit width on the plate, and its wetted length.
fn histories(o: &RunOutcome, theta: f64) -> Result<Columns, String> {
    Ok((col(o, "t")?, normal_force(o, "plate", theta)?, col(o, "plate_wetted")?))
}

/// `F_z cos(theta) - F_x sin(theta)` of body or part `name` [N/m].
fn normal_force(o: &RunOutcome, name: &str, theta: f64) -> Result<Vec<f64>, String> {
    let (fx, fz) = (col(o, &format!("{name}_Fx"))?, col(o, &format!("{name}_Fz"))?);
    Ok(fx.iter().zip(&fz).map(|(x, z)| z * theta.cos() - x * theta.sin()).collect())
}

/// Time integral of `f` over the run (trapezoids).
fn impulse(t: &[f64], f: &[f64]) -> f64 {
    (1..t.len()).map(|k| 0.5 * (f[k] + f[k - 1]) * (t[k] - t[k - 1])).sum()
}

/// Running mean of `y` over `w` seconds (centred): a load cell's low-pass.
fn smooth(t: &[f64], y: &[f64], w: f64) -> Vec<f64> {
    t.iter().map(|&tk| mean_over(t, y, tk - 0.5 * w, tk + 0.5 * w)).collect()
}

/// RMS of a - b over rows with t in [t0, t1], relative to the RMS of b there.
fn rms_rel(t: &[f64], a: &[f64], b: &[f64], t0: f64, t1: f64) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..t.len() {
        if t[k] >= t0 && t[k] <= t1 {
            num += (a[k] - b[k]).powi(2);
            den += b[k] * b[k];
        }
    }
    (num / den.max(1e-300)).sqrt()
}

/// Linear interpolation of (x, y) at x0.
fn at(x: &[f64], y: &[f64], x0: f64) -> f64 {
    let k = x.partition_point(|&v| v < x0).clamp(1, x.len() - 1);
    let s = ((x0 - x[k - 1]) / (x[k] - x[k - 1])).clamp(0.0, 1.0);
    y[k - 1] + s * (y[k] - y[k - 1])
}

/// The same scene in a fixed domain long enough for the whole run: no periodic axis, no
/// damping zone, the water extended ahead by the distance the plate travels.
fn fixed_domain(case: &Case, u: f64) -> Case {
    let mut c = case.clone();
    let d = c.domain.take().expect("a ditching case has a domain");
    let lo = d.periodic[0].lo;
    let travel = u * c.t_end;
    c.blocks[0].min[0] = lo;
    c.blocks[0].max[0] = d.periodic[0].hi + travel;
    c
}

/// Water entering at the front face as the plate's flow receives it: particles in the
/// innermost 0.1 m of the damping zone (where its strength is below 0.16 and the water has
/// crossed three quarters of it), deeper than a quarter of the depth (spray thrown ahead
/// of the plate falls back in the zone; its splash stays near the surface), at the end:
/// max |v| / U and the largest pressure deviation from hydrostatics over rho g H.
/// `case` is the periodic case (its zone places the region); `o` may be the fixed-domain
/// run, measured at the same place relative to the plate.
fn inflow(o: &RunOutcome, case: &Case, u: f64) -> Result<(f64, f64), String> {
    let s = o.snapshots.last().ok_or("no snapshot")?;
    let d = case.domain.as_ref().ok_or("no domain")?;
    let zone = d.zones.first().ok_or("no damping zone")?;
    let shift = u * s.t;
    let x0 = zone.start + shift;
    let x1 = x0 + 0.1 * (zone.end - zone.start).signum();
    let (x0, x1) = (x0.min(x1), x0.max(x1));
    let (rho, g) = (case.water.rho0, case.gravity);
    let depth = case.blocks[0].max[1] - case.blocks[0].min[1];
    let (mut vmax, mut pmax) = (0.0f64, 0.0f64);
    for k in 0..s.pos.len() {
        let [x, _, z] = s.pos[k];
        if x >= x0 && x < x1 && z < -0.25 * depth {
            let v = s.vel[k];
            vmax = vmax.max((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
            pmax = pmax.max((s.p[k] - rho * g * (-z)).abs());
        }
    }
    Ok((vmax / u, pmax / (rho * g * depth)))
}

/// Run a ditching case and measure it.
pub fn run(name: &str, case: Case, mode: Mode) -> Result<CaseRow, String> {
    let theta = pitch(name);
    let (u, v) = velocity(&case)?;
    let t_end = case.t_end;
    // (a), (d) and the reference row: the case as it is
    let o = go(&case, None, vec![t_end])?;
    let (t, fn_, wet) = histories(&o, theta)?;
    let window = 1e-3;
    let fs = smooth(&t, &fn_, window);
    let (v_in, p_in) = inflow(&o, &case, u)?;
    // (d) quasi-steady stage: the last quarter of the run, wetted length averaged there
    let (q0, q1) = (0.75 * t_end, t_end);
    let f_q = mean_over(&t, &fn_, q0, q1);
    let l_q = mean_over(&t, &wet, q0, q1);
    let tau = theta + (v / u).atan();
    let planing = 0.5 * case.water.rho0 * u * u * l_q * PI * tau;
    let quasi_steady = |t: &[f64], f: &[f64], w: &[f64]| {
        let tau = theta + (v / u).atan();
        let planing = 0.5 * case.water.rho0 * u * u * mean_over(t, w, q0, q1) * PI * tau;
        mean_over(t, f, q0, q1) / planing - 1.0
    };
    let mut metrics = vec![
        Metric::at_most("inflow_max_velocity", v_in, 0.01, "U", "undisturbed water"),
        Metric::at_most("inflow_pressure_error", p_in, 0.02, "rho g H", "hydrostatics"),
        Metric::at_most("quasi_steady_force_error", (f_q / planing - 1.0).abs(), 0.3, "-", "linear planing, sanity"),
        Metric::report("quasi_steady_force", f_q, "N/m", "last quarter of the run"),
        Metric::report("wetted_length", l_q, "m", "last quarter of the run"),
        Metric::report("peak_normal_force", fs.iter().cloned().fold(0.0, f64::max), "N/m", "1 ms running mean"),
    ];
    // (b) the same run in a fixed domain holding the whole run
    let fixed = go(&fixed_domain(&case, u), None, vec![t_end])?;
    let (v_fixed, p_fixed) = inflow(&fixed, &case, u)?;
    metrics.push(Metric::report("inflow_max_velocity_fixed_domain", v_fixed, "U", "same place, long fixed domain"));
    metrics.push(Metric::report(
        "inflow_pressure_error_fixed_domain",
        p_fixed,
        "rho g H",
        "same place, long fixed domain",
    ));
    let (tf, ff, _) = histories(&fixed, theta)?;
    let ffs = smooth(&tf, &ff, window);
    let on_t: Vec<f64> = t.iter().map(|&tk| at(&tf, &ffs, tk)).collect();
    let impact_start = 0.1 * t_end;
    metrics.push(Metric::at_most(
        "fixed_domain_force_rms_difference",
        rms_rel(&t, &fs, &on_t, impact_start, t_end),
        0.03,
        "-",
        "long fixed domain, 1 ms running mean",
    ));
    metrics.push(Metric::at_least(
        "fixed_domain_particle_ratio",
        fixed.particles as f64 / o.particles as f64,
        5.0,
        "-",
        "particles saved by the translating domain",
    ));
    metrics.push(Metric::report("fixed_domain_wall_time", fixed.wall_s, "s", "long fixed domain"));
    metrics.push(Metric::report(
        "fixed_domain_impulse_difference",
        (impulse(&t, &fn_) / impulse(&tf, &ff) - 1.0).abs(),
        "-",
        "normal-force impulse over the run",
    ));
    // (c) resolution: coarser (and in --full, finer) runs; the impulse over the run
    let factors: &[f64] = if mode == Mode::Quick { &[2.0] } else { &[2.0, 0.5] };
    // (dx, wall, impulse, quasi-steady force error against planing)
    let mut by_dx = vec![(case.dx, o.wall_s, impulse(&t, &fn_), quasi_steady(&t, &fn_, &wet))];
    for &f in factors {
        let mut c = case.clone();
        c.dx *= f;
        let r = go(&c, None, vec![])?;
        let (tr, fr, wr) = histories(&r, theta)?;
        by_dx.push((c.dx, r.wall_s, impulse(&tr, &fr), quasi_steady(&tr, &fr, &wr)));
    }
    by_dx.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (dx, wall, i, _) in &by_dx {
        let mm = dx * 1e3;
        metrics.push(Metric::report(&format!("impulse_dx{mm:.0}mm"), *i, "N s/m", "normal force over the run"));
        metrics.push(Metric::report(&format!("wall_time_dx{mm:.0}mm"), *wall, "s", "2 threads"));
    }
    let n = by_dx.len();
    let change = (by_dx[n - 1].2 - by_dx[n - 2].2).abs() / by_dx[n - 1].2;
    metrics.push(Metric::report("impulse_change_last_refinement", change, "-", "x2 refinement"));
    if n == 3 {
        let (d1, d2) = ((by_dx[1].2 - by_dx[0].2).abs(), (by_dx[2].2 - by_dx[1].2).abs());
        metrics.push(Metric::at_most("impulse_convergence_ratio", d2 / d1, 1.0, "-", "successive changes"));
        metrics.push(Metric::report("impulse_observed_order", (d1 / d2).log2(), "-", "Richardson"));
        let finest = by_dx[n - 1].2;
        let mut speed = SPEED_ERROR.lock().unwrap();
        speed.push((
            format!("{name}: impulse against the finest"),
            by_dx[..n - 1].iter().map(|b| b.1).collect(),
            by_dx[..n - 1].iter().map(|b| (b.2 / finest - 1.0).abs()).collect(),
        ));
        speed.push((
            format!("{name}: quasi-steady force against planing"),
            by_dx.iter().map(|b| b.1).collect(),
            by_dx.iter().map(|b| b.3.abs()).collect(),
        ));
    }
    Ok(row(name, &case, &o, metrics))
}

/// One series of a resolution study: name, wall times [s] and relative errors.
type Series = (String, Vec<f64>, Vec<f64>);

/// Speed against error of the ditching cases' resolution studies (--full).
pub static SPEED_ERROR: std::sync::Mutex<Vec<Series>> = std::sync::Mutex::new(Vec::new());

/// Plot [`SPEED_ERROR`] to `path` (nothing when it is empty).
pub fn plot_speed_vs_error(path: &std::path::Path) -> Result<(), String> {
    let data = SPEED_ERROR.lock().unwrap();
    if data.is_empty() {
        return Ok(());
    }
    std::fs::create_dir_all(path.parent().unwrap_or(std::path::Path::new("."))).map_err(|e| e.to_string())?;
    let series: Vec<ditch_io::plot::Series> =
        data.iter().map(|(l, x, y)| ditch_io::plot::Series::new(l, x, y)).collect();
    ditch_io::plot::plot_series(
        path,
        "2D ditching: error against wall time",
        "wall time [s]",
        "relative error [-]",
        &series,
        None,
    )
    .map(|_| ())
    .map_err(|e| e.to_string())
}

/// The strip's energy balance error in the frame of the supports (they do no work there):
/// |W' - dE'| / |W'| with W' = W - V.I and dK' = dK - V.dP.
fn energy_balance_error(o: &RunOutcome, u: f64, v: f64) -> Result<f64, String> {
    let last = |c: &str| col(o, &format!("strip_{c}")).map(|v| (v[0], *v.last().unwrap()));
    let w = last("contact_work")?.1 - u * last("impulse_x")?.1 + v * last("impulse_z")?.1;
    let (k0, k1) = last("kinetic")?;
    let ((px0, px1), (pz0, pz1)) = (last("momentum_x")?, last("momentum_z")?);
    let dk = k1 - k0 - u * (px1 - px0) + v * (pz1 - pz0);
    let de = dk + last("internal")?.1 + last("hourglass")?.1;
    Ok((w - de).abs() / w.abs())
}

/// The elastic-plastic ditching case: the strip at 3 mm and 0.8 mm against the rigid plate
/// at the same resolution and run length.
pub fn run_elastic(name: &str, case: Case, mode: Mode, rigid: Case) -> Result<CaseRow, String> {
    let theta = 6f64.to_radians();
    let mut case = case;
    let mut rigid = rigid;
    if mode == Mode::Quick {
        // coarser and shorter: particles and elements together, to 3/4 of full wetting
        for c in [&mut case, &mut rigid] {
            c.dx *= 2.0;
            c.t_end *= 0.5;
        }
        for s in &mut case.structures {
            if let ditch_io::structure::ModelSpec::Strip { elements, .. } = &mut s.model {
                *elements /= 2;
            }
        }
    }
    let (u, v) = velocity(&rigid)?;
    let r = go(&rigid, None, vec![])?;
    let (tr, fr, _) = histories(&r, theta)?;
    let window = 1e-3;
    let peak = |t: &[f64], f: &[f64]| smooth(t, f, window).into_iter().fold(0.0, f64::max);
    let (i_rigid, p_rigid) = (impulse(&tr, &fr), peak(&tr, &fr));
    let mut metrics = vec![
        Metric::report("rigid_peak_normal_force", p_rigid, "N/m", "1 ms running mean"),
        Metric::report("rigid_impulse", i_rigid, "N s/m", "normal force over the run"),
    ];
    // The rigid plate at (about) the step a strip that sets the step imposes on the water:
    // how much of a subcycled strip's difference is the fluid's own step dependence.
    let mut at_fine_step: Option<(u64, f64)> = None;
    let mut rigid_at_fine_step = |steps: u64| -> Result<f64, String> {
        if let Some((_, i)) = at_fine_step.filter(|&(s, _)| s == steps) {
            return Ok(i);
        }
        let mut c = rigid.clone();
        let k = r.steps as f64 / steps as f64;
        c.fluid.cfl *= k;
        c.fluid.cfl_force *= k;
        let o = go(&c, None, vec![])?;
        let (t, f, _) = histories(&o, theta)?;
        let i = impulse(&t, &f);
        at_fine_step = Some((steps, i));
        Ok(i)
    };
    let n = (-theta.sin(), theta.cos());
    let mut main = None;
    for (label, t) in [("3mm", 0.003), ("0.8mm", 0.0008)] {
        let mut c = case.clone();
        if let ditch_io::structure::ModelSpec::Strip { thickness, .. } = &mut c.structures[0].model {
            *thickness = t;
        }
        let o = ditch_io::run::run_case(&c, Default::default())?;
        let done = o.error.is_none();
        metrics.push(Metric::at_least(
            &format!("completed_{label}"),
            done as u8 as f64,
            1.0,
            "-",
            "no blow-up, no inverted element",
        ));
        if let Some(e) = &o.error {
            eprintln!("{name} {label}: {e}");
            continue;
        }
        let tt = col(&o, "t")?;
        let f = normal_force(&o, "strip", theta)?;
        metrics.push(Metric::report(
            &format!("peak_ratio_{label}"),
            peak(&tt, &f) / p_rigid,
            "-",
            "to the rigid plate",
        ));
        metrics.push(Metric::report(
            &format!("impulse_ratio_{label}"),
            impulse(&tt, &f) / i_rigid,
            "-",
            "to the rigid plate",
        ));
        metrics.push(Metric::at_most(
            &format!("energy_balance_error_{label}"),
            energy_balance_error(&o, u, v)?,
            0.02,
            "-",
            "contact work in the supports' frame",
        ));
        // The same strip subcycled: its own stable steps within the fluid's.
        c.structures[0].subcycle = true;
        let os = ditch_io::run::run_case(&c, Default::default())?;
        if let Some(e) = &os.error {
            return Err(format!("{name} {label} subcycled: {e}"));
        }
        let (ts, fs) = (col(&os, "t")?, normal_force(&os, "strip", theta)?);
        let diff = impulse(&ts, &fs) / impulse(&tt, &f) - 1.0;
        let fluid_step = i_rigid / rigid_at_fine_step(o.steps)? - 1.0;
        metrics.extend([
            Metric::report(
                &format!("subcycled_impulse_difference_{label}"),
                diff,
                "-",
                "the strip setting the fluid's step",
            ),
            Metric::report(
                &format!("fluid_step_effect_{label}"),
                fluid_step,
                "-",
                "rigid plate, its step against the strip's",
            ),
            Metric::at_most(
                &format!("subcycling_impulse_error_{label}"),
                (diff - fluid_step).abs(),
                0.03,
                "-",
                "difference less the fluid's step effect",
            ),
            Metric::report(
                &format!("subcycled_peak_difference_{label}"),
                peak(&ts, &fs) / peak(&tt, &f) - 1.0,
                "-",
                "the strip setting the fluid's step",
            ),
            Metric::at_most(
                &format!("subcycled_energy_balance_error_{label}"),
                energy_balance_error(&os, u, v)?,
                0.02,
                "-",
                "contact work in the supports' frame",
            ),
            Metric::report(&format!("subcycled_speedup_{label}"), o.wall_s / os.wall_s, "x", "time loop"),
            Metric::report(&format!("subcycled_steps_{label}"), os.steps as f64, "-", &format!("against {}", o.steps)),
        ]);
        metrics.push(Metric::report(
            &format!("plastic_dissipation_{label}"),
            *col(&o, "strip_plastic")?.last().unwrap(),
            "J/m",
            "J2, Al 2024-T3",
        ));
        for p in ["rear", "centre", "front"] {
            let (ux, uz) = (col(&o, &format!("{p}_ux"))?, col(&o, &format!("{p}_uz"))?);
            // deflection along the plate normal, relative to the moving supports
            let d = (0..tt.len())
                .map(|k| ((ux[k] - u * tt[k]) * n.0 + (uz[k] + v * tt[k]) * n.1).abs())
                .fold(0.0, f64::max);
            metrics.push(Metric::report(&format!("peak_deflection_{p}_{label}"), d * 1e3, "mm", "normal to the plate"));
            let e = col(&o, &format!("{p}_strain_outer"))?
                .into_iter()
                .chain(col(&o, &format!("{p}_strain_inner"))?)
                .fold(0.0, |a: f64, b| a.max(b.abs()));
            metrics.push(Metric::report(&format!("peak_strain_{p}_{label}"), e, "-", "outer and inner fibres"));
        }
        if main.is_none() {
            main = Some(o);
        }
    }
    let o = main.ok_or("no elastic run completed")?;
    Ok(row(name, &case, &o, metrics))
}
