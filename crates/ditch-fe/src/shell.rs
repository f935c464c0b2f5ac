//! Belytschko-Tsay 4-node shell: one in-plane integration point, Gauss points through
//! the thickness, co-rotational frame, hourglass control.
//!
//! Formulation (Belytschko, Lin & Tsay 1984, "Explicit algorithms for the nonlinear
//! dynamics of shells", CMAME 42, 225-251, Sec. 2-4; Hallquist 2006, LS-DYNA Theory
//! Manual, Sec. 7 "Belytschko-Tsay shell"):
//!
//! * local frame: `e3 = (r31 x r42) / |r31 x r42|`, `e1` the in-plane part of
//!   `x2 + x3 - x1 - x4` (our choice: symmetric in the nodes, unlike the `r21` of the
//!   paper), `e2 = e3 x e1`;
//! * one-point `B`: `B1 = [y24, y31, y42, y13] / (2A)`, `B2 = [x42, x13, x24, x31] / (2A)`;
//! * Mindlin velocity strains at depth z: `d_xx = B1 vx + z B1 thy`,
//!   `d_yy = B2 vy - z B2 thx`, `2 d_xy = B1 vy + B2 vx + z (B2 thy - B1 thx)`,
//!   `2 d_xz = B1 vz + N thy`, `2 d_yz = B2 vz - N thx` (N = 1/4);
//! * nodal forces from the resultants `N = int sigma dz`, `M = int z sigma dz`,
//!   `Q = kappa int tau dz` by virtual power;
//! * hourglass: `gamma_I = h_I - (h . x) B1_I - (h . y) B2_I`, `h = (1, -1, 1, -1)`,
//!   generalised hourglass rates `q = gamma . v` for the two membrane, the transverse
//!   and the two rotational modes, with the stiffness scalings of BL&T 1984 Sec. 4:
//!   membrane `E t A B.B / 8`, transverse `kappa G t^3 B.B / 12`, rotation
//!   `E t^3 A B.B / 192`, times a user coefficient; the viscous variant uses
//!   `coef * 2 sqrt(k m)` (a fraction of critical damping of the mode, our scaling).
//!
//! Rates are evaluated on the mid-step configuration `x - dt/2 v` (Hughes & Winget
//! 1980 incrementally objective midpoint rule), which makes a rigid rotation strain-free
//! to round-off; forces use the current configuration. Thickness is kept constant
//! and there is no warping correction (flat or gently curved panels).

use ditch_math::DVec3;
use serde::{Deserialize, Serialize};

use crate::material::{ElasticConst, Material};

/// Maximum number of through-thickness integration points.
pub const MAX_IP: usize = 5;

/// Hourglass control of shells and solids.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Hourglass {
    /// Stiffness form (incremental hourglass stresses), coefficient typically 0.01-0.1.
    Stiffness(f64),
    /// Viscous form, coefficient = fraction of critical damping of each mode.
    Viscous(f64),
}

impl Default for Hourglass {
    fn default() -> Self {
        Hourglass::Stiffness(0.05)
    }
}

/// Gauss-Legendre points and weights on [-1, 1] for n = 1..=5.
pub fn gauss(n: usize) -> (&'static [f64], &'static [f64]) {
    match n {
        1 => (&[0.0], &[2.0]),
        2 => (&[-0.577_350_269_189_625_8, 0.577_350_269_189_625_8], &[1.0, 1.0]),
        3 => (&[-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4], &[5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0]),
        4 => (
            &[-0.861_136_311_594_052_6, -0.339_981_043_584_856_3, 0.339_981_043_584_856_3, 0.861_136_311_594_052_6],
            &[0.347_854_845_137_453_9, 0.652_145_154_862_546_1, 0.652_145_154_862_546_1, 0.347_854_845_137_453_9],
        ),
        _ => (
            &[-0.906_179_845_938_664, -0.538_469_310_105_683_1, 0.0, 0.538_469_310_105_683_1, 0.906_179_845_938_664],
            &[
                0.236_926_885_056_189_1,
                0.478_628_670_499_366_5,
                0.568_888_888_888_888_9,
                0.478_628_670_499_366_5,
                0.236_926_885_056_189_1,
            ],
        ),
    }
}

