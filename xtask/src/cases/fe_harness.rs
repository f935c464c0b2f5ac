//! The fe_ verification runs: the parameters of each case file (RON,
//! `deny_unknown_fields`) and the explicit runs that measure them. The references they
//! are compared with are in `validation/fe_*/`; [`crate::cases::fe`] does the comparing.
//!
//! Static cases are brought to equilibrium by dynamic relaxation: mass-proportional
//! damping `alpha = 2 omega_1` (critical for the first mode, Underwood 1983,
//! "Dynamic relaxation", in *Computational Methods for Transient Analysis*, Ch. 5),
//! and compared with the analytic value and with the faer implicit solve of the
//! same mesh ([`ditch_fe::implicit`]).

use std::f64::consts::PI;

use ditch_math::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

use ditch_fe::mesh::PlateMesh;
use ditch_fe::{
    BeamKind, BeamSection2d, FeError, Frame2dBuilder, Hardening, Hourglass, Material, Model, ModelBuilder,
    ShellSection, dof, dof2, implicit,
};

/// The first natural frequency factor omega_1 a^2 / sqrt(D / (rho h)) of a clamped
/// square plate (Leissa 1969, Table 4.23), for the damping of dynamic relaxation (the
/// simply supported one is 2 pi^2).
const CLAMPED_LAMBDA: f64 = 35.99;
/// The first cantilever mode factor omega_1 L^2 / sqrt(E I / (rho A)) (1.875^2).
const CANTILEVER_LAMBDA: f64 = 3.516;

/// Plate edge support.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlateSupport {
    /// All DOFs of the edge nodes fixed.
    Clamped,
    /// Hard simple support: edge translations and the rotation about the edge normal fixed.
    Simple,
}

/// Square plate under uniform pressure (static, by dynamic relaxation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlateCase {
    /// Elements per side (even).
    pub n: usize,
    /// Side (m).
    pub side: f64,
    /// Thickness (m).
    pub thickness: f64,
    /// Young's modulus (Pa).
    pub young: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Density (kg/m^3).
    pub density: f64,
    /// Pressure (Pa), small enough to stay linear.
    pub pressure: f64,
    /// Edge support.
    pub support: PlateSupport,
    /// Gauss points through the thickness.
    pub integration_points: usize,
    /// Hourglass control.
    pub hourglass: Hourglass,
    /// Step limit.
    pub max_steps: usize,
    /// Converged when the centre deflection changes by less than this (relative) over 500 steps.
    pub tolerance: f64,
}

impl Default for PlateCase {
    fn default() -> Self {
        Self {
            n: 16,
            side: 1.0,
            thickness: 0.01,
            young: 70e9,
            poisson: 0.3,
            density: 2700.0,
            pressure: 50.0,
            support: PlateSupport::Clamped,
            integration_points: 3,
            hourglass: Hourglass::Stiffness(0.05),
            max_steps: 60_000,
            tolerance: 1e-8,
        }
    }
}

/// Result of [`plate_static`].
#[derive(Clone, Debug)]
pub struct PlateResult {
    /// w_centre D / (q a^4) from dynamic relaxation.
    pub coeff: f64,
    /// The same from the implicit faer solve of the same mesh.
    pub reference_coeff: f64,
    /// Steps run.
    pub steps: usize,
    /// Elements.
    pub elements: usize,
}

fn plate_model(
    n: usize,
    a: f64,
    t: f64,
    mat: &Material,
    nip: usize,
    hg: Hourglass,
    support: PlateSupport,
) -> Result<(Model, PlateMesh), FeError> {
    let mesh = PlateMesh { nx: n, ny: n, lx: a, ly: a, origin: [0.0; 3] };
    let mut b = ModelBuilder::new();
    b.add_material(mat.clone());
    let s = b.add_shell_section(ShellSection {
        thickness: t,
        integration_points: nip,
        material: mat.name.clone(),
        hourglass: hg,
    });
    mesh.add_to(&mut b, s)?;
    let mut m = b.build()?;
    for i in 0..m.n_nodes() {
        m.fix(i, dof::RZ); // no drilling stiffness in BT shells
    }
    match support {
        PlateSupport::Clamped => {
            for i in mesh.edge_nodes() {
                m.fix(i, dof::ALL);
            }
        }
        PlateSupport::Simple => {
            for i in mesh.x_edge_nodes() {
                m.fix(i, dof::TRANS | dof::RX);
            }
            for i in mesh.y_edge_nodes() {
                m.fix(i, dof::TRANS | dof::RY);
            }
        }
    }
    Ok((m, mesh))
}

