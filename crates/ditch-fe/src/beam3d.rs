//! 3D two-node co-rotational beam with resultant (elastic) section forces, in the
//! manner of the Belytschko-Schwer beam (Belytschko, Schwer & Klein 1977, "Large
//! displacement, transient analysis of space frames", IJNME 11, 65-84; Hallquist 2006,
//! LS-DYNA Theory Manual, Sec. 5), with linear Timoshenko kinematics and one-point
//! integration along the axis (no shear locking): load cells, trolley frames, guides.
//!
//! Local frame: `e1` along the chord, `e2` carried with the element (projected on the
//! new normal plane and turned by the mean twist increment each step), `e3 = e1 x e2`.
//! Rates on the mid-step chord (which makes a rigid rotation strain-free):
//! `d = (v2 - v1) . e1 / l`, `k2 = (w2 - w1) . e2 / l`, `k3 = (w2 - w1) . e3 / l`,
//! `tau = (w2 - w1) . e1 / l`, `g2 = (v2 - v1) . e2 / l - wm . e3`,
//! `g3 = (v2 - v1) . e3 / l + wm . e2` (wm the mean angular velocity). Resultants
//! (local frame) are integrated incrementally: `N += E A d dt`, `V_a += k G A g_a dt`,
//! `T += G J tau dt`, `M_a += E I_a k_a dt`. Nodal forces from virtual power:
//! `f2 = -f1 = N e1 + V2 e2 + V3 e3`,
//! `m2 = T e1 + M2 e2 + M3 e3 + l/2 (V3 e2 - V2 e3)`,
//! `m1 = -(T e1 + M2 e2 + M3 e3) + l/2 (V3 e2 - V2 e3)`.
//! Elastic only (resultant plasticity is not implemented).

use ditch_math::DVec3;
use serde::{Deserialize, Serialize};

/// A 3D beam section (resultant properties).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BeamSection3d {
    /// Area (m^2).
    pub area: f64,
    /// Second moment about local e2 (bending in the e1-e3 plane) (m^4).
    pub i2: f64,
    /// Second moment about local e3 (bending in the e1-e2 plane) (m^4).
    pub i3: f64,
    /// Torsion constant (m^4).
    pub j: f64,
    /// Shear correction factor (5/6 for a rectangle).
    #[serde(default = "default_shear")]
    pub shear_factor: f64,
    /// Material name (elastic).
    pub material: String,
}

fn default_shear() -> f64 {
    5.0 / 6.0
}

impl BeamSection3d {
    /// Solid rectangle b (along e2) x h (along e3); J from Roark's approximation
    /// `J = a b^3 (1/3 - 0.21 (b/a) (1 - (b/a)^4 / 12))`, a >= b.
    pub fn rectangle(b: f64, h: f64, material: &str) -> Self {
        let (a, c) = if b >= h { (b, h) } else { (h, b) };
        let r = c / a;
        Self {
            area: b * h,
            i2: b * h.powi(3) / 12.0,
            i3: h * b.powi(3) / 12.0,
            j: a * c.powi(3) * (1.0 / 3.0 - 0.21 * r * (1.0 - r.powi(4) / 12.0)),
            shear_factor: 5.0 / 6.0,
            material: material.into(),
        }
    }

    /// Circular tube of outer diameter `d` and wall `t` (a solid bar for `t = d / 2`):
    /// `A = pi (d^4 - d_i^4) / (4 (d^2 + d_i^2))`, `I = pi (d^4 - d_i^4) / 64`, `J = 2 I`
    /// (exact for the circle); shear factor for nu = 0.3 from Cowper (1966, "The shear
    /// coefficient in Timoshenko's beam theory", J. Appl. Mech. 33, 335-340, Table 1):
    /// 0.53 for a thin wall, 0.89 for a solid bar.
    pub fn tube(d: f64, t: f64, material: &str) -> Self {
        let di = (d - 2.0 * t).max(0.0);
        let i = std::f64::consts::PI * (d.powi(4) - di.powi(4)) / 64.0;
        Self {
            area: std::f64::consts::FRAC_PI_4 * (d * d - di * di),
            i2: i,
            i3: i,
            j: 2.0 * i,
            shear_factor: if di > 0.0 { 0.53 } else { 0.89 },
            material: material.into(),
        }
    }

    /// Rectangular hollow section `b` (along e2) x `h` (along e3), uniform wall `t`
    /// (`2 t < min(b, h)`): area and second moments exact; torsion by Bredt's thin-wall
    /// formula `J = 4 A_m^2 t / s_m` on the wall's mid-line (A_m its enclosed area, s_m
    /// its length); shear factor 0.44 (Cowper 1966, Table 1, thin-walled square box,
    /// nu = 0.3).
    pub fn box_tube(b: f64, h: f64, t: f64, material: &str) -> Self {
        let (bi, hi) = (b - 2.0 * t, h - 2.0 * t);
        let (bm, hm) = (b - t, h - t);
        Self {
            area: b * h - bi * hi,
            i2: (b * h.powi(3) - bi * hi.powi(3)) / 12.0,
            i3: (h * b.powi(3) - hi * bi.powi(3)) / 12.0,
            j: 4.0 * (bm * hm).powi(2) * t / (2.0 * (bm + hm)),
            shear_factor: 0.44,
            material: material.into(),
        }
    }
}

