//! Materials: linear elastic, J2 elastic-plastic with isotropic hardening, elastic fluid.
//!
//! Stress updates are small-strain increments in the element's co-rotational frame
//! (hypo-elastic, as in the Belytschko-Tsay shell: Hallquist 2006, LS-DYNA Theory
//! Manual, Sec. 7 "Belytschko-Tsay shell"). Two return maps are provided:
//!
//! * [`Material::plane_stress_update`]: plane-stress J2 return mapping of
//!   Simo & Taylor (1986), "A return mapping algorithm for plane stress
//!   elastoplasticity", IJNME 22, 649-670; as written in Simo & Hughes (1998),
//!   *Computational Inelasticity*, Sec. 3.4 (plane stress J2 flow theory): the trial
//!   stress is projected with `Xi(dgamma) = [C^-1 + dgamma P]^-1` and the consistency
//!   condition `0.5 sigma^T P sigma - sigma_y(eps_p)^2 / 3 = 0` is a scalar equation in
//!   `dgamma`, solved here in the equivalent form `phi - sqrt(2/3) sigma_y = 0`
//!   (`phi^2 = sigma^T P sigma`) by a safeguarded Newton iteration from the 3D
//!   radial-return estimate.
//! * [`Material::uniaxial_update`]: the one-dimensional radial return (Simo & Hughes
//!   1998, Sec. 1.4, Box 1.5) for beam fibres.

use std::slice;

use serde::{Deserialize, Serialize};

use crate::error::FeError;

/// Isotropic hardening law: yield stress as a function of equivalent plastic strain.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Hardening {
    /// `sigma_y = yield_stress + modulus * eps_p` (modulus 0: perfectly plastic).
    Linear {
        /// Initial yield stress (Pa).
        yield_stress: f64,
        /// Plastic hardening modulus d sigma_y / d eps_p (Pa).
        modulus: f64,
    },
    /// Piecewise-linear curve through `(plastic_strain[i], stress[i])`; the first point
    /// must have plastic strain 0; beyond the last point the last slope is extended.
    Piecewise {
        /// Equivalent plastic strain at each point, increasing, starting at 0.
        plastic_strain: Vec<f64>,
        /// Yield stress at each point (Pa).
        stress: Vec<f64>,
    },
    /// Power law (Swift): `sigma_y = k (eps0 + eps_p)^n`.
    Power {
        /// Strength coefficient (Pa).
        k: f64,
        /// Hardening exponent.
        n: f64,
        /// Strain offset so that `k eps0^n` is the initial yield stress.
        eps0: f64,
    },
}

impl Hardening {
    /// Yield stress and hardening slope at equivalent plastic strain `ep`.
    #[inline]
    pub fn eval(&self, ep: f64) -> (f64, f64) {
        match self {
            Hardening::Linear { yield_stress, modulus } => (yield_stress + modulus * ep, *modulus),
            Hardening::Piecewise { plastic_strain: e, stress: s } => {
                let n = e.len();
                if n == 1 {
                    return (s[0], 0.0);
                }
                // segment i: e[i] <= ep < e[i+1]; last segment extended
                let mut i = 0;
                while i + 2 < n && ep >= e[i + 1] {
                    i += 1;
                }
                let h = (s[i + 1] - s[i]) / (e[i + 1] - e[i]);
                (s[i] + h * (ep - e[i]), h)
            }
            Hardening::Power { k, n, eps0 } => {
                let b = eps0 + ep;
                let sy = k * b.powf(*n);
                (sy, n * sy / b)
            }
        }
    }

    /// Power law with the offset chosen so that the initial yield stress is `sigma_y0`.
    pub fn power_from_yield(k: f64, n: f64, sigma_y0: f64) -> Self {
        Hardening::Power { k, n, eps0: (sigma_y0 / k).powf(1.0 / n) }
    }

