//! 8-node hexahedron, one-point integration with hourglass control (Flanagan &
//! Belytschko 1981, "A uniform strain hexahedron and quadrilateral with orthogonal
//! hourglass control", IJNME 17, 679-706; Hallquist 2006, LS-DYNA Theory Manual,
//! Sec. 3 "Solid elements").
//!
//! Gradients at the element centre, `B = dN/dxi(0) J(0)^-1`, volume `8 det J(0)`;
//! hourglass shape vectors `gamma_a = h_a - B^T (X^T h_a)` for the four base vectors
//! `h = xi eta, eta zeta, zeta xi, xi eta zeta` (F&B 1981 Sec. 4), generalised rates
//! `q_ia = v_iI gamma_aI` and forces `f_iI = Q_ia gamma_aI`; stiffness form
//! `Q += r (lambda + 2 mu) V B.B / 3 * dt q` (our scaling of the F&B form), viscous
//! form `Q = r 2 sqrt(k m / 8) q`.
//!
//! Materials: isotropic elastic (Jaumann rate) and the elastic fluid (pressure rate
//! `K tr D`, K = rho c^2, plus `2 eta dev D`; no shear stiffness). No artificial bulk
//! viscosity.

use std::collections::HashMap;

use ditch_math::{DMat3, DVec3};

use crate::material::{Material, MaterialModel};
use crate::shell::Hourglass;

const XI: [[f64; 3]; 8] = [
    [-1., -1., -1.],
    [1., -1., -1.],
    [1., 1., -1.],
    [-1., 1., -1.],
    [-1., -1., 1.],
    [1., -1., 1.],
    [1., 1., 1.],
    [-1., 1., 1.],
];
const HG: [[f64; 8]; 4] = [
    [1., -1., 1., -1., 1., -1., 1., -1.],
    [1., 1., -1., -1., -1., -1., 1., 1.],
    [1., -1., -1., 1., -1., 1., 1., -1.],
    [-1., 1., -1., 1., 1., -1., 1., -1.],
];
/// Faces with outward normals (right-hand rule).
pub(crate) const FACES: [[usize; 4]; 6] =
    [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]];

/// Section constants of a hex.
#[derive(Clone, Debug)]
pub(crate) struct HexConst {
    pub rho: f64,
    pub lambda: f64,
    pub mu: f64,
    pub bulk: f64,
    pub viscosity: f64,
    pub fluid: bool,
    pub c_wave: f64,
    pub hg: Hourglass,
}

impl HexConst {
    pub fn new(m: &Material, hg: Hourglass) -> Self {
        match &m.model {
            MaterialModel::ElasticFluid { sound_speed, viscosity } => Self {
                rho: m.density,
                lambda: m.bulk_modulus(),
                mu: 0.0,
                bulk: m.bulk_modulus(),
                viscosity: *viscosity,
                fluid: true,
                c_wave: *sound_speed,
                hg,
            },
            _ => {
                let mu = m.shear_modulus();
                let k = m.bulk_modulus();
                let lambda = k - 2.0 * mu / 3.0;
                Self {
                    rho: m.density,
                    lambda,
                    mu,
                    bulk: k,
                    viscosity: 0.0,
                    fluid: false,
                    c_wave: ((lambda + 2.0 * mu) / m.density).sqrt(),
                    hg,
                }
            }
        }
    }
}

/// Output of one hex evaluation.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct HexOut {
    pub f: [DVec3; 8],
    pub de_int: f64,
    pub de_hg: f64,
    pub dt: f64,
}

struct HexGeom {
    b: [DVec3; 8],
    vol: f64,
}

#[inline]
fn geom(x: &[DVec3; 8]) -> Option<HexGeom> {
    let mut j = DMat3::ZERO;
    for i in 0..8 {
        let d = DVec3::from_array(XI[i]) * 0.125;
        j += DMat3::from_cols(x[i] * d.x, x[i] * d.y, x[i] * d.z);
    }
    let det = j.determinant();
    if !(det > 0.0) {
        return None;
    }
    // dN/dx = J^-T dN/dxi with J_ij = dx_i/dxi_j
    let jit = j.inverse().transpose();
    let b = std::array::from_fn(|i| jit * (DVec3::from_array(XI[i]) * 0.125));
    Some(HexGeom { b, vol: 8.0 * det })
}