/// Precomputed section data used by the kernel.
#[derive(Clone, Debug)]
pub(crate) struct ShellConst {
    pub t: f64,
    pub nip: usize,
    pub z: [f64; MAX_IP],
    pub wz: [f64; MAX_IP],
    pub k: ElasticConst,
    pub young: f64,
    pub rho: f64,
    pub shear_factor: f64,
    pub c_wave: f64,
    pub hg: Hourglass,
}

impl ShellConst {
    pub fn new(t: f64, nip: usize, mat: &Material, hg: Hourglass) -> Self {
        let (p, w) = gauss(nip);
        let mut z = [0.0; MAX_IP];
        let mut wz = [0.0; MAX_IP];
        for i in 0..nip {
            z[i] = 0.5 * t * p[i];
            wz[i] = 0.5 * t * w[i];
        }
        Self {
            t,
            nip,
            z,
            wz,
            k: mat.constants(),
            young: mat.young,
            rho: mat.density,
            shear_factor: 5.0 / 6.0,
            c_wave: mat.plate_wave_speed(),
            hg,
        }
    }
}

/// Local geometry of a quad.
#[derive(Clone, Copy, Debug)]
pub(crate) struct QuadGeom {
    pub e: [DVec3; 3],
    pub xl: [f64; 4],
    pub yl: [f64; 4],
    pub area: f64,
    pub b1: [f64; 4],
    pub b2: [f64; 4],
    /// A triangle stored as a quad with nodes 3 = 4.
    pub tri: bool,
}

/// Frame, local coordinates, area and B of a quad; `None` if degenerate, non-convex
/// or folded (a corner Jacobian <= 0).
#[inline(always)]
pub(crate) fn quad_geom(x: &[DVec3; 4]) -> Option<QuadGeom> {
    let r31 = x[2] - x[0];
    let r42 = x[3] - x[1];
    let n = r31.cross(r42);
    let nn = n.length();
    let scale = r31.length_squared().max(r42.length_squared());
    if !(nn > 1e-12 * scale) {
        return None;
    }
    let e3 = n / nn;
    let s = x[1] + x[2] - x[0] - x[3];
    let s = s - e3 * s.dot(e3);
    let sl = s.length();
    if !(sl > 0.0) {
        return None;
    }
    let e1 = s / sl;
    let e2 = e3.cross(e1);
    let c = (x[0] + x[1] + x[2] + x[3]) * 0.25;
    let mut xl = [0.0; 4];
    let mut yl = [0.0; 4];
    for i in 0..4 {
        let d = x[i] - c;
        xl[i] = e1.dot(d);
        yl[i] = e2.dot(d);
    }
    let area = 0.5 * ((xl[2] - xl[0]) * (yl[3] - yl[1]) - (xl[3] - xl[1]) * (yl[2] - yl[0]));
    let tri = x[2] == x[3];
    // corner Jacobians (a triangle: those at nodes 1 and 2 and its area)
    for i in 0..if tri { 2 } else { 4 } {
        let a = (i + 1) % 4;
        let b = (i + 3) % 4;
        let j = (xl[a] - xl[i]) * (yl[b] - yl[i]) - (yl[a] - yl[i]) * (xl[b] - xl[i]);
        if !(j > 1e-10 * area) {
            return None;
        }
    }
    let inv = 1.0 / (2.0 * area);
    let b1 = [(yl[1] - yl[3]) * inv, (yl[2] - yl[0]) * inv, (yl[3] - yl[1]) * inv, (yl[0] - yl[2]) * inv];
    let b2 = [(xl[3] - xl[1]) * inv, (xl[0] - xl[2]) * inv, (xl[1] - xl[3]) * inv, (xl[2] - xl[0]) * inv];
    Some(QuadGeom { e: [e1, e2, e3], xl, yl, area, b1, b2, tri })
}