/// Square plate under uniform pressure by dynamic relaxation, plus the faer solve.
pub fn plate_static(c: &PlateCase) -> Result<PlateResult, FeError> {
    if c.n % 2 != 0 {
        return Err(FeError::Mesh("plate case needs an even n (centre node)".into()));
    }
    let mat = Material::elastic("plate", c.density, c.young, c.poisson);
    let (mut m, mesh) = plate_model(c.n, c.side, c.thickness, &mat, c.integration_points, c.hourglass, c.support)?;
    let d = c.young * c.thickness.powi(3) / (12.0 * (1.0 - c.poisson * c.poisson));
    let lam = match c.support {
        PlateSupport::Clamped => CLAMPED_LAMBDA,
        PlateSupport::Simple => 2.0 * PI * PI,
    };
    let w1 = lam / (c.side * c.side) * (d / (c.density * c.thickness)).sqrt();
    m.set_damping(2.0 * w1);
    m.set_pressure_all(c.pressure);
    let centre = mesh.node(c.n / 2, c.n / 2);
    let dt = 0.9 * m.stable_dt();
    let mut last = 0.0;
    let mut steps = 0;
    let min_steps = (4.0 * 2.0 * PI / w1 / dt) as usize;
    while steps < c.max_steps {
        m.step(dt)?;
        steps += 1;
        if steps % 500 == 0 {
            let w = m.displacement(centre).z;
            if steps > min_steps && (w - last).abs() <= c.tolerance * w.abs() {
                break;
            }
            last = w;
        }
    }
    let scale = d / (c.pressure * c.side.powi(4));
    let coeff = m.displacement(centre).z.abs() * scale;
    let (mut m0, _) = plate_model(c.n, c.side, c.thickness, &mat, c.integration_points, c.hourglass, c.support)?;
    m0.set_pressure_all(c.pressure);
    let u = implicit::static_solve(&m0)?;
    let reference_coeff = u[centre].0.z.abs() * scale;
    Ok(PlateResult { coeff, reference_coeff, steps, elements: m.n_shells() })
}

/// Simply supported square plate in free vibration (first mode).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VibrationCase {
    /// Elements per side (even).
    pub n: usize,
    /// Side (m).
    pub side: f64,
    /// Thickness (m).
    pub thickness: f64,
    /// Young's modulus (Pa).
    pub young: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Density (kg/m^3).
    pub density: f64,
    /// Peak initial velocity of the first-mode shape (m/s).
    pub amplitude: f64,
    /// Periods of the analytic first mode to run.
    pub periods: f64,
    /// Gauss points.
    pub integration_points: usize,
    /// Hourglass control.
    pub hourglass: Hourglass,
}

impl Default for VibrationCase {
    fn default() -> Self {
        Self {
            n: 16,
            side: 1.0,
            thickness: 0.01,
            young: 70e9,
            poisson: 0.3,
            density: 2700.0,
            amplitude: 0.01,
            periods: 10.0,
            integration_points: 3,
            hourglass: Hourglass::Stiffness(0.05),
        }
    }
}

impl VibrationCase {
    /// Kirchhoff f(1,1) = pi/a^2 sqrt(D / (rho h)) (Hz).
    pub fn analytic_frequency(&self) -> f64 {
        let d = self.young * self.thickness.powi(3) / (12.0 * (1.0 - self.poisson * self.poisson));
        PI / (self.side * self.side) * (d / (self.density * self.thickness)).sqrt()
    }
}

/// Result of [`plate_vibration`].
#[derive(Clone, Debug)]
pub struct VibrationResult {
    /// First frequency from zero crossings of the centre deflection (Hz).
    pub frequency: f64,
    /// max |energy balance| / initial energy over the run.
    pub energy_drift: f64,
    /// max hourglass energy / max internal energy.
    pub hourglass_ratio: f64,
    /// Steps run.
    pub steps: usize,
    /// Elements.
    pub elements: usize,
}

/// Free vibration from an initial velocity in the first-mode shape.
pub fn plate_vibration(c: &VibrationCase) -> Result<VibrationResult, FeError> {
    let mat = Material::elastic("plate", c.density, c.young, c.poisson);
    let (mut m, mesh) =
        plate_model(c.n, c.side, c.thickness, &mat, c.integration_points, c.hourglass, PlateSupport::Simple)?;
    for j in 0..=c.n {
        for i in 0..=c.n {
            let p = mesh.position(i, j);
            let s = (PI * p.x / c.side).sin() * (PI * p.y / c.side).sin();
            m.set_velocity(mesh.node(i, j), DVec3::new(0.0, 0.0, c.amplitude * s));
        }
    }
    let centre = mesh.node(c.n / 2, c.n / 2);
    let f0 = c.analytic_frequency();
    let dt = 0.9 * m.stable_dt();
    let nsteps = (c.periods / f0 / dt).ceil() as usize;
    let e0 = m.energies().initial_kinetic;
    let (mut drift, mut ie_max, mut hg_max): (f64, f64, f64) = (0.0, 0.0, 0.0);
    let mut crossings: Vec<f64> = Vec::new();
    let mut w_prev = 0.0;
    for _ in 0..nsteps {
        let t0 = m.time();
        m.step(dt)?;
        let w = m.displacement(centre).z;
        if m.steps() > 2 && w_prev != 0.0 && (w > 0.0) != (w_prev > 0.0) {
            crossings.push(t0 + dt * w_prev / (w_prev - w));
        }
        w_prev = w;
        let e = m.energies();
        drift = drift.max(e.balance().abs() / e0);
        ie_max = ie_max.max(e.internal);
        hg_max = hg_max.max(e.hourglass.abs());
    }
    if crossings.len() < 3 {
        return Err(FeError::Solve("too few zero crossings to measure a frequency".into()));
    }
    let k = crossings.len() - 1;
    let frequency = 0.5 * k as f64 / (crossings[k] - crossings[0]);
    Ok(VibrationResult {
        frequency,
        energy_drift: drift,
        hourglass_ratio: hg_max / ie_max,
        steps: nsteps,
        elements: m.n_shells(),
    })
}

