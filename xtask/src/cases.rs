//! The validation cases: how each is run and measured.

use std::path::Path;
use std::sync::Mutex;
use std::time::Instant;

use ditch_io::case::Case;
use ditch_io::plot::Series;
use ditch_io::run::{RunOptions, RunOutcome, run_case};
use ditch_sph::{Correction, Regularization, Shepard};

use crate::Mode;
use crate::report::{CaseRow, Metric};

/// Cases in the order they run.
pub const NAMES: &[&str] = &[
    "hydrostatic_2d",
    "hydrostatic_3d",
    "hydrostatic_2d_graded",
    "dam_break_2d",
    "dam_break_lobovsky_2d",
    "plate_slam_2d",
    "wedge_entry_2d",
    "wedge_entry_2d_30deg",
    "wedge_entry_2d_graded",
    "wedge_entry_2d_fe",
];

/// Run case `name` and measure it.
pub fn run(name: &str, mode: Mode, root: &Path) -> Result<CaseRow, String> {
    let case = Case::load(&root.join("cases").join(format!("{name}.ron"))).map_err(|e| e.to_string())?;
    if crate::fsi_cases::NAMES.contains(&name) {
        return crate::fsi_cases::run(name, case, mode);
    }
    if crate::ditching::NAMES.contains(&name) {
        return crate::ditching::run(name, case, mode);
    }
    if name == "ditching_2d_elastic" {
        let rigid = Case::load(&root.join("cases/ditching_2d_6deg.ron")).map_err(|e| e.to_string())?;
        return crate::ditching::run_elastic(name, case, mode, rigid);
    }
    match name {
        "hydrostatic_2d" | "hydrostatic_3d" | "hydrostatic_2d_graded" => hydrostatic(name, case, mode),
        "dam_break_2d" => dam_break(name, case, mode, root),
        "dam_break_lobovsky_2d" => lobovsky(name, case, mode),
        "plate_slam_2d" => plate_slam(name, case, mode),
        "wedge_entry_2d" | "wedge_entry_2d_30deg" | "wedge_entry_2d_fe" => wedge(name, case, mode),
        "wedge_entry_2d_graded" => wedge_graded(name, case, mode, root),
        _ => Err(format!("no analysis for {name}")),
    }
}

pub(crate) fn go(case: &Case, t_end: Option<f64>, snapshots: Vec<f64>) -> Result<RunOutcome, String> {
    let o = run_case(case, RunOptions { t_end, snapshots, ..Default::default() })?;
    match &o.error {
        Some(e) => Err(format!("run stopped: {e}")),
        None => Ok(o),
    }
}

/// The report row of a case measured from one run.
pub(crate) fn row(name: &str, case: &Case, o: &RunOutcome, metrics: Vec<Metric>) -> CaseRow {
    CaseRow::new(name, case.dim, o.particles, o.steps as usize, o.wall_s, metrics)
}

pub(crate) fn col(o: &RunOutcome, name: &str) -> Result<Vec<f64>, String> {
    o.column(name).ok_or_else(|| format!("no history column {name}"))
}