    fn validate(&self, name: &str) -> Result<(), FeError> {
        let bad = |why: &str| Err(FeError::BadMaterial { name: name.into(), why: why.into() });
        match self {
            Hardening::Linear { yield_stress, modulus } => {
                if !(*yield_stress > 0.0) || !modulus.is_finite() {
                    return bad("linear hardening needs yield_stress > 0 and a finite modulus");
                }
            }
            Hardening::Piecewise { plastic_strain, stress } => {
                if plastic_strain.is_empty() || plastic_strain.len() != stress.len() {
                    return bad("piecewise curve needs equal, non-empty plastic_strain and stress lists");
                }
                if plastic_strain[0] != 0.0 {
                    return bad("piecewise curve must start at plastic strain 0");
                }
                if plastic_strain.windows(2).any(|w| !(w[1] > w[0])) {
                    return bad("piecewise curve plastic strains must increase");
                }
                if stress.iter().any(|s| !(*s > 0.0)) {
                    return bad("piecewise curve stresses must be > 0");
                }
            }
            Hardening::Power { k, n, eps0 } => {
                if !(*k > 0.0 && *n >= 0.0 && *eps0 > 0.0) {
                    return bad("power law needs k > 0, n >= 0, eps0 > 0");
                }
            }
        }
        Ok(())
    }
}

/// Constitutive model of a [`Material`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum MaterialModel {
    /// Isotropic linear elastic.
    Elastic,
    /// J2 (von Mises) elastic-plastic with isotropic hardening.
    J2 {
        /// Hardening law.
        hardening: Hardening,
    },
    /// Elastic fluid for solids: pressure from volume change with bulk modulus
    /// `density * sound_speed^2`, no shear stiffness, optional linear viscosity.
    ElasticFluid {
        /// Sound speed c (m/s); bulk modulus K = rho c^2.
        sound_speed: f64,
        /// Dynamic viscosity (Pa s) acting on the deviatoric strain rate; 0 for none.
        viscosity: f64,
    },
}

/// A material: density, elastic constants and constitutive model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Name used by sections and case files.
    pub name: String,
    /// Mass density (kg/m^3).
    pub density: f64,
    /// Young's modulus (Pa); ignored by [`MaterialModel::ElasticFluid`].
    pub young: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Constitutive model.
    pub model: MaterialModel,
}

/// Names accepted by [`Material::preset`].
pub const PRESETS: &[&str] = &["al2024_t3", "al2024_t3_elastic", "steel", "water"];

impl Material {
    /// Isotropic linear elastic material.
    pub fn elastic(name: &str, density: f64, young: f64, poisson: f64) -> Self {
        Self { name: name.into(), density, young, poisson, model: MaterialModel::Elastic }
    }

    /// J2 elastic-plastic material.
    pub fn j2(name: &str, density: f64, young: f64, poisson: f64, hardening: Hardening) -> Self {
        Self { name: name.into(), density, young, poisson, model: MaterialModel::J2 { hardening } }
    }

    /// A named preset (see [`PRESETS`]); unknown names give [`FeError::UnknownMaterial`].
    ///
    /// * `al2024_t3`: E = 73.1 GPa, nu = 0.33, rho = 2780 kg/m^3, yield 345 MPa, linear
    ///   hardening to the ultimate 483 MPa at 18 % plastic strain (values marked \[R\] in
    ///   `shared/reference/README.md`; the straight line between yield and ultimate is a choice).
    /// * `al2024_t3_elastic`: the same, elastic.
    /// * `steel`: E = 210 GPa, nu = 0.3, rho = 7850 kg/m^3, elastic.
    /// * `water`: elastic fluid, rho = 1000 kg/m^3, c = 1480 m/s.
    pub fn preset(name: &str) -> Result<Self, FeError> {
        match name {
            "al2024_t3" => Ok(Self::j2(
                name,
                2780.0,
                73.1e9,
                0.33,
                Hardening::Linear { yield_stress: 345e6, modulus: (483e6 - 345e6) / 0.18 },
            )),
            "al2024_t3_elastic" => Ok(Self::elastic(name, 2780.0, 73.1e9, 0.33)),
            "steel" => Ok(Self::elastic(name, 7850.0, 210e9, 0.3)),
            "water" => Ok(Self {
                name: name.into(),
                density: 1000.0,
                young: 0.0,
                poisson: 0.0,
                model: MaterialModel::ElasticFluid { sound_speed: 1480.0, viscosity: 0.0 },
            }),
            _ => Err(FeError::UnknownMaterial { name: name.into(), known: PRESETS.join(", ") }),
        }
    }