/// First natural frequency of the same mesh from the faer eigen solve (Hz).
#[cfg(test)]
pub fn plate_modal(c: &VibrationCase) -> Result<f64, FeError> {
    let mat = Material::elastic("plate", c.density, c.young, c.poisson);
    let (m, _) = plate_model(c.n, c.side, c.thickness, &mat, c.integration_points, c.hourglass, PlateSupport::Simple)?;
    Ok(implicit::natural_frequencies(&m, 1)?[0])
}

/// Cantilever with a tip load, static by dynamic relaxation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CantileverCase {
    /// Length (m).
    pub length: f64,
    /// Depth (m).
    pub thickness: f64,
    /// Width (m): of the beam; the shell strip is `shell_width` wide.
    pub width: f64,
    /// Width of the shell strip (m).
    pub shell_width: f64,
    /// Young's modulus (Pa).
    pub young: f64,
    /// Poisson's ratio (the shell strip uses 0 so that beam theory is unambiguous).
    pub poisson: f64,
    /// Density (kg/m^3).
    pub density: f64,
    /// Tip load (N), small: linear range.
    pub load: f64,
    /// Elements along the length.
    pub elements: usize,
    /// Beam fibre behaviour (2D).
    pub kind: BeamKind,
    /// Gauss points through the thickness.
    pub integration_points: usize,
    /// Step limit.
    pub max_steps: usize,
}

impl Default for CantileverCase {
    fn default() -> Self {
        Self {
            length: 1.0,
            thickness: 0.01,
            width: 0.01,
            shell_width: 0.1,
            young: 210e9,
            poisson: 0.3,
            density: 7850.0,
            load: 0.05,
            elements: 20,
            kind: BeamKind::Beam,
            integration_points: 3,
            max_steps: 200_000,
        }
    }
}

/// Result of a cantilever run.
#[derive(Clone, Debug)]
pub struct CantileverResult {
    /// Tip deflection / (P L^3 / (3 E I)) (E / (1 - nu^2) for a plate strip).
    pub ratio: f64,
    /// Strain gauge at the root element centre (shell: top surface; beam: outer fibre)
    /// over beam theory `M(x) z / (E I)`.
    pub gauge_ratio: f64,
    /// The tip deflection of the faer implicit solve of the same mesh over beam theory.
    pub reference_ratio: f64,
    /// Steps run.
    pub steps: usize,
    /// Elements.
    pub elements: usize,
}

/// 2D co-rotational beam cantilever (x-z plane), tip load along -z.
pub fn cantilever_2d(c: &CantileverCase) -> Result<CantileverResult, FeError> {
    let mut b = Frame2dBuilder::new();
    b.add_material(Material::elastic("beam", c.density, c.young, c.poisson));
    let s = b.add_section(BeamSection2d {
        thickness: c.thickness,
        width: c.width,
        integration_points: c.integration_points,
        material: "beam".into(),
        kind: c.kind,
    });
    let ids = b.add_line(DVec2::ZERO, DVec2::new(c.length, 0.0), c.elements, s);
    let mut f = b.build()?;
    f.fix(ids[0], dof2::ALL);
    let tip = *ids.last().unwrap();
    let e_eff = match c.kind {
        BeamKind::Beam => c.young,
        BeamKind::PlateStrip => c.young / (1.0 - c.poisson * c.poisson),
    };
    let i = c.width * c.thickness.powi(3) / 12.0;
    let area = c.width * c.thickness;
    let w1 = CANTILEVER_LAMBDA / (c.length * c.length) * (e_eff * i / (c.density * area)).sqrt();
    f.set_damping(2.0 * w1);
    f.add_force(tip, DVec2::new(0.0, -c.load));
    let u_ref = implicit::static_solve_2d(&f)?[tip].0.y;
    let dt = 0.9 * f.stable_dt();
    let (steps, _) = relax(c.max_steps, (8.0 * PI / w1 / dt) as usize, |_| {
        f.step(dt)?;
        Ok(f.displacement(tip).y)
    })?;
    let exact = c.load * c.length.powi(3) / (3.0 * e_eff * i);
    let le = c.length / c.elements as f64;
    let z = 0.5 * c.thickness * ditch_fe::shell::gauss(c.integration_points).0[c.integration_points - 1];
    let gauge = c.load * (c.length - 0.5 * le) * z / (e_eff * i);
    // the fibre strain eps = eps0 - z kappa: tension on top (z > 0) for a downward tip load
    let gauge_ratio = f.fibre_strain(0, c.integration_points - 1) / gauge;
    Ok(CantileverResult {
        ratio: f.displacement(tip).y.abs() / exact,
        gauge_ratio,
        reference_ratio: u_ref.abs() / exact,
        steps,
        elements: c.elements,
    })
}