/// Mean of `y` over rows with t in [t0, t1].
pub(crate) fn mean_over(t: &[f64], y: &[f64], t0: f64, t1: f64) -> f64 {
    let v: Vec<f64> = t.iter().zip(y).filter(|(t, _)| **t >= t0 && **t <= t1).map(|(_, y)| *y).collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// Linear interpolation of (x, y) at x0 (clamped at the ends).
pub(crate) fn interp(x: &[f64], y: &[f64], x0: f64) -> f64 {
    if x0 <= x[0] {
        return y[0];
    }
    for k in 1..x.len() {
        if x[k] >= x0 {
            let s = (x0 - x[k - 1]) / (x[k] - x[k - 1]);
            return y[k - 1] + s * (y[k] - y[k - 1]);
        }
    }
    *y.last().unwrap()
}

fn hydrostatic(name: &str, case: Case, mode: Mode) -> Result<CaseRow, String> {
    // the graded case must show no spurious flow after 5 s (issue 4)
    let graded = name.ends_with("graded");
    let t_end = match (mode, graded) {
        (Mode::Quick, false) => 3.0,
        (Mode::Quick, true) => 5.0,
        (Mode::Full, _) => case.t_end,
    };
    let o = go(&case, Some(t_end), vec![t_end])?;
    let t = col(&o, "t")?;
    let (rho0, g) = (case.water.rho0, case.gravity);
    let h = match (case.blocks.first(), case.fills.first()) {
        (Some(b), _) => b.max[case.dim - 1],
        (None, Some(f)) => f.surface.ok_or("a hydrostatic fill needs a surface")?,
        _ => return Err("no water".into()),
    };
    let t0 = 0.9 * t_end;
    let floor = mean_over(&t, &col(&o, "floor_p")?, t0, t_end);
    let (mut num, mut den) = (0.0, 0.0);
    for k in 1..10 {
        let z = 0.1 * k as f64;
        let p = mean_over(&t, &col(&o, &format!("z{z:.1}_p"))?, t0, t_end);
        let th = rho0 * g * (h - z);
        num += (p - th).powi(2);
        den += th * th;
    }
    let rho = col(&o, "rho_mean")?;
    let drift = (rho.last().unwrap() / rho[0] - 1.0).abs();
    let zmax = mean_over(&t, &col(&o, "z_max")?, t0, t_end) + 0.5 * case.dx;
    let vmax = o.snapshots[0].vel.iter().map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()).fold(0.0, f64::max);
    let reference = "hydrostatics p = rho g (H - z)";
    Ok(row(
        name,
        &case,
        &o,
        vec![
            Metric::at_most("floor_pressure_error", (floor / (rho0 * g * h) - 1.0).abs(), 0.02, "-", reference),
            Metric::at_most("profile_l2_error", (num / den).sqrt(), 0.03, "-", reference),
            Metric::at_most("mean_density_drift", drift, 0.005, "-", "mass conservation"),
            Metric::at_most("free_surface_offset", (zmax - h).abs() / case.dx, 0.5, "dx", "initial level H"),
            Metric::report("simulated_time", t_end, "s", "run length"),
            if graded {
                Metric::at_most("max_velocity", vmax / (g * h).sqrt(), 0.01, "sqrt(g H)", "at rest, issue 4")
            } else {
                Metric::report("max_velocity", vmax / (g * h).sqrt(), "sqrt(g H)", "at rest")
            },
        ],
    ))
}

/// The surge front of a dam-break run against Martin & Moyce: (raw RMS, RMS after the
/// best time shift, that shift, front-speed error, T, Z), in their variables.
#[allow(clippy::type_complexity)]
fn dam_front(
    case: &Case,
    o: &RunOutcome,
    te: &[f64],
    ze: &[f64],
) -> Result<(f64, f64, f64, f64, Vec<f64>, Vec<f64>), String> {
    let a = case.blocks[0].max[0];
    let scale = (2.0 * case.gravity / a).sqrt();
    let tt: Vec<f64> = col(o, "t")?.iter().map(|t| t * scale).collect();
    // The front is the foremost particle centre plus half a spacing.
    let z: Vec<f64> = col(o, "x_max")?.iter().map(|x| (x + 0.5 * case.dx) / a).collect();
    let rms = |shift: f64| {
        let s: f64 = te.iter().zip(ze).map(|(&t, &ze)| (interp(&tt, &z, t - shift) - ze).powi(2)).sum();
        (s / te.len() as f64).sqrt()
    };
    let raw = rms(0.0);
    let (mut best, mut dt_best) = (f64::INFINITY, 0.0);
    for k in 0..=400 {
        let s = k as f64 * 0.001;
        let r = rms(s);
        if r < best {
            (best, dt_best) = (r, s);
        }
    }
    // Front speed over the middle of the experiment: least-squares slopes over T in [1.4, 2.9].
    let slope = |xs: &[f64], ys: &[f64]| {
        let n = xs.len() as f64;
        let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
        let sxy: f64 = xs.iter().zip(ys).map(|(x, y)| (x - mx) * (y - my)).sum();
        let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
        sxy / sxx
    };
    let mid: Vec<(f64, f64)> =
        te.iter().zip(ze).filter(|(t, _)| **t >= 1.4 && **t <= 2.9).map(|(t, z)| (*t, *z)).collect();
    let (mt, mz): (Vec<f64>, Vec<f64>) = mid.iter().copied().unzip();
    let exp_speed = slope(&mt, &mz);
    let sph_z: Vec<f64> = mt.iter().map(|&t| interp(&tt, &z, t - dt_best)).collect();
    let speed_error = (slope(&mt, &sph_z) / exp_speed - 1.0).abs();
    Ok((raw, best, dt_best, speed_error, tt, z))
}