    /// Check the parameters; errors name the material.
    pub fn validate(&self) -> Result<(), FeError> {
        let bad = |why: &str| Err(FeError::BadMaterial { name: self.name.clone(), why: why.into() });
        if !(self.density > 0.0 && self.density.is_finite()) {
            return bad("density must be > 0");
        }
        match &self.model {
            MaterialModel::ElasticFluid { sound_speed, viscosity } => {
                if !(*sound_speed > 0.0 && *viscosity >= 0.0) {
                    return bad("elastic fluid needs sound_speed > 0 and viscosity >= 0");
                }
            }
            m => {
                if !(self.young > 0.0 && self.young.is_finite()) {
                    return bad("Young's modulus must be > 0");
                }
                if !(self.poisson > -1.0 && self.poisson < 0.5) {
                    return bad("Poisson's ratio must be in (-1, 0.5)");
                }
                if let MaterialModel::J2 { hardening } = m {
                    hardening.validate(&self.name)?;
                }
            }
        }
        Ok(())
    }

    /// Shear modulus G = E / (2 (1 + nu)).
    #[inline]
    pub fn shear_modulus(&self) -> f64 {
        self.young / (2.0 * (1.0 + self.poisson))
    }

    /// Bulk modulus: E / (3 (1 - 2 nu)), or rho c^2 for the elastic fluid.
    pub fn bulk_modulus(&self) -> f64 {
        match &self.model {
            MaterialModel::ElasticFluid { sound_speed, .. } => self.density * sound_speed * sound_speed,
            _ => self.young / (3.0 * (1.0 - 2.0 * self.poisson)),
        }
    }

    /// Plane-stress wave speed sqrt(E / (rho (1 - nu^2))) (shell time step).
    pub fn plate_wave_speed(&self) -> f64 {
        (self.young / (self.density * (1.0 - self.poisson * self.poisson))).sqrt()
    }

    /// Bar wave speed sqrt(E / rho).
    pub fn bar_wave_speed(&self) -> f64 {
        (self.young / self.density).sqrt()
    }

    /// The hardening law, if elastic-plastic.
    pub fn hardening(&self) -> Option<&Hardening> {
        match &self.model {
            MaterialModel::J2 { hardening } => Some(hardening),
            _ => None,
        }
    }

    /// Plane-stress update of `sig = [s_xx, s_yy, s_xy]` and equivalent plastic strain
    /// `ep` for the strain increment `de = [de_xx, de_yy, dgamma_xy]` (engineering shear).
    ///
    /// Elastic: `sig += C de` with the plane-stress C. J2: the closest-point return of
    /// Simo & Taylor (1986) / Simo & Hughes (1998) Sec. 3.4, see the module docs. In the
    /// eigenbasis shared by C and P the projected stress is
    /// `(s11+s22) = (s11+s22)_tr / (1 + E dg / (3 (1 - nu)))`,
    /// `(s22-s11) = (s22-s11)_tr / (1 + 2 G dg)`, `s12 = s12_tr / (1 + 2 G dg)`, and
    /// `eps_p += dg sqrt(2/3) sqrt(sigma^T P sigma)`.
    ///
    /// Returns the plastic dissipation of the increment per unit volume,
    /// `(sigma_old + sigma_new) / 2 . d eps_p` with `d eps_p = C^-1 (sigma_trial - sigma_new)`:
    /// the stress work of the increment (trapezoidal) less the change of the elastic
    /// energy `sigma . C^-1 sigma / 2`; 0 for an elastic increment.
    #[inline]
    pub fn plane_stress_update(&self, sig: &mut [f64; 3], ep: &mut f64, de: [f64; 3]) -> f64 {
        self.plane_stress_update_k(&self.constants(), sig, ep, de)
    }

    /// Elastic constants used by the updates (precompute once per section).
    pub fn constants(&self) -> ElasticConst {
        let e = self.young;
        let nu = self.poisson;
        let c11 = e / (1.0 - nu * nu);
        ElasticConst {
            c11,
            c12: nu * c11,
            g: 0.5 * e / (1.0 + nu),
            ce: e / (3.0 * (1.0 - nu)),
            b_sum: (1.0 - nu) / (4.0 * e),
            b_dif: (1.0 + nu) / (4.0 * e),
        }
    }