/// Checks the initial shape: positive Jacobian at the centre and at every corner.
/// Returns the volume.
pub(crate) fn check_initial(x: &[DVec3; 8]) -> Result<f64, &'static str> {
    let g = geom(x).ok_or("hex with non-positive Jacobian at the centre")?;
    // corner Jacobians: edges to the three neighbours
    const NB: [[usize; 3]; 8] =
        [[1, 3, 4], [2, 0, 5], [3, 1, 6], [0, 2, 7], [7, 5, 0], [4, 6, 1], [5, 7, 2], [6, 4, 3]];
    for i in 0..8 {
        let [a, b, c] = NB[i];
        let d = (x[a] - x[i]).cross(x[b] - x[i]).dot(x[c] - x[i]);
        if !(d > 0.0) {
            return Err("hex with a non-positive corner Jacobian (inverted or degenerate)");
        }
    }
    Ok(g.vol)
}

/// Hex internal forces into `out`, in place (a returned value was copied into the
/// pass's buffer); updates stress `sig` [xx, yy, zz, xy, yz, zx] and hourglass stresses
/// with the rates of the step `dt` (0: no update). `false`, the stresses untouched, if
/// inverted.
#[inline]
pub(crate) fn hex8(
    x: &[DVec3; 8],
    v: &[DVec3; 8],
    dt: f64,
    hc: &HexConst,
    sig: &mut [f64; 6],
    hq: &mut [f64; 12],
    out: &mut HexOut,
) -> bool {
    let Some(gc) = geom(x) else { return false };
    (out.de_int, out.de_hg) = (0.0, 0.0);
    let bb: f64 = gc.b.iter().map(|b| b.length_squared()).sum();
    let gam = |g: &HexGeom| -> [[f64; 8]; 4] {
        let mut out = [[0.0; 8]; 4];
        for a in 0..4 {
            let mut hx = DVec3::ZERO;
            for i in 0..8 {
                hx += x[i] * HG[a][i];
            }
            for i in 0..8 {
                out[a][i] = HG[a][i] - hx.dot(g.b[i]);
            }
        }
        out
    };
    let gamc = gam(&gc);
    let kfull = (hc.lambda + 2.0 * hc.mu) * gc.vol * bb / 3.0;
    if dt > 0.0 {
        let h = 0.5 * dt;
        let xm: [DVec3; 8] = std::array::from_fn(|i| x[i] - v[i] * h);
        let Some(gm) = geom(&xm) else { return false };
        let mut l = DMat3::ZERO; // velocity gradient L_ij = v_i,j
        for i in 0..8 {
            l += DMat3::from_cols(v[i] * gm.b[i].x, v[i] * gm.b[i].y, v[i] * gm.b[i].z);
        }
        let d = (l + l.transpose()) * 0.5;
        let wsp = (l - l.transpose()) * 0.5;
        let s = DMat3::from_cols_array(&[sig[0], sig[3], sig[5], sig[3], sig[1], sig[4], sig[5], sig[4], sig[2]]);
        let trd = d.x_axis.x + d.y_axis.y + d.z_axis.z;
        let sn = if hc.fluid {
            // pressure rate K tr D; viscous deviatoric part recomputed each step
            let pm = (sig[0] + sig[1] + sig[2]) / 3.0 + hc.bulk * trd * dt;
            let dev = d - DMat3::IDENTITY * (trd / 3.0);
            DMat3::IDENTITY * pm + dev * (2.0 * hc.viscosity)
        } else {
            let rot = wsp * s - s * wsp;
            s + (rot + DMat3::IDENTITY * (hc.lambda * trd) + d * (2.0 * hc.mu)) * dt
        };
        let dd = |m: &DMat3| -> f64 { m.x_axis.dot(d.x_axis) + m.y_axis.dot(d.y_axis) + m.z_axis.dot(d.z_axis) };
        out.de_int = 0.5 * (dd(&s) + dd(&sn)) * dt * gm.vol;
        *sig = [sn.x_axis.x, sn.y_axis.y, sn.z_axis.z, sn.y_axis.x, sn.z_axis.y, sn.z_axis.x];
        // hourglass
        let gamm = gam(&gm);
        let mut q = [0.0; 12];
        for a in 0..4 {
            let mut s = DVec3::ZERO;
            for i in 0..8 {
                s += v[i] * gamm[a][i];
            }
            q[3 * a] = s.x;
            q[3 * a + 1] = s.y;
            q[3 * a + 2] = s.z;
        }
        match hc.hg {
            Hourglass::Stiffness(r) => {
                for j in 0..12 {
                    let old = hq[j];
                    hq[j] += r * kfull * dt * q[j];
                    out.de_hg += 0.5 * (old + hq[j]) * q[j] * dt;
                }
            }
            Hourglass::Viscous(r) => {
                let c = r * 2.0 * (kfull * hc.rho * gc.vol / 8.0).sqrt();
                for j in 0..12 {
                    hq[j] = c * q[j];
                    out.de_hg += hq[j] * q[j] * dt;
                }
            }
        }
    }
    let s = DMat3::from_cols_array(&[sig[0], sig[3], sig[5], sig[3], sig[1], sig[4], sig[5], sig[4], sig[2]]);
    for i in 0..8 {
        let mut f = s * gc.b[i] * gc.vol;
        for a in 0..4 {
            f += DVec3::new(hq[3 * a], hq[3 * a + 1], hq[3 * a + 2]) * gamc[a][i];
        }
        out.f[i] = f;
    }
    // stable step: V / largest face area (Hallquist 2006, Sec. 3)
    let mut amax: f64 = 0.0;
    for fc in FACES {
        let a = 0.5 * (x[fc[2]] - x[fc[0]]).cross(x[fc[3]] - x[fc[1]]).length();
        amax = amax.max(a);
    }
    out.dt = gc.vol / amax / hc.c_wave;
    true
}

