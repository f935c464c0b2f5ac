//! Colour-gradient shifting (CGS), Groenenboom & Siemann (2015) eq. 10 after
//! Lind et al. (2012), J. Comput. Phys. 231: the final step of a fill, moving
//! particles down the gradient of the colour C_i = sum_j V_j W_ij so that the
//! particle volumes V_j = dx_j^DIM tile the domain evenly.

use ditch_kernels::{Kernel, Wendland};
use ditch_math::Vector;

use crate::cloud::Cloud;
use crate::geom::FillDim;

/// Parameters of one CGS pass.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Step {
    /// alpha of eq. 10.
    pub(crate) alpha: f64,
    /// Largest move per pass, in local spacings dx_i.
    pub(crate) max_step: f64,
    /// Smallest distance to a wall, in local spacings.
    pub(crate) gap: f64,
}

/// Colour C_i = sum_j V_j W(r_ij, h_ij), self term included, and its gradient
/// sum_j V_j grad_i W_ij, with V_j = (h_j / h_factor)^DIM.
#[inline]
pub fn colour<V: Vector>(i: usize, nb: &[u32], pos: &[V], h: &[f64], h_factor: f64) -> (f64, V) {
    let (xi, hi) = (pos[i], h[i]);
    let d = V::DIM as i32;
    let inv_hf = 1.0 / h_factor;
    let sigma = Wendland::sigma(V::DIM);
    let mut c = (hi * inv_hf).powi(d) * Wendland::w::<V>(0.0, hi);
    let mut g = V::ZERO;
    for &j in nb {
        let j = j as usize;
        let rij = xi - pos[j];
        let hj = h[j];
        let hij = 0.5 * (hi + hj);
        let r2 = rij.norm2();
        if r2 >= 4.0 * hij * hij {
            continue;
        }
        // Wendland (eq. 5) and its slope, fused: W = sigma / h^d (2 - q)^4 (1 + 2q),
        // dW/dr = -10 sigma / h^(d+1) q (2 - q)^3.
        let r = r2.sqrt();
        let inv_h = 1.0 / hij;
        let q = r * inv_h;
        let a = 2.0 - q;
        let a3 = a * a * a;
        let s = sigma * inv_h.powi(d);
        let vj = (hj * inv_hf).powi(d);
        c += vj * s * a3 * a * (1.0 + 2.0 * q);
        // grad_i W = r_ij / r dW/dr = r_ij (-10 sigma / h^(d+2) (2 - q)^3).
        g += rij * (vj * s * inv_h * inv_h * (-10.0) * a3);
    }
    (c, g)
}

/// The shift of Groenenboom & Siemann (2015) eq. 10 (Lind et al. 2012):
/// delta r_i = -alpha h_i^2 sum_j V_j grad_i W_ij.
#[inline]
pub fn shift<V: Vector>(grad_colour: V, h_i: f64, alpha: f64) -> V {
    grad_colour * (-alpha * h_i * h_i)
}

/// One CGS pass over the particles of `c` (ghosts supply the colour at walls,
/// so no particle is exempt): writes the limited new positions to `c.next`;
/// returns [sum (|move| / dx)^2, sum (C_i - 1)^2].
pub(crate) fn pass<V: FillDim>(c: &mut Cloud<'_, V>, p: &Step) -> [f64; 8] {
    c.gather(
        |c, i| {
            let (col, g) = colour(i, c.list().neighbours(i), &c.pos, &c.h, c.h_factor);
            let (xi, hi) = (c.pos[i], c.h[i]);
            let dx = hi / c.h_factor;
            let mut d = shift(g, hi, p.alpha);
            let dn = d.norm();
            if dn > p.max_step * dx {
                d = d * (p.max_step * dx / dn);
            }
            let y = c.domain.limit(xi, xi + d, p.gap * dx);
            let m = (y - xi).norm() / dx;
            (y, [m * m, (col - 1.0) * (col - 1.0), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        },
        crate::cloud::sum8,
    )
}

/// The stiffness of eq. 10 per unit alpha at `h_factor` (V = dx^DIM = 1):
/// F(r) = -h^2 grad W(r), J = -h^2 Hess W (see [`crate::ewvt::lattice_stiffness`]).
pub(crate) fn stiffness(dim: usize, h_factor: f64) -> f64 {
    let h = h_factor;
    let dw = |r: f64| match dim {
        2 => Wendland::dw::<ditch_math::DVec2>(r, h),
        _ => Wendland::dw::<ditch_math::DVec3>(r, h),
    };
    crate::ewvt::lattice_stiffness(dim, 2.0 * h, |r| {
        let e = 1e-6 * h;
        (-h * h * (dw(r + e) - dw(r - e)) / (2.0 * e), -h * h * dw(r) / r)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ditch_math::DVec2;

    #[test]
    fn stiffness_and_shift_direction() {
        assert!((stiffness(2, 1.5) - 1.351).abs() < 1e-3, "{}", stiffness(2, 1.5));
        assert!((stiffness(3, 1.5) - 1.408).abs() < 1e-3, "{}", stiffness(3, 1.5));
        // Two particles at 0.5 dx: the gradient at 0 points away from 1, the shift towards... away.
        let pos = [DVec2::ZERO, DVec2::new(0.5, 0.0)];
        let h = [1.3, 1.3];
        let (_, g) = colour(0, &[1], &pos, &h, 1.3);
        let s = shift(g, 1.3, 0.1);
        assert!(s.x < 0.0 && s.y == 0.0, "moves away from the clump: {s:?}");
    }
}