    /// [`Material::plane_stress_update`] with precomputed constants.
    #[inline]
    pub fn plane_stress_update_k(&self, k: &ElasticConst, sig: &mut [f64; 3], ep: &mut f64, de: [f64; 3]) -> f64 {
        let mut guess = 0.0;
        self.plane_stress_update_g(k, sig, ep, de, &mut guess)
    }

    /// [`Material::plane_stress_update_k`] with a stored plastic multiplier: `guess`
    /// (the previous `dgamma` of this point, 0 if none) starts the Newton iteration and
    /// receives the new value.
    #[inline]
    pub fn plane_stress_update_g(
        &self,
        k: &ElasticConst,
        sig: &mut [f64; 3],
        ep: &mut f64,
        de: [f64; 3],
        guess: &mut f64,
    ) -> f64 {
        let mut diss = [0.0];
        let (sig, ep, guess) = (slice::from_mut(sig), slice::from_mut(ep), slice::from_mut(guess));
        self.plane_stress_update_points::<1>(k, sig, ep, &[de], guess, &mut diss);
        diss[0]
    }

    /// [`Material::plane_stress_update_g`] of up to `N` points at once (those through a
    /// shell or a plate strip): point i's stress `sig[i]`, plastic strain `ep[i]`,
    /// increment `de[i]` and multiplier `guess[i]`, its dissipation into `diss[i]`. The
    /// J2 return iterates the points in lockstep: they are independent, so that their
    /// divisions and roots overlap instead of each waiting for the last; each point goes
    /// through the same operations as alone, to the same bits.
    #[inline]
    pub(crate) fn plane_stress_update_points<const N: usize>(
        &self,
        k: &ElasticConst,
        sig: &mut [[f64; 3]],
        ep: &mut [f64],
        de: &[[f64; 3]],
        guess: &mut [f64],
        diss: &mut [f64],
    ) {
        let mut trial = [[0.0; 3]; N];
        for (t, (s, d)) in trial.iter_mut().zip(sig.iter().zip(de)) {
            *t = [s[0] + k.c11 * d[0] + k.c12 * d[1], s[1] + k.c12 * d[0] + k.c11 * d[1], s[2] + k.g * d[2]];
        }
        let t = &trial[..sig.len()];
        match &self.model {
            // the curve as a closure: the linear law inlines into the iteration
            MaterialModel::J2 { hardening: Hardening::Linear { yield_stress, modulus } } => {
                let (y, h) = (*yield_stress, *modulus);
                plane_stress_return::<N>(k, t, sig, ep, guess, diss, |e| (y + h * e, h))
            }
            MaterialModel::J2 { hardening } => {
                plane_stress_return::<N>(k, t, sig, ep, guess, diss, |e| hardening.eval(e))
            }
            _ => {
                sig.copy_from_slice(t);
                diss.fill(0.0);
            }
        }
    }

    /// Uniaxial fibre update: `sig += E de`, with the radial return of Simo & Hughes
    /// (1998) Sec. 1.4 for J2 (`|sig| - sigma_y(ep) <= 0` enforced by a scalar Newton
    /// iteration on the plastic increment). Returns the plastic dissipation density
    /// `(sigma_old + sigma_new) / 2 d eps_p`, 0 for an elastic increment.
    #[inline]
    pub fn uniaxial_update(&self, sig: &mut f64, ep: &mut f64, de: f64) -> f64 {
        let e = self.young;
        let t = *sig + e * de;
        let hard = match &self.model {
            MaterialModel::J2 { hardening } => hardening,
            _ => {
                *sig = t;
                return 0.0;
            }
        };
        let (sy, _) = hard.eval(*ep);
        let at = t.abs();
        if at <= sy {
            *sig = t;
            return 0.0;
        }
        // solve at - e d - sy(ep + d) = 0 on [0, (at - sy)/e]
        let (mut lo, mut hi) = (0.0, (at - sy) / e);
        let mut d = hi;
        for _ in 0..100 {
            let (s, h) = hard.eval(*ep + d);
            let r = at - e * d - s;
            if r > 0.0 {
                lo = d;
            } else {
                hi = d;
            }
            if r.abs() <= 1e-15 * sy || hi - lo <= 1e-16 * hi {
                break;
            }
            let mut next = d + r / (e + h);
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            if next == d {
                break;
            }
            d = next;
        }
        let old = *sig;
        *sig = t.signum() * (at - e * d);
        *ep += d;
        // d eps_p = (t - sig) / E = sign(t) d
        0.5 * (old + *sig) * t.signum() * d
    }
}

