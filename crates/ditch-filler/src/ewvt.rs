//! The EWVT step (extended weighted Voronoi tessellation), Groenenboom &
//! Siemann (2015) eqs. 11-12, after the WVT of Diehl et al. (2012, MNRAS preprint; ref. 17 of the paper).

use ditch_kernels::{Kernel, Wendland};
use ditch_math::Vector;

use crate::cloud::Cloud;
use crate::geom::FillDim;

/// Parameters of one EWVT pass.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Step {
    /// lambda of eq. 11.
    pub(crate) lambda: f64,
    /// epsilon of eq. 12.
    pub(crate) epsilon: f64,
    /// Largest move per pass, in local spacings dx_i.
    pub(crate) max_step: f64,
    /// Smallest distance to a wall, in local spacings.
    pub(crate) gap: f64,
    /// While expanding: h_previous / h_current, for the number density at the previous sizes.
    pub(crate) h_ratio: Option<f64>,
}

/// f_ij of Groenenboom & Siemann (2015) eq. 12 (after Diehl et al. 2012) at
/// q = r_ij / h_ij: 1 / (q + eps)^2 - 1 / (2 + eps)^2 on q < 2, zero beyond.
/// The printed bound r_ij < h_ij is read as r_ij < 2 h_ij, where the
/// expression vanishes (THEORY-NOTES, "EWVT").
#[inline]
pub fn f_ewvt(q: f64, epsilon: f64) -> f64 {
    if q < 2.0 { 1.0 / ((q + epsilon) * (q + epsilon)) - 1.0 / ((2.0 + epsilon) * (2.0 + epsilon)) } else { 0.0 }
}

/// The displacement of eq. 11 (Groenenboom & Siemann 2015, after Diehl et al. 2012),
/// Delta r_i = lambda h_i sum_j w_ij f(r_ij / h_ij) r_hat_ij with r_ij = x_i - x_j,
/// h_ij = (h_i + h_j) / 2 and the size weight w_ij = (h_j / h_i)^((DIM - 1) / 2),
/// from the neighbours `nb` (positions `pos`, sizes `h`).
///
/// The weight is ours, not the paper's: with w = 1 the step's equilibrium in
/// a size gradient is not the target density. A continuum expansion of the
/// sum (number density n = n0 (1 + a.s), h = h0 (1 + b.s) about x_i) gives a
/// mean push -(a + (DIM + 1) b / 2 + mu b) A with A = integral q^DIM f(q) dq,
/// mu = d ln w / d ln h_j, so the particles settle at a = -((DIM + 1) / 2 + mu) b;
/// the target n ~ h^-DIM (a = -DIM b) needs mu = (DIM - 1) / 2. Without it a
/// 4:1 ramp in 3D ends with colours from 0.6 to 1.4 (n ~ h^-2), which is the
/// "non-uniform particle number density" the paper (section 3.3) then
/// removes with CGS; with it the EWVT result is already close.
#[inline]
pub fn displacement<V: Vector>(i: usize, nb: &[u32], pos: &[V], h: &[f64], lambda: f64, epsilon: f64) -> V {
    let (xi, hi) = (pos[i], h[i]);
    let inv_hi = 1.0 / hi;
    let c = 1.0 / ((2.0 + epsilon) * (2.0 + epsilon));
    let mut s = V::ZERO;
    for &j in nb {
        let j = j as usize;
        let rij = xi - pos[j];
        let hj = h[j];
        let hij = 0.5 * (hi + hj);
        let r2 = rij.norm2();
        if r2 >= 4.0 * hij * hij || r2 == 0.0 {
            continue;
        }
        let r = r2.sqrt();
        // 1 / (q + eps) with q = r / h_ij.
        let a = hij / (r + epsilon * hij);
        let w = if V::DIM == 3 { hj * inv_hi } else { (hj * inv_hi).sqrt() };
        s += rij * (w * (a * a - c) / r);
    }
    s * (lambda * hi)
}