/// Faces used by exactly one hex, outward normal.
pub(crate) fn boundary_faces(hexes: &[[u32; 8]]) -> Vec<[usize; 4]> {
    let mut count: HashMap<[u32; 4], (usize, [usize; 4])> = HashMap::new();
    let mut order = Vec::new();
    for h in hexes {
        for fc in FACES {
            let f = fc.map(|i| h[i] as usize);
            let mut key = fc.map(|i| h[i]);
            key.sort_unstable();
            let e = count.entry(key).or_insert_with(|| {
                order.push(key);
                (0, f)
            });
            e.0 += 1;
        }
    }
    order
        .into_iter()
        .filter_map(|k| {
            let (c, f) = count[&k];
            (c == 1).then_some(f)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> [DVec3; 8] {
        XI.map(|p| (DVec3::from_array(p) + DVec3::ONE) * 0.5)
    }

    #[test]
    fn unit_cube_geometry() {
        let g = geom(&cube()).unwrap();
        assert!((g.vol - 1.0).abs() < 1e-14);
        assert!((check_initial(&cube()).unwrap() - 1.0).abs() < 1e-14);
        let mut bad = cube();
        bad.swap(0, 6);
        assert!(check_initial(&bad).is_err());
        assert_eq!(boundary_faces(&[[0, 1, 2, 3, 4, 5, 6, 7]]).len(), 6);
    }

    #[test]
    fn hourglass_vectors_orthogonal_to_linear_fields() {
        let mut x = cube();
        x[6] += DVec3::new(0.1, 0.05, -0.02);
        let g = geom(&x).unwrap();
        for a in 0..4 {
            let mut hx = DVec3::ZERO;
            for i in 0..8 {
                hx += x[i] * HG[a][i];
            }
            let gm: Vec<f64> = (0..8).map(|i| HG[a][i] - hx.dot(g.b[i])).collect();
            let s: f64 = (0..8).map(|i| gm[i] * x[i].y).sum();
            assert!(s.abs() < 1e-12);
        }
    }
}