/// The plane-stress J2 return of [`Material::plane_stress_update_points`] from the trial
/// stresses `t` (see the module docs), for the hardening `curve(eps_p) = (sigma_y, H)`:
/// one [`Newton`] step of every point still iterating, 100 at most for each, as alone.
#[inline(always)]
fn plane_stress_return<const N: usize>(
    k: &ElasticConst,
    t: &[[f64; 3]],
    sig: &mut [[f64; 3]],
    ep: &mut [f64],
    guess: &mut [f64],
    diss: &mut [f64],
    curve: impl Fn(f64) -> (f64, f64),
) {
    let mut newton = [None; N];
    for i in 0..t.len() {
        newton[i] = Newton::start(k, t[i], ep[i], guess[i], &curve);
        if newton[i].is_none() {
            sig[i] = t[i];
            diss[i] = 0.0;
        }
    }
    for _ in 0..100 {
        let mut busy = false;
        for n in newton.iter_mut().flatten().filter(|n| n.last.is_none()) {
            n.step(k, &curve);
            busy |= n.last.is_none();
        }
        if !busy {
            break;
        }
    }
    for (i, n) in newton[..t.len()].iter().enumerate() {
        if let Some(n) = n {
            diss[i] = n.finish(k, t[i], &mut sig[i], &mut ep[i], &mut guess[i], &curve);
        }
    }
}

/// `sqrt(2/3)`.
#[inline(always)]
fn s23() -> f64 {
    (2.0f64 / 3.0).sqrt()
}

/// The Newton iteration of one point's plane-stress return (the module docs), on the
/// multiplier `dg` in its bracket `[lo, hi]`.
#[derive(Clone, Copy)]
struct Newton {
    /// `(s11 + s22)^2 / 6` of the trial stress.
    a16: f64,
    /// `(s22 - s11)^2 / 2 + 2 s12^2` of the trial stress.
    a23: f64,
    /// Plastic strain before the increment.
    ep0: f64,
    /// Yield stress at `ep0`.
    sy: f64,
    dg: f64,
    lo: f64,
    hi: f64,
    /// phi and the projection factors `[r1, r2]` at the accepted `dg`, once converged.
    last: Option<(f64, [f64; 2])>,
}

impl Newton {
    /// The iteration of trial stress `t` at plastic strain `ep`, from the last multiplier
    /// `guess` of the point (0: none); `None` if `t` is inside the yield surface.
    #[inline(always)]
    fn start(k: &ElasticConst, t: [f64; 3], ep: f64, guess: f64, curve: impl Fn(f64) -> (f64, f64)) -> Option<Self> {
        let seq2 = t[0] * t[0] - t[0] * t[1] + t[1] * t[1] + 3.0 * t[2] * t[2];
        let (sy, h0) = curve(ep);
        if seq2 <= sy * sy {
            return None;
        }
        let a16 = (t[0] + t[1]) * (t[0] + t[1]) / 6.0;
        let a23 = 0.5 * (t[1] - t[0]) * (t[1] - t[0]) + 2.0 * t[2] * t[2];
        // start: the last multiplier of this point, else the radial return of the 3D
        // problem, d eps_p ~ (q_tr - sigma_y) / (3 G + H), dg = 1.5 d eps_p / sigma_y
        let dg = if guess > 0.0 {
            guess
        } else {
            let dep0 = (seq2.sqrt() - sy) / (3.0 * k.g + h0.max(0.0));
            1.5 * dep0 / curve(ep + dep0).0
        };
        Some(Self { a16, a23, ep0: ep, sy, dg, lo: 0.0, hi: f64::INFINITY, last: None })
    }