/// RMS of p minus its kernel-smoothed value over the particles of the last snapshot [Pa].
fn pressure_noise(o: &RunOutcome) -> f64 {
    let s = o.snapshots.last().expect("a snapshot was asked for");
    (s.p.iter().zip(&s.p_smooth).map(|(p, q)| (p - q).powi(2)).sum::<f64>() / s.p.len().max(1) as f64).sqrt()
}

fn dam_break(name: &str, mut case: Case, mode: Mode, root: &Path) -> Result<CaseRow, String> {
    if mode == Mode::Full {
        case.dx *= 0.5;
    }
    let refs = ditch_io::history::read_csv(&root.join("validation/dam_break_2d/martin_moyce_1952_n2_2.csv"))
        .map_err(|e| e.to_string())?;
    let (te, ze) = (refs.require("T").map_err(|e| e.to_string())?, refs.require("Z").map_err(|e| e.to_string())?);
    let o = go(&case, None, vec![case.t_end])?;
    let (raw, best, dt_best, speed_error, tt, z) = dam_front(&case, &o, te, ze)?;
    let r = "Martin & Moyce 1952, n^2=2";
    let shifted: Vec<f64> = tt.iter().map(|t| t + dt_best).collect();
    let plot = root.join("target/validation/dam_break_2d_front.png");
    std::fs::create_dir_all(plot.parent().unwrap()).map_err(|e| e.to_string())?;
    ditch_io::plot::plot_series(
        &plot,
        "Dam break n^2 = 2: surge front",
        "T = t (2g/a)^1/2 [-]",
        "Z = x/a [-]",
        &[Series::new("ditch", &tt, &z), Series::new("ditch, shifted by dT", &shifted, &z)],
        Some(&Series::new("Martin & Moyce 1952", te, ze)),
    )
    .map_err(|e| e.to_string())?;
    // the same run with colour-gradient shifting during the run (issue 4)
    let mut cgs = case.clone();
    cgs.fluid.regularization = Regularization::Cgs { alpha: 0.3, every: 5, surface: 0.8 };
    let oc = go(&cgs, None, vec![case.t_end])?;
    let (raw_c, best_c, _, speed_c, _, _) = dam_front(&cgs, &oc, te, ze)?;
    let shifted_limit = if mode == Mode::Quick { 0.06 } else { 0.04 };
    Ok(row(
        name,
        &case,
        &o,
        vec![
            Metric::at_most("front_rms_error_raw", raw, 0.30, "x/a", r),
            Metric::at_most("front_rms_error_shifted", best, shifted_limit, "x/a", r),
            Metric::report("best_time_shift", dt_best, "T", "gate-opening delay, searched in [0, 0.4]"),
            Metric::at_most("front_speed_error", speed_error, 0.10, "-", r),
            Metric::at_least("mipps", o.mipps(), 2.0, "MIPPS", "issue 2 floor, 2 threads"),
            Metric::report("pressure_noise", pressure_noise(&o), "Pa", "RMS of p - Shepard(p) at the end"),
            Metric::report("front_rms_error_raw_cgs", raw_c, "x/a", "CGS alpha 0.3 every 5 steps"),
            Metric::report("front_rms_error_shifted_cgs", best_c, "x/a", "CGS alpha 0.3 every 5 steps"),
            Metric::report("front_speed_error_cgs", speed_c, "-", "CGS alpha 0.3 every 5 steps"),
            Metric::report("pressure_noise_cgs", pressure_noise(&oc), "Pa", "RMS of p - Shepard(p) at the end"),
        ],
    ))
}