/// Hourglass shape vector `gamma_I = h_I - (h . x) B1_I - (h . y) B2_I` (BL&T 1984,
/// Sec. 4) and `B.B = sum_I B1_I^2 + B2_I^2`.
#[inline]
pub(crate) fn hourglass_gamma(g: &QuadGeom) -> ([f64; 4], f64) {
    let h = [1.0, -1.0, 1.0, -1.0];
    let hx: f64 = (0..4).map(|i| h[i] * g.xl[i]).sum();
    let hy: f64 = (0..4).map(|i| h[i] * g.yl[i]).sum();
    let mut gam = [0.0; 4];
    let mut bb = 0.0;
    for i in 0..4 {
        gam[i] = h[i] - hx * g.b1[i] - hy * g.b2[i];
        bb += g.b1[i] * g.b1[i] + g.b2[i] * g.b2[i];
    }
    (gam, bb)
}

/// The state of a shell, what its kernel carries from one pass to the next (one block
/// per shell: its pass reads and writes it alone).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ShellState {
    /// In-plane stress [s_xx, s_yy, s_xy] at each thickness point (local frame).
    pub sig: [[f64; 3]; MAX_IP],
    /// Equivalent plastic strain at each thickness point.
    pub ep: [f64; MAX_IP],
    /// Transverse shear stresses [t_xz, t_yz] (uniform through the thickness).
    pub tau: [f64; 2],
    /// Hourglass generalised stresses: membrane x, y; transverse; rotation x, y.
    pub hg: [f64; 5],
    /// Accumulated mid-surface strain [e_xx, e_yy, g_xy] and curvature [k_xx, k_yy, 2 k_xy]
    /// (sums of the co-rotational increments; the strain at depth z is `e + z k`).
    pub strain: [f64; 6],
    /// Last plastic multiplier of each thickness point (Newton start).
    pub dg: [f64; MAX_IP],
}

/// Output of one shell evaluation.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ShellOut {
    pub f: [DVec3; 4],
    pub m: [DVec3; 4],
    pub de_int: f64,
    pub de_pl: f64,
    pub de_hg: f64,
    pub dt: f64,
    pub area: f64,
    pub normal: DVec3,
}

/// Internal nodal forces and moments of one Belytschko-Tsay shell.
///
/// `x`: current positions; `dt`: the step that moved the nodes from `x - dt v` to `x`
/// (0 at the first call: no stress update); `v`, `w`: nodal translational and
/// angular velocities over that step. Updates the state and writes the forces
/// (internal, i.e. resisting: acceleration = (f_ext - f) / m) into `out`, in place (a
/// returned value was copied into the pass's buffer). `false`, state and `out`
/// untouched, if the element is degenerate or inverted.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn bt_shell(
    x: &[DVec3; 4],
    v: &[DVec3; 4],
    w: &[DVec3; 4],
    dt: f64,
    sc: &ShellConst,
    mat: &Material,
    st: &mut ShellState,
    out: &mut ShellOut,
) -> bool {
    let Some(gc) = quad_geom(x) else { return false };
    if dt > 0.0 {
        // mid-step geometry for the rates
        let h = 0.5 * dt;
        let xm = [x[0] - v[0] * h, x[1] - v[1] * h, x[2] - v[2] * h, x[3] - v[3] * h];
        let Some(gm) = quad_geom(&xm) else { return false };
        bt_core(x, &gc, Some(&gm), v, w, dt, sc, mat, st, out);
    } else {
        bt_core(x, &gc, None, v, w, dt, sc, mat, st, out);
    }
    true
}

