//! The SPH-FE coupling cases (issue 5): particles on deformable FE parts through
//! penalty contact, and particles tied to elastic-fluid hexes.

use ditch_io::case::{Case, KernelChoice, Shape};
use ditch_io::run::{RunOptions, RunOutcome, run_scene};
use ditch_io::structure::ModelSpec;
use ditch_kernels::{CubicSpline, EquationOfState, Kernel, Wendland};
use ditch_math::DVec3;

use crate::Mode;
use crate::cases::{col, go, row};
use crate::report::{CaseRow, Metric};

/// Cases in the order they run.
pub const NAMES: &[&str] =
    &["floating_box_2d", "floating_box_3d", "elastic_plate_slam_2d", "strip_drop_2d", "tied_column"];

/// Run case `name` (one of [`NAMES`]) and measure it.
pub fn run(name: &str, case: Case, mode: Mode) -> Result<CaseRow, String> {
    match name {
        "elastic_plate_slam_2d" => elastic_plate_slam(name, case, mode),
        "strip_drop_2d" => strip_drop(name, case, mode),
        "floating_box_2d" | "floating_box_3d" => floating_box(name, case, mode),
        "tied_column" => tied_column(name, case),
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

/// Water depth from a snapshot: the volume of the particles whose distance from the box
/// axis (|x - xc| in 2D, max(|x - xc|, |y - yc|) in 3D) lies in `[r0, r1)`, over the plan
/// area of that band (per unit width in 2D), robust to a disordered surface layer.
fn depth_over(s: &ditch_io::run::Snapshot, dim: usize, c: [f64; 2], r0: f64, r1: f64) -> f64 {
    let r = |p: &[f64; 3]| if dim == 3 { (p[0] - c[0]).abs().max((p[1] - c[1]).abs()) } else { (p[0] - c[0]).abs() };
    let area = if dim == 3 { 4.0 * (r1 * r1 - r0 * r0) } else { 2.0 * (r1 - r0) };
    s.pos.iter().zip(&s.volume).filter(|(p, _)| (r0..r1).contains(&r(p))).map(|(_, v)| v).sum::<f64>() / area
}

fn floating_box(name: &str, case: Case, mode: Mode) -> Result<CaseRow, String> {
    let t_end = if mode == Mode::Quick { case.t_end.min(4.0) } else { case.t_end };
    let Some(st) = case.structures.first() else { return Err("no structure".into()) };
    let ModelSpec::Rigid { shape: Shape::Box { min, max }, mass, .. } = &st.model else {
        return Err("floating_box needs a Rigid Box".into());
    };
    let (w, depth) = (max[0] - min[0], if case.dim == 3 { max[1] - min[1] } else { 1.0 });
    let bottom0 = min[case.dim - 1];
    let centre = [0.5 * (min[0] + max[0]), if case.dim == 3 { 0.5 * (min[1] + max[1]) } else { 0.0 }];
    let o = go(&case, Some(t_end), vec![t_end])?;
    let t = col(&o, "t")?;
    let t0 = t_end - 1.0;
    let bottom = bottom0 + crate::cases::mean_over(&t, &col(&o, "bottom_uz")?, t0, t_end);
    let fz = crate::cases::mean_over(&t, &col(&o, "box_Fz")?, t0, t_end);
    let weight = mass * case.gravity;
    let s = &o.snapshots[0];
    let dx = case.dx;
    let tank = case.tank.as_ref().ok_or("floating_box needs a tank")?;
    // a square box centred in a square tank in 3D (the bands are square rings)
    let half = 0.5 * (tank.max[0] - tank.min[0]);
    let r0 = 0.5 * w + 5.0 * dx;
    let far = tank.min[case.dim - 1] + depth_over(s, case.dim, centre, r0, half);
    let under = tank.min[case.dim - 1] + depth_over(s, case.dim, centre, 0.0, 0.5 * w - 2.0 * dx);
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

/// Least-squares line through (z, p), evaluated at `z0`.
fn line_at(z: &[f64], p: &[f64], z0: f64) -> f64 {
    let n = z.len() as f64;
    let (zm, pm) = (z.iter().sum::<f64>() / n, p.iter().sum::<f64>() / n);
    let szz: f64 = z.iter().map(|z| (z - zm).powi(2)).sum();
    let szp: f64 = z.iter().zip(p).map(|(z, p)| (z - zm) * (p - pm)).sum();
    pm + szp / szz * (z0 - zm)
}

/// The tied column's geometry: the interface (top of the hex block) and the water level.
fn column_levels(case: &Case) -> Result<(f64, f64), String> {
    let Some(ModelSpec::Solid { mesh, .. }) = case.structures.first().map(|s| &s.model) else {
        return Err("tied_column needs a Solid structure".into());
    };
    let level = case.blocks.first().ok_or("tied_column needs a block")?.max[2];
    Ok((mesh.origin[2] + mesh.size[2], level))
}

fn tied_column(name: &str, case: Case) -> Result<CaseRow, String> {
    let (zi, level) = column_levels(&case)?;
    let rho_g = case.water.rho0 * case.gravity;
    // (1) at rest under gravity: mean readings over the last two thirds of the run
    let o = go(&case, None, vec![])?;
    let t = col(&o, "t")?;
    let t0 = case.t_end / 3.0;
    let mean = |c: &str| col(&o, c).map(|v| crate::cases::mean_over(&t, &v, t0, case.t_end));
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
    let (sph_profile, hex_profile) = (profile(&zs, &ps), profile(&zh, &ph));
    // (2) a pressure pulse sent down across the interface, gravity off
    let pulse = pulse_run(&case, zi, level)?;
    let r = "rho0 g (H - z)";
    let mut metrics = vec![
        Metric::at_most("interface_pressure_continuity", (p_sph - p_hex).abs() / p_theory, 0.02, "-", "SPH vs hex"),
        Metric::report("interface_pressure_sph", p_sph, "Pa", "line fit of the gauges at z = 0"),
        Metric::report("interface_pressure_hex", p_hex, "Pa", "line fit of the elements at z = 0"),
        Metric::report("interface_pressure_theory", p_theory, "Pa", r),
        Metric::report("sph_profile_error", sph_profile, "-", r),
        Metric::report("hex_profile_error", hex_profile, "-", r),
        Metric::at_most("interface_force_error", (-fz / weight - 1.0).abs(), 0.01, "-", "weight of the particles"),
    ];
    metrics.extend(pulse);
    Ok(row(name, &case, &o, metrics))
}

/// Plan area of the column (the periodic box).
fn column_area(case: &Case) -> Result<f64, String> {
    let d = case.domain.as_ref().ok_or("tied_column needs a periodic domain")?;
    Ok(d.periodic.iter().map(|p| p.hi - p.lo).product())
}

/// The pulse test of the tied column: gravity off, the water at rest but for a cos^2
/// pressure pulse of half-width w centred 2/3 up the particle layer, with the velocity
/// -p / (rho0 c0) of a wave running down. The same pulse also runs down a reference column
/// of particles only (the block's place filled with particles), so that what the interface
/// changes is the difference of the two runs: at the gauge d = H/3 above the interface it
/// is the reflected wave; the element d below the interface against the particles there in
/// the reference gives the transmission. Both runs end before the echo of the pulse off the
/// bottom (fixed, or free in the reference) reaches the gauges.
fn pulse_run(case: &Case, zi: f64, level: f64) -> Result<Vec<Metric>, String> {
    let mut c = case.clone();
    c.gravity = 0.0;
    c.blocks.iter_mut().for_each(|b| b.hydrostatic = false);
    let Some(ModelSpec::Solid { hydrostatic, mesh, .. }) = c.structures.first_mut().map(|s| &mut s.model) else {
        return Err("tied_column needs a Solid structure".into());
    };
    *hydrostatic = None;
    let depth = mesh.size[2];
    let (h, c0) = (level - zi, case.water.c0);
    let (zc, w, d, amplitude) = (zi + 2.0 * h / 3.0, h / 6.0, h / 3.0, 2000.0);
    c.t_end = (zc + w - zi + d + 2.0 * w) / c0;
    if zc - w - zi + 2.0 * depth - d < c.t_end * c0 {
        return Err("the hex block is too short for the pulse test".into());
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
    let change: Vec<f64> = t.iter().zip(&pa).map(|(t, a)| a - crate::cases::interp(&tr, &ra, *t)).collect();
    let incident = peak(&ra);
    Ok(vec![
        Metric::at_most("pulse_reflection", peak(&change) / incident, 0.10, "-", "tied minus all-particle run"),
        Metric::report("pulse_transmission", peak(&pb) / peak(&rb), "-", "element over particles there"),
        Metric::report("pulse_incident", incident, "Pa", &format!("set {amplitude} Pa, at the gauge")),
        Metric::report("pulse_wall_time", o.wall_s + r.wall_s, "s", "both runs"),
    ])
}

fn pulse_scene<K: Kernel>(c: &Case, zc: f64, w: f64, amplitude: f64) -> Result<RunOutcome, String> {
    let mut scene = ditch_io::build::build::<DVec3, K>(c)?;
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
        Some(e) => Err(format!("pulse run stopped: {e}")),
        None => Ok(o),
    }
}
