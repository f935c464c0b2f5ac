//! Smoothing kernels with support 2h, normalised in 1D, 2D and 3D.

use std::f64::consts::PI;

use ditch_math::Vector;

/// A radially symmetric smoothing kernel W(r, h) = sigma_d / h^d f(q), q = r / h.
pub trait Kernel: Copy + Default + Send + Sync + 'static {
    /// Support radius in units of h: W = 0 for r >= SUPPORT h.
    const SUPPORT: f64;
    /// Shape function f(q).
    fn f(q: f64) -> f64;
    /// Its derivative df/dq.
    fn df(q: f64) -> f64;
    /// Normalisation sigma_d so that the integral of W over R^d is 1.
    fn sigma(dim: usize) -> f64;

    /// Kernel value at distance `r` in `V::DIM` dimensions.
    #[inline]
    fn w<V: Vector>(r: f64, h: f64) -> f64 {
        Self::sigma(V::DIM) / h.powi(V::DIM as i32) * Self::f(r / h)
    }

    /// dW/dr at distance `r` (negative inside the support).
    #[inline]
    fn dw<V: Vector>(r: f64, h: f64) -> f64 {
        Self::sigma(V::DIM) / h.powi(V::DIM as i32 + 1) * Self::df(r / h)
    }

    /// grad_i W_ij for r_ij = x_i - x_j with |r_ij| = r: r_ij / r dW/dr
    /// (zero at r = 0, where every kernel here has a zero slope).
    #[inline]
    fn grad<V: Vector>(rij: V, r: f64, h: f64) -> V {
        if r > 0.0 { rij * (Self::dw::<V>(r, h) / r) } else { V::ZERO }
    }
}

/// The Wendland C2 kernel of Groenenboom & Siemann (2015), eq. 5:
/// W = theta (2 - q)^4 (1 + 2q) on q in [0, 2] (Wendland 1995, the "quintic").
/// dW/dq = -10 theta q (2 - q)^3, so the gradient vanishes at q = 0 and q = 2.
#[derive(Clone, Copy, Debug, Default)]
pub struct Wendland;

impl Kernel for Wendland {
    const SUPPORT: f64 = 2.0;
    #[inline]
    fn f(q: f64) -> f64 {
        if q < 2.0 {
            let a = 2.0 - q;
            let a2 = a * a;
            a2 * a2 * (1.0 + 2.0 * q)
        } else {
            0.0
        }
    }
    #[inline]
    fn df(q: f64) -> f64 {
        if q < 2.0 {
            let a = 2.0 - q;
            -10.0 * q * a * a * a
        } else {
            0.0
        }
    }
    /// theta h^d: 3/64 (1D), 7/(64 pi) (2D), 21/(256 pi) (3D).
    fn sigma(dim: usize) -> f64 {
        match dim {
            1 => 3.0 / 64.0,
            2 => 7.0 / (64.0 * PI),
            _ => 21.0 / (256.0 * PI),
        }
    }
}

/// The cubic B-spline kernel (Monaghan & Lattanzio 1985, eq. 21; Monaghan 1992, eq. 2.6):
/// f = 1 - 3/2 q^2 + 3/4 q^3 on [0, 1), 1/4 (2 - q)^3 on [1, 2).
#[derive(Clone, Copy, Debug, Default)]
pub struct CubicSpline;

impl Kernel for CubicSpline {
    const SUPPORT: f64 = 2.0;
    #[inline]
    fn f(q: f64) -> f64 {
        if q < 1.0 {
            1.0 - 1.5 * q * q + 0.75 * q * q * q
        } else if q < 2.0 {
            let a = 2.0 - q;
            0.25 * a * a * a
        } else {
            0.0
        }
    }
    #[inline]
    fn df(q: f64) -> f64 {
        if q < 1.0 {
            -3.0 * q + 2.25 * q * q
        } else if q < 2.0 {
            let a = 2.0 - q;
            -0.75 * a * a
        } else {
            0.0
        }
    }
    /// 2/3 (1D), 10/(7 pi) (2D), 1/pi (3D).
    fn sigma(dim: usize) -> f64 {
        match dim {
            1 => 2.0 / 3.0,
            2 => 10.0 / (7.0 * PI),
            _ => 1.0 / PI,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slope_matches_difference<K: Kernel>() {
        for i in 1..200 {
            let q = i as f64 * 0.01;
            let e = 1e-6;
            let fd = (K::f(q + e) - K::f(q - e)) / (2.0 * e);
            assert!((fd - K::df(q)).abs() < 1e-6, "q = {q}: {fd} vs {}", K::df(q));
        }
        assert_eq!(K::f(K::SUPPORT), 0.0);
        assert_eq!(K::df(0.0), 0.0);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        slope_matches_difference::<Wendland>();
        slope_matches_difference::<CubicSpline>();
    }

    #[test]
    fn wendland_1d_integral_is_one() {
        // Simpson on [-2, 2] with h = 1.
        let n = 4000;
        let dq = 4.0 / n as f64;
        let s: f64 = (0..=n)
            .map(|i| {
                let q = -2.0 + i as f64 * dq;
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * Wendland::f(q.abs())
            })
            .sum();
        assert!((s * dq / 3.0 * Wendland::sigma(1) - 1.0).abs() < 1e-10);
    }
}