    /// Residual f(dg), its derivative, phi, d phi / d dg and the projection factors
    /// `r1 = 1 / (1 + ce dg)`, `r2 = 1 / (1 + 2 G dg)`.
    #[inline(always)]
    fn eval(&self, k: &ElasticConst, curve: impl Fn(f64) -> (f64, f64), dg: f64) -> (f64, f64, f64, f64, [f64; 2]) {
        let (g, ce) = (k.g, k.ce);
        let r = [1.0 / (1.0 + ce * dg), 1.0 / (1.0 + 2.0 * g * dg)];
        let p1 = self.a16 * r[0] * r[0];
        let p2 = self.a23 * r[1] * r[1];
        let dphi2 = -2.0 * ce * p1 * r[0] - 4.0 * g * p2 * r[1];
        let phi2 = p1 + p2;
        // 1 / phi2 beside the root rather than a division by phi after it
        let (phi, inv_phi2) = (phi2.sqrt(), 1.0 / phi2);
        let (syn, h) = curve(self.ep0 + s23() * dg * phi);
        // residual in stress form, phi - sqrt(2/3) sigma_y: same root as
        // 0.5 phi^2 - sigma_y^2 / 3, closer to linear in dg
        let dphi = 0.5 * dphi2 * phi * inv_phi2;
        let f = phi - s23() * syn;
        let df = dphi - (2.0 / 3.0) * h * (phi + dg * dphi);
        (f, df, phi, dphi, r)
    }

    /// One step of the safeguarded Newton iteration on `[lo, hi]`, `f(lo) > 0 > f(hi)`
    /// (Simo & Hughes 1998 Sec. 3.4: f is decreasing in dg; convex for linear
    /// hardening); sets `last` once converged.
    #[inline(always)]
    fn step(&mut self, k: &ElasticConst, curve: impl Fn(f64) -> (f64, f64)) {
        let dg = self.dg;
        let (f, df, phi, dphi, r) = self.eval(k, curve, dg);
        if f > 0.0 {
            self.lo = dg;
        } else {
            self.hi = dg;
        }
        let (lo, hi) = (self.lo, self.hi);
        let mut next = if df < 0.0 { dg - f / df } else { f64::NAN };
        if !(next > lo && next < hi) {
            next = if hi.is_finite() { 0.5 * (lo + hi) } else { 2.0 * dg.max(1e-300) };
        }
        if f.abs() <= 1e-16 * self.sy {
            self.last = Some((phi, r));
            return;
        }
        let d = next - dg;
        self.dg = next;
        if d.abs() <= 1e-6 * dg && next > lo && next < hi {
            // quadratic convergence: the error of `next` is about the square of this
            // correction (below 1e-12 relative); accept it without another residual,
            // phi and r to first order in d (their error is of the same order)
            let [r1, r2] = r;
            self.last = Some((phi + dphi * d, [r1 - k.ce * r1 * r1 * d, r2 - 2.0 * k.g * r2 * r2 * d]));
        }
    }

    /// The projected stress of trial stress `t` into `sig`, the plastic strain into `ep`
    /// and the multiplier into `guess` (phi and r evaluated at `dg` if the iteration
    /// did not converge); returns the plastic dissipation density.
    #[inline(always)]
    fn finish(
        &self,
        k: &ElasticConst,
        t: [f64; 3],
        sig: &mut [f64; 3],
        ep: &mut f64,
        guess: &mut f64,
        curve: impl Fn(f64) -> (f64, f64),
    ) -> f64 {
        let (phi, [r1, r2]) = self.last.unwrap_or_else(|| {
            let (_, _, phi, _, r) = self.eval(k, curve, self.dg);
            (phi, r)
        });
        *guess = self.dg;
        let epn = self.ep0 + s23() * self.dg * phi;
        let sum = (t[0] + t[1]) * r1;
        let dif = (t[1] - t[0]) * r2;
        let new = [0.5 * (sum - dif), 0.5 * (sum + dif), t[2] * r2];
        let old = *sig;
        *sig = new;
        *ep = epn;
        k.energy_product(
            [old[0] + new[0], old[1] + new[1], old[2] + new[2]],
            [t[0] - new[0], t[1] - new[1], t[2] - new[2]],
        )
    }
}