/// Run `step` until the watched value settles (relative change < 1e-9 over 1000 steps).
fn relax(max: usize, min: usize, mut step: impl FnMut(usize) -> Result<f64, FeError>) -> Result<(usize, f64), FeError> {
    let mut last = 0.0;
    let mut w = 0.0;
    for k in 1..=max {
        w = step(k)?;
        if k % 1000 == 0 {
            if k > min && (w - last).abs() <= 1e-9 * w.abs() {
                return Ok((k, w));
            }
            last = w;
        }
    }
    Ok((max, w))
}

/// Shell cantilever strip (Belytschko-Tsay shells, `elements` x 2), tip line load along -z.
pub fn cantilever_shell(c: &CantileverCase) -> Result<CantileverResult, FeError> {
    let mesh = PlateMesh { nx: c.elements, ny: 2, lx: c.length, ly: c.shell_width, origin: [0.0; 3] };
    let mut b = ModelBuilder::new();
    b.add_material(Material::elastic("strip", c.density, c.young, 0.0));
    let s = b.add_shell_section(ShellSection {
        thickness: c.thickness,
        integration_points: c.integration_points,
        material: "strip".into(),
        hourglass: Hourglass::Stiffness(0.05),
    });
    mesh.add_to(&mut b, s)?;
    let mut m = b.build()?;
    for n in 0..m.n_nodes() {
        m.fix(n, dof::RZ);
    }
    for j in 0..=2 {
        m.fix(mesh.node(0, j), dof::ALL);
    }
    let tips = [mesh.node(c.elements, 0), mesh.node(c.elements, 1), mesh.node(c.elements, 2)];
    for (k, &n) in tips.iter().enumerate() {
        let share = if k == 1 { 0.5 } else { 0.25 };
        m.add_force(n, DVec3::new(0.0, 0.0, -c.load * share));
    }
    let i = c.shell_width * c.thickness.powi(3) / 12.0;
    let area = c.shell_width * c.thickness;
    let w1 = CANTILEVER_LAMBDA / (c.length * c.length) * (c.young * i / (c.density * area)).sqrt();
    m.set_damping(2.0 * w1);
    let u_ref = implicit::static_solve(&m)?;
    let w_ref: f64 = tips.iter().map(|&n| u_ref[n].0.z).sum::<f64>() / 3.0;
    let dt = 0.9 * m.stable_dt();
    let (steps, _) = relax(c.max_steps, (8.0 * PI / w1 / dt) as usize, |_| {
        m.step(dt)?;
        Ok(m.displacement(tips[1]).z)
    })?;
    let exact = c.load * c.length.powi(3) / (3.0 * c.young * i);
    let w: f64 = tips.iter().map(|&n| m.displacement(n).z).sum::<f64>() / 3.0;
    let le = c.length / c.elements as f64;
    let gauge = c.load * (c.length - 0.5 * le) * (0.5 * c.thickness) / (c.young * i);
    let gauge_ratio = m.shell_strain(0, 0.5 * c.thickness)[0] / gauge;
    Ok(CantileverResult {
        ratio: w.abs() / exact,
        gauge_ratio,
        reference_ratio: w_ref.abs() / exact,
        steps,
        elements: m.n_shells(),
    })
}

/// Clamped square plate under rising pressure: load of first yield.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FirstYieldCase {
    /// Elements per side of the linear solve.
    pub n: usize,
    /// Elements per side of the explicit run.
    pub explicit_n: usize,
    /// Gauss points through the thickness of the explicit run.
    pub integration_points: usize,
    /// Duration of the explicit run's pressure ramp to 1.5 times the expected load [s].
    pub ramp_time: f64,
    /// Side (m).
    pub side: f64,
    /// Thickness (m).
    pub thickness: f64,
    /// Young's modulus (Pa).
    pub young: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Density (kg/m^3).
    pub density: f64,
    /// Initial yield stress (Pa).
    pub yield_stress: f64,
}

impl Default for FirstYieldCase {
    fn default() -> Self {
        Self {
            n: 64,
            explicit_n: 32,
            integration_points: 5,
            ramp_time: 0.1,
            side: 1.0,
            thickness: 0.05,
            young: 70e9,
            poisson: 0.3,
            density: 2700.0,
            yield_stress: 345e6,
        }
    }
}