/// Constants of a 3D beam section.
#[derive(Clone, Debug)]
pub(crate) struct Beam3Const {
    pub ea: f64,
    pub gas: f64,
    pub gj: f64,
    pub ei2: f64,
    pub ei3: f64,
    pub rho_a: f64,
    pub rho_i: f64,
    pub c: f64,
}

/// Output of one 3D beam evaluation.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Beam3Out {
    pub f: [DVec3; 2],
    pub m: [DVec3; 2],
    pub de: f64,
    pub dt: f64,
}

/// The beam kernel. `e2` is the element's carried axis (updated), `res` the
/// resultants [N, V2, V3, T, M2, M3] (updated with the rates of the step `dt`).
/// `None` if the element collapsed to zero length.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn beam3d(
    x: [DVec3; 2],
    v: [DVec3; 2],
    w: [DVec3; 2],
    dt: f64,
    e2: &mut DVec3,
    sc: &Beam3Const,
    res: &mut [f64; 6],
) -> Option<Beam3Out> {
    let d = x[1] - x[0];
    let l = d.length();
    if !(l > 0.0) {
        return None;
    }
    let e1 = d / l;
    let mut de = 0.0;
    let wm = (w[0] + w[1]) * 0.5;
    if dt > 0.0 {
        let dm = d - (v[1] - v[0]) * (0.5 * dt);
        let lm = dm.length();
        if !(lm > 0.0) {
            return None;
        }
        let e1m = dm / lm;
        // carried axis at mid-step: projected old axis turned by half the twist
        let em2 = (*e2 - e1m * e2.dot(e1m)).normalize();
        let phi = 0.5 * dt * wm.dot(e1m);
        let em2 = em2 * phi.cos() + e1m.cross(em2) * phi.sin();
        let em3 = e1m.cross(em2);
        let dv = v[1] - v[0];
        let dw = w[1] - w[0];
        let rate = [
            dv.dot(e1m) / lm,
            dv.dot(em2) / lm - wm.dot(em3),
            dv.dot(em3) / lm + wm.dot(em2),
            dw.dot(e1m) / lm,
            dw.dot(em2) / lm,
            dw.dot(em3) / lm,
        ];
        let k = [sc.ea, sc.gas, sc.gas, sc.gj, sc.ei2, sc.ei3];
        for i in 0..6 {
            let old = res[i];
            res[i] += k[i] * rate[i] * dt;
            de += 0.5 * (old + res[i]) * rate[i] * dt * lm;
        }
        // carried axis at the end of the step
        let p = (*e2 - e1 * e2.dot(e1)).normalize();
        let phi = dt * wm.dot(e1);
        *e2 = p * phi.cos() + e1.cross(p) * phi.sin();
    } else {
        *e2 = (*e2 - e1 * e2.dot(e1)).normalize();
    }
    let e2c = *e2;
    let e3c = e1.cross(e2c);
    let [n, v2, v3, t, m2, m3] = *res;
    let f2 = e1 * n + e2c * v2 + e3c * v3;
    let mb = e1 * t + e2c * m2 + e3c * m3;
    let ms = (e2c * v3 - e3c * v2) * (0.5 * l);
    Some(Beam3Out { f: [-f2, f2], m: [ms - mb, ms + mb], de, dt: l / sc.c })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tube whose wall is its radius is the solid bar; a thin box tube's area is its
    /// wall's length times its thickness, its torsion constant Bredt's (a - t)^3 t, 3/4
    /// of its polar moment (2/3 a^3 t about each axis for a thin wall).
    #[test]
    fn sections_of_tubes() {
        let (d, pi) = (0.04, std::f64::consts::PI);
        let bar = BeamSection3d::tube(d, d / 2.0, "steel");
        assert!((bar.area - pi * d * d / 4.0).abs() < 1e-15 && (bar.i2 - pi * d.powi(4) / 64.0).abs() < 1e-18);
        let (a, t) = (0.1, 0.002);
        let bx = BeamSection3d::box_tube(a, a, t, "steel");
        assert!((bx.area - 4.0 * t * (a - t)).abs() < 1e-15);
        assert!((bx.j - (a - t).powi(3) * t).abs() < 1e-15 * bx.j.max(1.0));
        assert!((bx.j / (bx.i2 + bx.i3) - 0.75).abs() < 0.05, "{} {}", bx.j, bx.i2 + bx.i3);
    }
}