/// The kernel on given current (`gc`) and rate (`gm`) geometries, into `out`; `gm =
/// None`: no stress update.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn bt_core(
    x: &[DVec3; 4],
    gc: &QuadGeom,
    gm: Option<&QuadGeom>,
    v: &[DVec3; 4],
    w: &[DVec3; 4],
    dt: f64,
    sc: &ShellConst,
    mat: &Material,
    st: &mut ShellState,
    out: &mut ShellOut,
) {
    let gc = *gc;
    // centre values of the shape functions: 1/4 each, or 1/3 for a triangle (node 3 twice)
    let nw = if gc.tri { [1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0] } else { [0.25; 4] };
    (out.area, out.normal) = (gc.area, gc.e[2]);
    (out.de_int, out.de_pl, out.de_hg) = (0.0, 0.0, 0.0);
    let (gam, bb) = hourglass_gamma(&gc);
    let t = sc.t;
    let a = gc.area;
    let g = sc.k.g;
    let mut lmax2: f64 = 0.0;
    for i in 0..4 {
        lmax2 = lmax2.max((x[(i + 1) % 4] - x[i]).length_squared());
    }
    // the one-point linear triangle locks in transverse shear; its shear stiffness is
    // reduced by t^2 / (t^2 + alpha h^2) (Lyly, Stenberg & Vihinen 1993, Comput. Mech.
    // 11, 423-437, stabilisation; alpha = 1, h the longest side): our choice, measured
    // +5 % on a 2 x 16 x 16 clamped plate; not a verified element for bending
    let ks = if gc.tri { sc.shear_factor * t * t / (t * t + 1.0 * lmax2) } else { sc.shear_factor };
    let c_m = sc.young * t * a * bb / 8.0;
    let c_w = ks * g * t * t * t * bb / 12.0;
    let c_t = sc.young * t * t * t * a * bb / 192.0;
    let mut qv = [0.0; 5];
    if let Some(gm) = gm {
        let (gamm, _) = hourglass_gamma(gm);
        let [e1, e2, e3] = gm.e;
        let (mut dxx, mut dyy, mut gxy, mut kxx, mut kyy, mut kxy, mut gxz, mut gyz) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let (mut swx, mut swy) = (0.0, 0.0); // N-weighted sums of the rotation rates
        for i in 0..4 {
            let (vx, vy, vz) = (e1.dot(v[i]), e2.dot(v[i]), e3.dot(v[i]));
            let (wx, wy) = (e1.dot(w[i]), e2.dot(w[i]));
            let (b1, b2) = (gm.b1[i], gm.b2[i]);
            dxx += b1 * vx;
            dyy += b2 * vy;
            gxy += b1 * vy + b2 * vx;
            kxx += b1 * wy;
            kyy -= b2 * wx;
            kxy += b2 * wy - b1 * wx;
            gxz += b1 * vz;
            gyz += b2 * vz;
            swx += nw[i] * wx;
            swy += nw[i] * wy;
            // hourglass rates on the mid-step geometry
            qv[0] += gamm[i] * vx;
            qv[1] += gamm[i] * vy;
            qv[2] += gamm[i] * vz;
            qv[3] += gamm[i] * wx;
            qv[4] += gamm[i] * wy;
        }
        gxz += swy;
        gyz -= swx;
        if gc.tri {
            qv = [0.0; 5]; // a triangle has no hourglass modes
        }
        for (acc, r) in st.strain.iter_mut().zip([dxx, dyy, gxy, kxx, kyy, kxy]) {
            *acc += dt * r;
        }
        // through-thickness stress update (all points at once) and plastic dissipation
        let nip = sc.nip;
        let mut de = [[0.0; 3]; MAX_IP];
        for k in 0..nip {
            let z = sc.z[k];
            de[k] = [dt * (dxx + z * kxx), dt * (dyy + z * kyy), dt * (gxy + z * kxy)];
        }
        let mut old = [[0.0; 3]; MAX_IP];
        old[..nip].copy_from_slice(&st.sig[..nip]);
        let mut dp = [0.0; MAX_IP];
        mat.plane_stress_update_points::<MAX_IP>(
            &sc.k,
            &mut st.sig[..nip],
            &mut st.ep[..nip],
            &de[..nip],
            &mut st.dg[..nip],
            &mut dp[..nip],
        );
        let (mut de_int, mut de_pl) = (0.0, 0.0);
        for k in 0..nip {
            let (old, s, de) = (old[k], st.sig[k], de[k]);
            de_int += sc.wz[k] * 0.5 * ((old[0] + s[0]) * de[0] + (old[1] + s[1]) * de[1] + (old[2] + s[2]) * de[2]);
            de_pl += sc.wz[k] * dp[k];
        }
        out.de_pl = de_pl * gm.area;
        let told = st.tau;
        st.tau[0] += ks * g * dt * gxz;
        st.tau[1] += ks * g * dt * gyz;
        de_int += t * 0.5 * dt * ((told[0] + st.tau[0]) * gxz + (told[1] + st.tau[1]) * gyz);
        out.de_int = de_int * gm.area;
        // hourglass
        match sc.hg {
            Hourglass::Stiffness(r) => {
                let c = [c_m, c_m, c_w, c_t, c_t];
                let mut de = 0.0;
                for j in 0..5 {
                    let old = st.hg[j];
                    st.hg[j] += r * c[j] * dt * qv[j];
                    de += 0.5 * (old + st.hg[j]) * qv[j] * dt;
                }
                out.de_hg = de;
            }
            Hourglass::Viscous(r) => {
                let mn = sc.rho * t * a * 0.25;
                let jn = mn * (t * t / 12.0 + a / 8.0);
                let c = [
                    2.0 * (c_m * mn).sqrt(),
                    2.0 * (c_m * mn).sqrt(),
                    2.0 * (c_w * mn).sqrt(),
                    2.0 * (c_t * jn).sqrt(),
                    2.0 * (c_t * jn).sqrt(),
                ];
                let mut de = 0.0;
                for j in 0..5 {
                    st.hg[j] = r * c[j] * qv[j];
                    de += st.hg[j] * qv[j] * dt;
                }
                out.de_hg = de;
            }
        }
    }
    // resultants
    let (mut n, mut mm) = ([0.0; 3], [0.0; 3]);
    for k in 0..sc.nip {
        let s = st.sig[k];
        let wz = sc.wz[k];
        let zw = wz * sc.z[k];
        n[0] += wz * s[0];
        n[1] += wz * s[1];
        n[2] += wz * s[2];
        mm[0] += zw * s[0];
        mm[1] += zw * s[1];
        mm[2] += zw * s[2];
    }
    let qx = t * st.tau[0];
    let qy = t * st.tau[1];
    let [e1, e2, e3] = gc.e;
    let hq = st.hg;
    for i in 0..4 {
        let (b1, b2) = (gc.b1[i], gc.b2[i]);
        let fx = a * (b1 * n[0] + b2 * n[2]) + gam[i] * hq[0];
        let fy = a * (b2 * n[1] + b1 * n[2]) + gam[i] * hq[1];
        let fz = a * (b1 * qx + b2 * qy) + gam[i] * hq[2];
        let mx = a * (-b2 * mm[1] - b1 * mm[2] - nw[i] * qy) + gam[i] * hq[3];
        let my = a * (b1 * mm[0] + b2 * mm[2] + nw[i] * qx) + gam[i] * hq[4];
        out.f[i] = e1 * fx + e2 * fy + e3 * fz;
        out.m[i] = e1 * mx + e2 * my;
    }
    // stable step: characteristic length = area / longest side (Hallquist 2006, Sec. 7)
    // triangle: 2 A / longest side (its smallest altitude)
    out.dt = if gc.tri { 2.0 * a } else { a } / lmax2.sqrt() / sc.c_wave;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_weights_sum_to_two() {
        for n in 1..=5 {
            let (p, w) = gauss(n);
            assert!((w.iter().sum::<f64>() - 2.0).abs() < 1e-14);
            // integrates z^2 exactly for n >= 2
            if n >= 2 {
                let i2: f64 = p.iter().zip(w).map(|(z, w)| z * z * w).sum();
                assert!((i2 - 2.0 / 3.0).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn geometry_of_unit_square() {
        let x = [DVec3::new(0., 0., 0.), DVec3::new(1., 0., 0.), DVec3::new(1., 1., 0.), DVec3::new(0., 1., 0.)];
        let g = quad_geom(&x).unwrap();
        assert!((g.area - 1.0).abs() < 1e-15);
        assert!((g.e[2].z - 1.0).abs() < 1e-15);
        let s1: f64 = g.b1.iter().sum();
        assert!(s1.abs() < 1e-15);
        // inverted (clockwise seen along the normal cannot happen; a bow-tie can)
        let bow = [x[0], x[2], x[1], x[3]];
        assert!(quad_geom(&bow).is_none());
    }
}