/// The linear first-yield load of a clamped plate [Pa] and its element count.
///
/// Before yield the response is linear, so the first-yield load is `sigma_y` over the
/// largest von Mises stress per unit pressure of the elastic solution: the faer
/// static solve of the shell mesh, surface strains at the element centres. The centres
/// sit half an element from the edge, so the load converges from above as O(h).
pub fn first_yield_linear(c: &FirstYieldCase) -> Result<(f64, usize), FeError> {
    let (a, h, nu, sy) = (c.side, c.thickness, c.poisson, c.yield_stress);
    let mat = Material::elastic("plate", c.density, c.young, nu);
    let (mut m, _) = plate_model(c.n, a, h, &mat, 3, Hourglass::Stiffness(0.05), PlateSupport::Clamped)?;
    let q = 1.0;
    m.set_pressure_all(q);
    let u = implicit::static_solve(&m)?;
    for i in 0..m.n_nodes() {
        m.set_velocity(i, u[i].0);
        m.set_angular_velocity(i, u[i].1);
    }
    m.update_internal_forces(1.0)?;
    let mut smax: f64 = 0.0;
    for e in 0..m.n_shells() {
        for z in [-0.5 * h, 0.5 * h] {
            let mut sig = [0.0; 3];
            let mut ep = 0.0;
            mat.plane_stress_update(&mut sig, &mut ep, m.shell_strain(e, z));
            smax = smax.max(ditch_fe::material::von_mises_plane(sig));
        }
    }
    Ok((sy * q / smax, m.n_shells()))
}

/// What the explicit first-yield run found.
#[derive(Clone, Copy, Debug)]
pub struct ExplicitYield {
    /// The pressure when the first integration point yielded [Pa] (NaN: none did).
    pub load: f64,
    /// The depth of the outermost integration point over h / 2, where yield starts.
    pub depth: f64,
    /// Steps.
    pub steps: usize,
    /// Elements.
    pub elements: usize,
}

/// First yield of the clamped plate in the explicit J2 solver (perfectly plastic):
/// a pressure ramp from 0 to 1.5 `q_expected` over the case's ramp time, damped
/// at the first mode's frequency so that it stays quasi-static; the load at the step
/// the first integration point turns plastic.
pub fn first_yield_explicit(c: &FirstYieldCase, q_expected: f64) -> Result<ExplicitYield, FeError> {
    let (n, a, h, nu, nip) = (c.explicit_n, c.side, c.thickness, c.poisson, c.integration_points);
    let hard = Hardening::Linear { yield_stress: c.yield_stress, modulus: 0.0 };
    let mat = Material::j2("plate", c.density, c.young, nu, hard);
    let (mut m, _) = plate_model(n, a, h, &mat, nip, Hourglass::Stiffness(0.05), PlateSupport::Clamped)?;
    let d = c.young * h.powi(3) / (12.0 * (1.0 - nu * nu));
    m.set_damping(CLAMPED_LAMBDA / (a * a) * (d / (c.density * h)).sqrt());
    let rate = 1.5 * q_expected / c.ramp_time;
    let dt = 0.9 * m.stable_dt();
    let (mut load, mut steps) = (f64::NAN, 0);
    let outer = [0, nip - 1];
    while m.time() < c.ramp_time {
        let q = rate * m.time();
        m.set_pressure_all(q);
        m.step(dt)?;
        steps += 1;
        if (0..m.n_shells()).any(|e| outer.iter().any(|&k| m.shell_plastic_strain(e, k) > 0.0)) {
            load = q;
            break;
        }
    }
    let depth = ditch_fe::shell::gauss(nip).0[nip - 1];
    Ok(ExplicitYield { load, depth, steps, elements: m.n_shells() })
}

/// Result of [`uniaxial_shell`].
#[derive(Clone, Debug)]
pub struct UniaxialResult {
    /// max |s_xx - s(eps)| / sigma_y over every step, s(eps) the uniaxial stress of the
    /// imposed total strain history by the hardening curve ([`UniaxialCurve`]).
    pub stress_error: f64,
    /// max |s_xx - sigma_y(eps_p)| / sigma_y over the plastic steps, eps_p the element's
    /// own plastic strain (the return map's consistency).
    pub curve_error: f64,
    /// max |d s_xx - E d eps_xx| / sigma_y over the elastic unloading steps.
    pub unload_error: f64,
    /// The same over the elastic reloading steps.
    pub reload_error: f64,
    /// Largest |s_yy| / sigma_y (the uniaxial condition, enforced by iteration).
    pub lateral_stress: f64,
    /// Final equivalent plastic strain.
    pub max_plastic_strain: f64,
    /// Steps.
    pub steps: usize,
}

/// The uniaxial stress of a total strain history by a hardening curve, found
/// independently of any element: elastic `s = E (eps - eps_p)` while `s` stays below
/// `sigma_y(eps_p)`, else the plastic strain that solves `E (eps - eps_p) = sigma_y(eps_p)`
/// (by bisection: the left side falls and the curve rises with eps_p). Loading in tension.
pub struct UniaxialCurve<'a> {
    hardening: &'a Hardening,
    young: f64,
    /// The plastic strain so far.
    pub plastic: f64,
}

impl<'a> UniaxialCurve<'a> {
    /// The curve of `hardening` with modulus `young`, from the virgin state.
    pub fn new(hardening: &'a Hardening, young: f64) -> Self {
        Self { hardening, young, plastic: 0.0 }
    }