/// Plane-stress elastic constants of a material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElasticConst {
    /// E / (1 - nu^2).
    pub c11: f64,
    /// nu E / (1 - nu^2).
    pub c12: f64,
    /// Shear modulus.
    pub g: f64,
    /// E / (3 (1 - nu)): eigenvalue product of the pressure mode in the return map.
    pub ce: f64,
    /// (1 - nu) / (4 E): [`ElasticConst::energy_product`] on `(s_xx + s_yy)`.
    pub b_sum: f64,
    /// (1 + nu) / (4 E): the same on `(s_yy - s_xx)` and `2 s_xy`.
    pub b_dif: f64,
}

impl ElasticConst {
    /// `x . C^-1 y / 2` for plane stresses x, y `[s_xx, s_yy, s_xy]`, in the eigenbasis of
    /// C: `(1 - nu)/(4 E) S_x S_y + (1 + nu)/(4 E) (D_x D_y + 4 T_x T_y)` with
    /// `S = s_xx + s_yy`, `D = s_yy - s_xx`, `T = s_xy`.
    #[inline]
    pub fn energy_product(&self, x: [f64; 3], y: [f64; 3]) -> f64 {
        self.b_sum * (x[0] + x[1]) * (y[0] + y[1]) + self.b_dif * ((x[1] - x[0]) * (y[1] - y[0]) + 4.0 * x[2] * y[2])
    }
    /// Elastic energy density `sigma . C^-1 sigma / 2` of a plane stress.
    #[inline]
    pub fn energy_density(&self, s: [f64; 3]) -> f64 {
        self.energy_product(s, s)
    }
}

/// Von Mises equivalent of a plane stress `[s_xx, s_yy, s_xy]`.
#[inline]
pub fn von_mises_plane(s: [f64; 3]) -> f64 {
    (s[0] * s[0] - s[0] * s[1] + s[1] * s[1] + 3.0 * s[2] * s[2]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn al() -> Material {
        Material::preset("al2024_t3").unwrap()
    }

    #[test]
    fn presets_and_unknown() {
        for p in PRESETS {
            Material::preset(p).unwrap().validate().unwrap();
        }
        let e = Material::preset("unobtainium").unwrap_err();
        assert!(e.to_string().contains("unobtainium"));
    }

    #[test]
    fn plane_stress_return_is_consistent() {
        let m = al();
        let h = m.hardening().unwrap().clone();
        let mut s = [0.0; 3];
        let mut ep = 0.0;
        for k in 0..200 {
            let de = [1e-4, -0.3e-4, 0.5e-4 * ((k as f64) * 0.1).sin()];
            m.plane_stress_update(&mut s, &mut ep, de);
            let (sy, _) = h.eval(ep);
            let q = von_mises_plane(s);
            assert!(q <= sy * (1.0 + 1e-12), "{q} {sy}");
            if ep > 0.0 {
                assert!((q - sy).abs() < 1e-9 * sy || q < sy);
            }
        }
        assert!(ep > 0.005);
    }

    #[test]
    fn piecewise_and_power_curves() {
        let h = Hardening::Piecewise { plastic_strain: vec![0.0, 0.1, 0.2], stress: vec![100.0, 200.0, 250.0] };
        assert_eq!(h.eval(0.05), (150.0, 1000.0));
        assert_eq!(h.eval(0.3), (300.0, 500.0));
        let p = Hardening::power_from_yield(500e6, 0.2, 300e6);
        assert!((p.eval(0.0).0 - 300e6).abs() < 1e-3);
    }

    #[test]
    fn uniaxial_return_follows_curve() {
        let m = al();
        let h = m.hardening().unwrap().clone();
        let (mut s, mut ep) = (0.0, 0.0);
        for _ in 0..100 {
            m.uniaxial_update(&mut s, &mut ep, 1e-4);
        }
        assert!((s - h.eval(ep).0).abs() < 1e-6 * s);
        // unload elastically
        let s0 = s;
        m.uniaxial_update(&mut s, &mut ep, -1e-3);
        assert!((s - (s0 - m.young * 1e-3)).abs() < 1e-6);
    }
}