/// Peak of the running mean of `y` over `window` seconds, for t <= t_max.
fn windowed_peak(t: &[f64], y: &[f64], window: f64, t_max: f64) -> f64 {
    let mut best = f64::NEG_INFINITY;
    for k in 0..t.len() {
        if t[k] > t_max {
            break;
        }
        let m = mean_over(t, y, t[k] - 0.5 * window, t[k] + 0.5 * window);
        best = best.max(m);
    }
    best
}

fn plate_slam(name: &str, mut case: Case, mode: Mode) -> Result<CaseRow, String> {
    let t_snap = if mode == Mode::Quick { 0.01 } else { 0.03 };
    if mode == Mode::Full {
        case.dx *= 0.5;
    }
    let (rho0, c0) = (case.water.rho0, case.water.c0);
    let v = 5.0;
    let (width, plate_z) = (0.2, 0.4);
    let p_ac = rho0 * c0 * v;
    let mut metrics = Vec::new();
    let (mut particles, mut steps, mut wall) = (0, 0, 0.0);
    let mut noise = Vec::new();
    for (label, corr, shepard) in [
        ("none", Correction::None, Shepard::Off),
        ("shepard_every20", Correction::None, Shepard::Steps(20)),
        ("rusanov", Correction::Rusanov { xi: 0.5 }, Shepard::Off),
    ] {
        case.fluid.correction = corr;
        case.fluid.shepard = shepard;
        let o = go(&case, Some(t_snap), vec![t_snap])?;
        (particles, steps, wall) = (o.particles, steps + o.steps as usize, wall + o.wall_s);
        let t = col(&o, "t")?;
        let pc = col(&o, "centre_p")?;
        // The acoustic stage lasts until relief from the plate edges reaches the centre.
        let t_ac = 0.5 * width / c0;
        let window = 5.0 * case.dx / c0;
        let peak = windowed_peak(&t, &pc, window, t_ac);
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
        let reference = "acoustic limit rho c0 V";
        if label == "rusanov" {
            metrics.push(Metric::at_most("first_peak_error_rusanov", (peak / p_ac - 1.0).abs(), 0.15, "-", reference));
        } else {
            metrics.push(Metric::report(
                &format!("first_peak_error_{label}"),
                (peak / p_ac - 1.0).abs(),
                "-",
                reference,
            ));
        }
        metrics.push(Metric::report(&format!("raw_peak_over_rho_c0_V_{label}"), raw / p_ac, "-", reference));
        metrics.push(Metric::report(
            &format!("pressure_noise_{label}"),
            rms,
            "Pa",
            "RMS of p minus kernel-smoothed p under the plate",
        ));
    }
    metrics.push(Metric::at_least(
        "noise_reduction_rusanov",
        noise[0] / noise[2],
        3.0,
        "x",
        "issue 2: Rusanov cuts noise 3x",
    ));
    metrics.push(Metric::report("noise_reduction_shepard", noise[0] / noise[1], "x", "against no correction"));
    Ok(CaseRow::new(name, 2, particles, steps, wall, metrics))
}