    /// The stress at total strain `eps`, the next point of the history.
    pub fn stress(&mut self, eps: f64) -> f64 {
        let f = |ep: f64| self.young * (eps - ep) - self.hardening.eval(ep).0;
        if f(self.plastic) > 0.0 {
            let (mut lo, mut hi) = (self.plastic, eps);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if f(mid) > 0.0 { lo = mid } else { hi = mid }
            }
            self.plastic = 0.5 * (lo + hi);
        }
        self.young * (eps - self.plastic)
    }
}

/// One shell element (10 x 10 mm, 1 mm) in uniaxial tension to eps_xx = 0.04,
/// elastic unloading by 0.004, reloading to 0.08. All DOFs are prescribed: x by the
/// loading, y (contraction) solved each step by a secant iteration so that
/// s_yy = 0, which makes the test quasi-static and exact. The stress is held to the
/// uniaxial curve of `reference` (the material's own hardening, in the case).
pub fn uniaxial_shell(mat: Material, reference: &Hardening) -> Result<UniaxialResult, FeError> {
    let l = 0.01;
    let mesh = PlateMesh { nx: 1, ny: 1, lx: l, ly: l, origin: [0.0; 3] };
    let mut b = ModelBuilder::new();
    let name = mat.name.clone();
    let hard = mat
        .hardening()
        .cloned()
        .ok_or_else(|| FeError::BadMaterial { name: name.clone(), why: "uniaxial test needs J2".into() })?;
    let young = mat.young;
    let mut analytic = UniaxialCurve::new(reference, young);
    let mut stress_error: f64 = 0.0;
    b.add_material(mat);
    let s = b.add_shell_section(ShellSection {
        thickness: 0.001,
        integration_points: 3,
        material: name,
        hourglass: Hourglass::Stiffness(0.05),
    });
    mesh.add_to(&mut b, s)?;
    let mut m = b.build()?;
    for n in 0..4 {
        m.fix(n, dof::Z | dof::ROT);
    }
    let dt = 1e-6;
    let de = 5e-5; // strain per step
    // (node, x-velocity factor, y-velocity factor): x moves with ux, y with uy
    let set = |m: &mut Model, ux: f64, uy: f64| {
        // node ids of the 1 x 1 mesh: (i, j) -> j * 2 + i
        let nd = [(0, 0.0, 0.0), (1, 1.0, 0.0), (3, 1.0, 1.0), (2, 0.0, 1.0)];
        for (n, fx, fy) in nd {
            m.prescribe_velocity(n, 0, fx * ux).unwrap();
            m.prescribe_velocity(n, 1, fy * uy).unwrap();
        }
    };
    let trial = |m: &Model, ux: f64, uy: f64| -> Result<([f64; 3], f64), FeError> {
        let mut t = m.clone();
        set(&mut t, ux, uy);
        t.step(dt)?;
        t.step(dt)?;
        Ok((t.shell_stress(0, 1), t.shell_plastic_strain(0, 1)))
    };
    let targets: [f64; 3] = [0.04, 0.036, 0.08];
    let mut eps: f64 = 0.0;
    let mut uy_guess = 0.0;
    let (mut curve, mut unload, mut reload, mut lateral): (f64, f64, f64, f64) = (0.0, 0.0, 0.0, 0.0);
    let mut sig_prev = [0.0; 3];
    let mut ep_prev = 0.0;
    let mut steps = 0;
    for (phase, &target) in targets.iter().enumerate() {
        while (target - eps).abs() > 1e-12 {
            let d = (target - eps).clamp(-de, de);
            let lx = m.position(1).x - m.position(0).x;
            // x velocity for a strain increment d on the mid-step length
            let ux = d * lx / (dt * (1.0 - 0.5 * d));
            let dex = ux * dt / (lx + 0.5 * ux * dt);
            // secant on uy for s_yy = 0
            let (mut a, mut fa) = (uy_guess, trial(&m, ux, uy_guess)?.0[1]);
            let mut bb = uy_guess - 0.5 * ux;
            let mut fb = trial(&m, ux, bb)?.0[1];
            for _ in 0..40 {
                if fb.abs() < 1e-10 * 1e6 || fb == fa {
                    break;
                }
                let c = bb - fb * (bb - a) / (fb - fa);
                a = bb;
                fa = fb;
                bb = c;
                fb = trial(&m, ux, bb)?.0[1];
            }
            let (sig, ep) = trial(&m, ux, bb)?;
            uy_guess = bb;
            set(&mut m, ux, bb);
            m.step(dt)?;
            steps += 1;
            eps += d;
            let (sy, _) = hard.eval(ep);
            stress_error = stress_error.max((sig[0] - analytic.stress(eps)).abs() / sy);
            lateral = lateral.max(sig[1].abs() / sy);
            if ep > ep_prev {
                curve = curve.max((sig[0] - sy).abs() / sy);
            } else if steps > 1 {
                let err = (sig[0] - sig_prev[0] - young * dex).abs() / sy;
                match phase {
                    1 => unload = unload.max(err),
                    2 => reload = reload.max(err),
                    _ => {}
                }
            }
            sig_prev = sig;
            ep_prev = ep;
        }
    }
    Ok(UniaxialResult {
        stress_error,
        curve_error: curve,
        unload_error: unload,
        reload_error: reload,
        lateral_stress: lateral,
        max_plastic_strain: ep_prev,
        steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ron_rejects_unknown_fields_and_accepts_defaults() {
        let c: PlateCase = ron::from_str("(n: 8, support: Simple)").unwrap();
        assert_eq!(c.n, 8);
        assert!(ron::from_str::<PlateCase>("(n: 8, colour: 3)").is_err());
    }

    /// The Kirchhoff coefficients of validation/fe_clamped_plate's reference table.
    fn exact(support: PlateSupport) -> f64 {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let t = ditch_io::history::read_csv(&root.join("validation/fe_clamped_plate/plate_benchmarks.csv")).unwrap();
        let name = match support {
            PlateSupport::Clamped => "clamped_centre_deflection",
            PlateSupport::Simple => "simply_supported_centre_deflection",
        };
        t.require(name).unwrap()[0]
    }

    // The FE verification runs (moved from ditch-fe's tests with the harness).

    fn plate_material() -> Material {
        Material::elastic("plate", 2700.0, 70e9, 0.3)
    }

    #[test]
    fn one_element_uniaxial_tension_follows_hardening_curve() {
        let hard = Hardening::Piecewise {
            plastic_strain: vec![0.0, 0.01, 0.05, 0.2],
            stress: vec![300e6, 340e6, 400e6, 480e6],
        };
        let res = uniaxial_shell(Material::j2("al", 2780.0, 73.1e9, 0.33, hard.clone()), &hard).unwrap();
        println!(
            "uniaxial shell: max |s_xx - curve|/curve = {:e} (plastic), unloading slope error {:e}, reload yield error {:e}, max ep {}",
            res.curve_error, res.unload_error, res.reload_error, res.max_plastic_strain
        );
        assert!(res.max_plastic_strain > 0.02);
        assert!(res.stress_error < 1e-6 && res.curve_error < 1e-6);
        assert!(res.unload_error < 1e-6);
        assert!(res.reload_error < 1e-6);
        // power law too
        let power = Hardening::power_from_yield(700e6, 0.15, 340e6);
        let res = uniaxial_shell(Material::j2("p", 2780.0, 73.1e9, 0.33, power.clone()), &power).unwrap();
        assert!(res.stress_error < 1e-6 && res.unload_error < 1e-6 && res.reload_error < 1e-6, "{res:?}");
        // against a curve 1 % above the material's, the stress check fails and the return
        // map's own consistency does not
        let Hardening::Piecewise { plastic_strain, stress } = &hard else { unreachable!() };
        let off = Hardening::Piecewise {
            plastic_strain: plastic_strain.clone(),
            stress: stress.iter().map(|s| 1.01 * s).collect(),
        };
        let res = uniaxial_shell(Material::j2("al", 2780.0, 73.1e9, 0.33, hard.clone()), &off).unwrap();
        assert!(res.stress_error > 0.009 && res.curve_error < 1e-6, "{res:?}");
    }

    #[test]
    fn clamped_plate_16x16_dynamic_relaxation() {
        let c = PlateCase { support: PlateSupport::Clamped, ..PlateCase::default() };
        let r = plate_static(&c).unwrap();
        let error = r.coeff / exact(c.support) - 1.0;
        println!(
            "clamped 16x16: w/(q a^4/D) = {:.6} ({:+.3} %), faer static {:.6}, {} steps",
            r.coeff,
            100.0 * error,
            r.reference_coeff,
            r.steps
        );
        assert!(error.abs() < 0.02);
        assert!((r.coeff - r.reference_coeff).abs() < 1e-3 * r.coeff, "DR vs implicit on the same mesh");
    }

    #[test]
    fn simply_supported_plate_16x16_dynamic_relaxation() {
        let c = PlateCase { support: PlateSupport::Simple, ..PlateCase::default() };
        let r = plate_static(&c).unwrap();
        let error = r.coeff / exact(c.support) - 1.0;
        println!(
            "simply supported 16x16: w/(q a^4/D) = {:.6} ({:+.3} %), faer static {:.6}",
            r.coeff,
            100.0 * error,
            r.reference_coeff
        );
        assert!(error.abs() < 0.02);
        assert!((r.coeff - r.reference_coeff).abs() < 1e-3 * r.coeff);
    }

    #[test]
    fn simply_supported_plate_first_frequency() {
        let c = VibrationCase { periods: 6.0, ..VibrationCase::default() };
        let r = plate_vibration(&c).unwrap();
        let error = r.frequency / c.analytic_frequency() - 1.0;
        println!(
            "SS plate 16x16: f1 = {:.3} Hz ({:+.3} %); energy drift {:.2e}, hourglass/internal {:.2e}",
            r.frequency,
            100.0 * error,
            r.energy_drift,
            r.hourglass_ratio
        );
        assert!(error.abs() < 0.02);
    }

    #[test]
    fn plate_modal_reference_matches_explicit_frequency() {
        // 8 x 8: explicit free vibration and the faer eigen solve on the same mesh
        let c = VibrationCase { n: 8, periods: 4.0, ..VibrationCase::default() };
        let r = plate_vibration(&c).unwrap();
        let f = plate_modal(&c).unwrap();
        println!("SS plate 8x8: explicit f1 = {:.3} Hz, faer eigen f1 = {:.3} Hz", r.frequency, f);
        assert!((r.frequency - f).abs() < 0.005 * f);
    }

    #[test]
    fn energy_conservation_100_periods() {
        // 8 x 8 mesh, 100 periods of the first mode (heavier 16 x 16 variant below)
        let c = VibrationCase { n: 8, periods: 100.0, ..VibrationCase::default() };
        let r = plate_vibration(&c).unwrap();
        println!("100 periods 8x8: energy drift {:.3e}, hourglass/internal {:.3e}", r.energy_drift, r.hourglass_ratio);
        assert!(r.energy_drift < 0.01);
        assert!(r.hourglass_ratio < 0.05);
    }

    #[test]
    #[ignore = "heavy: 16 x 16 plate for 100 periods (~200k steps)"]
    fn energy_conservation_100_periods_16x16() {
        let c = VibrationCase { n: 16, periods: 100.0, ..VibrationCase::default() };
        let r = plate_vibration(&c).unwrap();
        println!(
            "100 periods 16x16: drift {:.3e}, hourglass/internal {:.3e}, f1 {:.3}",
            r.energy_drift, r.hourglass_ratio, r.frequency
        );
        assert!(r.energy_drift < 0.01 && r.hourglass_ratio < 0.05);
    }

    #[test]
    fn cantilever_beam_2d() {
        let c = CantileverCase::default();
        let r = cantilever_2d(&c).unwrap();
        println!("2D cantilever: tip / (P L^3 / 3 E I) = {:.6} ({:+.4} %)", r.ratio, 100.0 * (r.ratio - 1.0));
        assert!((r.ratio - 1.0).abs() < 0.01);
        println!("2D cantilever: outer-fibre gauge at the root / beam theory = {:.6}", r.gauge_ratio);
        println!("  faer static / theory {:.6}", r.reference_ratio);
        assert!((r.ratio / r.reference_ratio - 1.0).abs() < 1e-3);
        assert!((r.gauge_ratio - 1.0).abs() < 0.01);
        let strip = CantileverCase { kind: BeamKind::PlateStrip, ..CantileverCase::default() };
        let r = cantilever_2d(&strip).unwrap();
        println!("2D plate strip: tip / (P L^3 (1-nu^2) / 3 E I) = {:.6}", r.ratio);
        assert!((r.ratio - 1.0).abs() < 0.01);
    }

    #[test]
    fn cantilever_shell_strip() {
        let r = cantilever_shell(&CantileverCase::default()).unwrap();
        println!("shell cantilever strip: tip / (P L^3 / 3 E I) = {:.6} ({:+.3} %)", r.ratio, 100.0 * (r.ratio - 1.0));
        assert!((r.ratio - 1.0).abs() < 0.02);
        println!("shell strip: top-surface gauge at the root element / beam theory = {:.6}", r.gauge_ratio);
        println!("  faer static / theory {:.6}", r.reference_ratio);
        assert!((r.ratio / r.reference_ratio - 1.0).abs() < 1e-3);
        assert!((r.gauge_ratio - 1.0).abs() < 0.01);
    }

    #[test]
    fn quarter_plate_with_symmetry_planes_matches_full_plate() {
        // simply supported plate: quarter model (8 x 8 on 0.5 x 0.5) with symmetry planes
        let full = plate_static(&PlateCase { support: PlateSupport::Simple, ..PlateCase::default() }).unwrap();
        let mesh = PlateMesh { nx: 8, ny: 8, lx: 0.5, ly: 0.5, origin: [0.0; 3] };
        let mut b = ModelBuilder::new();
        b.add_material(plate_material());
        let s = b.add_shell_section(ShellSection {
            thickness: 0.01,
            integration_points: 3,
            material: "plate".into(),
            hourglass: Hourglass::Stiffness(0.05),
        });
        mesh.add_to(&mut b, s).unwrap();
        let mut m = b.build().unwrap();
        for n in 0..m.n_nodes() {
            m.fix(n, dof::RZ);
        }
        for j in 0..=8 {
            m.fix(mesh.node(0, j), dof::TRANS | dof::RX); // supported edge x = 0
            m.fix_symmetry(mesh.node(8, j), 0); // x = a/2
        }
        for i in 0..=8 {
            m.fix(mesh.node(i, 0), dof::TRANS | dof::RY); // supported edge y = 0
            m.fix_symmetry(mesh.node(i, 8), 1); // y = a/2
        }
        m.set_pressure_all(50.0);
        let u = implicit::static_solve(&m).unwrap();
        let d = 70e9 * 1e-6 / (12.0 * 0.91);
        let coeff = u[mesh.node(8, 8)].0.z.abs() * d / 50.0;
        println!("quarter plate with symmetry planes: {coeff:.7}, full plate {:.7}", full.reference_coeff);
        assert!((coeff / full.reference_coeff - 1.0).abs() < 1e-9);
    }
}