/// One EWVT pass over the particles of `c`: writes the limited new positions
/// to `c.next`; returns [sum (|move| / dx)^2, sum n_i, sum n_i at the previous
/// sizes] with the number density n_i = sum_j W(r_ij, h_ij), self included.
pub(crate) fn pass<V: FillDim>(c: &mut Cloud<'_, V>, p: &Step) -> [f64; 8] {
    c.gather(
        |c, i| {
            let list = c.list();
            let nb = list.neighbours(i);
            let (xi, hi) = (c.pos[i], c.h[i]);
            let dx = hi / c.h_factor;
            let mut d = displacement(i, nb, &c.pos, &c.h, p.lambda, p.epsilon);
            let dn = d.norm();
            if dn > p.max_step * dx {
                d = d * (p.max_step * dx / dn);
            }
            let y = c.domain.limit(xi, xi + d, p.gap * dx);
            let m = (y - xi).norm() / dx;
            let mut out = [m * m, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            if let Some(ratio) = p.h_ratio {
                let (mut n, mut np) = (Wendland::w::<V>(0.0, hi), Wendland::w::<V>(0.0, hi * ratio));
                for &j in nb {
                    let j = j as usize;
                    let r = (xi - c.pos[j]).norm();
                    let hij = 0.5 * (hi + c.h[j]);
                    n += Wendland::w::<V>(r, hij);
                    np += Wendland::w::<V>(r, hij * ratio);
                }
                out[1] = n;
                out[2] = np;
            }
            (y, out)
        },
        crate::cloud::sum8,
    )
}

/// The stiffness of a linear displacement rule on a cubic lattice of unit
/// spacing: the largest decay rate -min eig M(k) of its dynamical matrix
/// M(k) = sum_j J(r_j) (1 - cos k.r_j), J the Jacobian of the pair
/// displacement F(r) = a(|r|) r_hat, evaluated at the zone corners k in
/// {0, pi}^DIM, where M is diagonal. `jac(r)` gives (dF_par/dr, F/r): the
/// along-pair and across-pair parts of J. The iteration x <- x + F is stable
/// for a step scaled by less than 2 / stiffness; the defaults use 0.5 / stiffness.
pub(crate) fn lattice_stiffness(dim: usize, reach: f64, jac: impl Fn(f64) -> (f64, f64)) -> f64 {
    let m = reach.ceil() as i64;
    let range = |on: bool| if on { -m..=m } else { 0..=0 };
    let mut sites = Vec::new();
    for a in -m..=m {
        for b in range(dim >= 2) {
            for c in range(dim >= 3) {
                let p = [a as f64, b as f64, c as f64];
                let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                if r > 0.0 && r < reach {
                    sites.push((p, r));
                }
            }
        }
    }
    let mut worst = 0.0f64;
    for corner in 0..(1usize << dim) {
        let k: [f64; 3] =
            std::array::from_fn(|a| if a < dim && corner >> a & 1 == 1 { std::f64::consts::PI } else { 0.0 });
        let mut diag = [0.0; 3];
        for &(p, r) in &sites {
            let c = 1.0 - (k[0] * p[0] + k[1] * p[1] + k[2] * p[2]).cos();
            let (par, perp) = jac(r);
            for a in 0..dim {
                let u = p[a] / r;
                diag[a] += c * (par * u * u + perp * (1.0 - u * u));
            }
        }
        for d in &diag[..dim] {
            worst = worst.max(-d);
        }
    }
    worst
}

/// The stiffness of eq. 11 per unit lambda at `h_factor` (see [`lattice_stiffness`]).
pub(crate) fn stiffness(dim: usize, h_factor: f64, epsilon: f64) -> f64 {
    let h = h_factor;
    lattice_stiffness(dim, 2.0 * h, |r| {
        let (q, e) = (r / h, 1e-6);
        let df = (f_ewvt(q + e, epsilon) - f_ewvt(q - e, epsilon)) / (2.0 * e);
        (df, f_ewvt(q, epsilon) / q)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f_vanishes_at_twice_h_and_is_repulsive_inside() {
        assert_eq!(f_ewvt(2.0, 0.1), 0.0);
        assert!(f_ewvt(1.999, 0.1) > 0.0 && f_ewvt(1.999, 0.1) < 1e-3);
        assert!(f_ewvt(0.5, 0.1) > f_ewvt(1.0, 0.1));
        // The stiffest lattice modes (zone corners): decay rates per unit lambda.
        assert!((stiffness(2, 1.5, 0.1) - 21.94).abs() < 0.01, "{}", stiffness(2, 1.5, 0.1));
        assert!((stiffness(3, 1.5, 0.1) - 28.07).abs() < 0.01, "{}", stiffness(3, 1.5, 0.1));
    }
}