/// What a wedge run measured, for the graded case to compare with.
#[derive(Clone, Copy, Debug)]
struct WedgeRun {
    mode: Mode,
    /// Force coefficient Cf = 2 F / (rho V^3 t) over the self-similar stage.
    cf: f64,
    /// Largest face pressure coefficient, averaged likewise.
    cp: f64,
    /// Spray-root height over V t, from the gauge of the largest pressure.
    zr: f64,
    particles: usize,
    steps: usize,
    /// Time loop [s].
    wall_s: f64,
    /// Scene build (and fill) plus time loop [s].
    wall_total_s: f64,
    mipps: f64,
}

/// The uniform 30 deg run of this process, kept for wedge_entry_2d_graded.
static UNIFORM_30DEG: Mutex<Option<WedgeRun>> = Mutex::new(None);

/// Run a wedge case and measure Cf, Cp_max and the spray-root height; returns the deadrise too.
fn wedge_run(case: &Case, mode: Mode) -> Result<(RunOutcome, WedgeRun, f64), String> {
    let shape = match (case.bodies.first(), case.structures.first().map(|s| &s.model)) {
        (Some(b), _) => &b.shape,
        (None, Some(ditch_io::structure::ModelSpec::Rigid { shape, .. })) => shape,
        _ => return Err("the wedge case needs a wedge body or rigid structure".into()),
    };
    let beta = match shape {
        ditch_io::case::Shape::Wedge { deadrise_deg, .. } => *deadrise_deg,
        _ => return Err("the wedge case needs a Wedge body".into()),
    };
    let start = Instant::now();
    let o = go(case, None, vec![])?;
    let wall_total_s = start.elapsed().as_secs_f64();
    let (rho, v) = (case.water.rho0, 5.0f64);
    let t = col(&o, "t")?;
    let fz = col(&o, "wedge_Fz")?;
    let t_end = case.t_end;
    // Self-similar stage: after the first particle rows are wetted, before the far field matters.
    let (t0, t1) = (0.4 * t_end, t_end);
    let mut cf = Vec::new();
    let mut cp = Vec::new();
    let mut zr = Vec::new();
    let gauges: Vec<String> =
        o.columns.iter().filter(|(n, _)| n.starts_with('s') && n.ends_with("_p")).map(|(n, _)| n.clone()).collect();
    let gp: Vec<Vec<f64>> = gauges.iter().map(|g| o.column(g).unwrap()).collect();
    let tb = beta.to_radians().tan();
    for k in 0..t.len() {
        if t[k] < t0 || t[k] > t1 {
            continue;
        }
        cf.push(2.0 * fz[k] / (rho * v.powi(3) * t[k]));
        let (mut pmax, mut kmax) = (f64::NEG_INFINITY, 0);
        for (g, p) in gp.iter().enumerate() {
            if p[k] > pmax {
                (pmax, kmax) = (p[k], g);
            }
        }
        cp.push(2.0 * pmax / (rho * v * v));
        // gauge g sits at x = 0.005 (g + 1) on the face; its height above the undisturbed level
        let x = 0.005 * (kmax + 1) as f64;
        zr.push((x * tb - v * t[k]) / (v * t[k]));
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let w = WedgeRun {
        mode,
        cf: mean(&cf),
        cp: mean(&cp),
        zr: mean(&zr),
        particles: o.particles,
        steps: o.steps as usize,
        wall_s: o.wall_s,
        wall_total_s,
        mipps: o.mipps(),
    };
    Ok((o, w, beta))
}

fn wedge(name: &str, mut case: Case, mode: Mode) -> Result<CaseRow, String> {
    if mode == Mode::Full {
        case.dx *= 0.5;
    }
    let (o, w, beta) = wedge_run(&case, mode)?;
    if name == "wedge_entry_2d_30deg" {
        *UNIFORM_30DEG.lock().unwrap() = Some(w);
    }
    let (cf, cp, zr) = (w.cf, w.cp, w.zr);
    let tb = beta.to_radians().tan();
    let wagner = std::f64::consts::PI.powi(3) / (4.0 * tb * tb);
    let zf = "Zhao & Faltinsen 1993";
    let metrics = if beta == 20.0 {
        vec![
            Metric::at_most("force_coefficient_error", (cf / 42.49 - 1.0).abs(), 0.10, "-", zf),
            Metric::report("force_coefficient", cf, "-", "Zhao & Faltinsen 1993: 42.49"),
            Metric::at_most("spray_root_height_error", (zr / 0.5087 - 1.0).abs(), 0.10, "-", zf),
            Metric::at_most("cp_max_error", (cp / 17.77 - 1.0).abs(), 0.20, "-", zf),
            Metric::report("cp_max", cp, "-", "Zhao & Faltinsen 1993: 17.77"),
        ]
    } else {
        vec![
            Metric::report("force_coefficient", cf, "-", "no trusted value at 30 deg"),
            Metric::at_most("force_over_wagner", cf / wagner, 1.0, "-", "Wagner 1932 upper bound"),
            Metric::report("spray_root_height", zr, "Vt", "recalled: 0.4243 (not verified)"),
            Metric::report("cp_max", cp, "-", "recalled: 6.927 (not verified)"),
        ]
    };
    Ok(row(name, &case, &o, metrics))
}

/// Scale a graded case's resolution by `factor` (< 1 refines): dx, and the fill's size
/// field so that the new h(x) is `factor` times the old one everywhere.
fn refine_fills(case: &mut Case, factor: f64) {
    use ditch_filler::SizeSpec;
    case.dx *= factor;
    for f in &mut case.fills {
        match &mut f.spec.size {
            SizeSpec::Constant(h) => *h *= factor,
            SizeSpec::Ramp { from, to, .. } => (*from, *to) = (*from * factor, *to * factor),
            // dh/dd = (growth - 1) h_factor scales with h
            SizeSpec::Distance { h_surface, growth, h_max, .. } => {
                (*h_surface, *h_max, *growth) = (*h_surface * factor, *h_max * factor, 1.0 + (*growth - 1.0) * factor)
            }
        }
    }
}

/// wedge_entry_2d_30deg with graded particles (issue 4): Cf within 3 % of the uniform
/// case with at least 3x fewer particles. The uniform run is the one wedge_entry_2d_30deg
/// made in this process if there was one, else it runs here.
fn wedge_graded(name: &str, mut case: Case, mode: Mode, root: &Path) -> Result<CaseRow, String> {
    let base = case.clone();
    if mode == Mode::Full {
        refine_fills(&mut case, 0.5);
    }
    let (o, g, beta) = wedge_run(&case, mode)?;
    let cached = *UNIFORM_30DEG.lock().unwrap();
    let u = match cached {
        Some(u) if u.mode == mode => u,
        _ => {
            eprintln!("   (running wedge_entry_2d_30deg for the comparison)");
            let mut uc = Case::load(&root.join("cases/wedge_entry_2d_30deg.ron")).map_err(|e| e.to_string())?;
            if mode == Mode::Full {
                uc.dx *= 0.5;
            }
            let (_, u, _) = wedge_run(&uc, mode)?;
            *UNIFORM_30DEG.lock().unwrap() = Some(u);
            u
        }
    };
    let tb = beta.to_radians().tan();
    let wagner = std::f64::consts::PI.powi(3) / (4.0 * tb * tb);
    let uni = "wedge_entry_2d_30deg, uniform dx";
    let mut metrics = vec![
        Metric::at_most("force_coefficient_difference", (g.cf / u.cf - 1.0).abs(), 0.03, "-", uni),
        Metric::report("force_coefficient", g.cf, "-", "graded"),
        Metric::report("force_coefficient_uniform", u.cf, "-", uni),
        Metric::at_least("particle_ratio", u.particles as f64 / g.particles as f64, 3.0, "x", uni),
        Metric::report("particles", g.particles as f64, "-", "graded"),
        Metric::report("particles_uniform", u.particles as f64, "-", uni),
        Metric::report("wall_time", g.wall_s, "s", "graded, time loop"),
        Metric::report("wall_time_uniform", u.wall_s, "s", "uniform, time loop"),
        Metric::report("wall_time_total", g.wall_total_s, "s", "graded, fill + time loop"),
        Metric::report("wall_time_total_uniform", u.wall_total_s, "s", "uniform, build + time loop"),
        Metric::report("mipps", g.mipps, "MIPPS", "graded"),
        Metric::report("mipps_uniform", u.mipps, "MIPPS", uni),
        Metric::report("steps_uniform", u.steps as f64, "-", uni),
        Metric::at_most("force_over_wagner", g.cf / wagner, 1.0, "-", "Wagner 1932 upper bound"),
        Metric::report("spray_root_height", g.zr, "Vt", "recalled: 0.4243 (not verified)"),
        Metric::report("cp_max", g.cp, "-", "recalled: 6.927 (not verified)"),
        Metric::report("cp_max_uniform", u.cp, "-", uni),
    ];
    if mode == Mode::Full {
        // convergence: the graded case at its own (quick) resolution beside the refined one
        let (_, c, _) = wedge_run(&base, mode)?;
        metrics.push(Metric::report("force_coefficient_coarse", c.cf, "-", "graded at the case's resolution"));
        metrics.push(Metric::report("force_coefficient_change", (g.cf / c.cf - 1.0).abs(), "-", "coarse to fine"));
        metrics.push(Metric::report("particles_coarse", c.particles as f64, "-", "graded at the case's resolution"));
    }
    Ok(row(name, &case, &o, metrics))
}

fn lobovsky(name: &str, mut case: Case, mode: Mode) -> Result<CaseRow, String> {
    if mode == Mode::Full {
        case.dx *= 0.5;
    }
    let (rho, g) = (case.water.rho0, case.gravity);
    let h = case.blocks[0].max[1];
    let (p_ref, t_ref) = (2.843, 2.45);
    let src = "Lobovsky et al. 2014, H = 300 mm, sensor 1";
    let mut metrics = Vec::new();
    let (mut particles, mut steps, mut wall) = (0, 0, 0.0);
    for (label, corr, shepard) in [
        ("none", Correction::None, Shepard::Off),
        ("shepard", Correction::None, Shepard::Steps(20)),
        ("rusanov", Correction::Rusanov { xi: 0.5 }, Shepard::Off),
    ] {
        case.fluid.correction = corr;
        case.fluid.shepard = shepard;
        let o = go(&case, None, vec![])?;
        (particles, steps, wall) = (o.particles, steps + o.steps as usize, wall + o.wall_s);
        let t = col(&o, "t")?;
        let faces = [col(&o, "s1_low_p")?, col(&o, "s1_mid_p")?, col(&o, "s1_high_p")?];
        let face: Vec<f64> = (0..t.len()).map(|k| faces.iter().map(|f| f[k]).sum::<f64>() / 3.0).collect();
        let (mut peak, mut t_peak) = (f64::NEG_INFINITY, 0.0);
        for k in 0..t.len() {
            let m = mean_over(&t, &face, t[k] - 0.5e-3, t[k] + 0.5e-3);
            if m > peak {
                (peak, t_peak) = (m, t[k]);
            }
        }
        let (pn, tn) = (peak / (rho * g * h), t_peak * (g / h).sqrt());
        metrics.push(Metric::at_most(&format!("peak_error_{label}"), (pn / p_ref - 1.0).abs(), 0.25, "-", src));
        metrics.push(Metric::report(&format!("peak_over_rho_g_H_{label}"), pn, "-", "experiment: 2.843"));
        metrics.push(Metric::at_most(&format!("peak_time_error_{label}"), (tn / t_ref - 1.0).abs(), 0.15, "-", src));
    }
    Ok(CaseRow::new(name, 2, particles, steps, wall, metrics))
}
