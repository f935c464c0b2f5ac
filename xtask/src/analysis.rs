//! The few operations on histories the cases share: means over a window, running
//! means (a load cell's low-pass), peaks, impulses, interpolation, slopes.

/// Mean of `y` over rows with t in [t0, t1] (0 when the window holds no row).
pub fn mean_over(t: &[f64], y: &[f64], t0: f64, t1: f64) -> f64 {
    let v: Vec<f64> = t.iter().zip(y).filter(|(t, _)| **t >= t0 && **t <= t1).map(|(_, y)| *y).collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// Linear interpolation of (x, y) at x0 (clamped at the ends).
pub fn interp(x: &[f64], y: &[f64], x0: f64) -> f64 {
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

/// Running mean of `y` over `w` seconds, centred.
pub fn smooth(t: &[f64], y: &[f64], w: f64) -> Vec<f64> {
    t.iter().map(|&tk| mean_over(t, y, tk - 0.5 * w, tk + 0.5 * w)).collect()
}

/// Peak of the running mean of `y` over `window` seconds, for t <= t_max, and its time.
pub fn windowed_peak(t: &[f64], y: &[f64], window: f64, t_max: f64) -> (f64, f64) {
    let (mut best, mut at) = (f64::NEG_INFINITY, 0.0);
    for k in 0..t.len() {
        if t[k] > t_max {
            break;
        }
        let m = mean_over(t, y, t[k] - 0.5 * window, t[k] + 0.5 * window);
        if m > best {
            (best, at) = (m, t[k]);
        }
    }
    (best, at)
}

/// Time integral of `f` over the history (trapezoids).
pub fn impulse(t: &[f64], f: &[f64]) -> f64 {
    (1..t.len()).map(|k| 0.5 * (f[k] + f[k - 1]) * (t[k] - t[k - 1])).sum()
}

/// RMS of a - b over rows with t in [t0, t1], relative to the RMS of b there.
pub fn rms_rel(t: &[f64], a: &[f64], b: &[f64], t0: f64, t1: f64) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..t.len() {
        if t[k] >= t0 && t[k] <= t1 {
            num += (a[k] - b[k]).powi(2);
            den += b[k] * b[k];
        }
    }
    (num / den.max(1e-300)).sqrt()
}

/// Least-squares slope of y over x.
pub fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = x.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// Least-squares line through (x, y), evaluated at `x0`.
pub fn line_at(x: &[f64], y: &[f64], x0: f64) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    my + slope(x, y) * (x0 - mx)
}

/// The largest |v| of 3-vectors.
pub fn max_norm(v: &[[f64; 3]]) -> f64 {
    v.iter().map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()).fold(0.0, f64::max)
}

/// The peak of the running mean of y(t) over a window w (a load cell's low-pass).
pub fn peak_of_mean(t: &[f64], y: &[f64], w: f64) -> f64 {
    smooth(t, y, w).into_iter().fold(0.0, f64::max)
}

/// The largest |y|.
pub fn peak_abs(y: &[f64]) -> f64 {
    y.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// The last entry of a history (NaN for an empty one).
pub fn last(y: &[f64]) -> f64 {
    y.last().copied().unwrap_or(f64::NAN)
}

/// Ratio of successive changes |y3 - y2| / |y2 - y1| of a three-level refinement and the
/// observed order log2 of its inverse (levels halving the spacing).
pub fn convergence(y: [f64; 3]) -> (f64, f64) {
    let (d1, d2) = ((y[1] - y[0]).abs(), (y[2] - y[1]).abs());
    (d2 / d1, (d1 / d2).log2())
}

/// The observed order p of `y` at spacings `h` (any ratios, coarse to fine), from
/// (y1 - y2) / (y2 - y3) = (h1^p - h2^p) / (h2^p - h3^p) (Roache 1998, "Verification and
/// Validation in Computational Science and Engineering", eq. 5.4.2 generalised to
/// unequal ratios), solved by bisection on p in [0.05, 8]; NaN when the changes differ
/// in sign (no monotone convergence) or no p in that range fits.
pub fn observed_order(h: [f64; 3], y: [f64; 3]) -> f64 {
    let r = (y[0] - y[1]) / (y[1] - y[2]);
    if !(r > 0.0 && r.is_finite()) {
        return f64::NAN;
    }
    let g = |p: f64| (h[0].powf(p) - h[1].powf(p)) / (h[1].powf(p) - h[2].powf(p)) - r;
    let (mut lo, mut hi) = (0.05, 8.0);
    if g(lo) * g(hi) > 0.0 {
        return f64::NAN;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if g(lo) * g(mid) <= 0.0 { hi = mid } else { lo = mid }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y = 1 + h^1.7 at spacings 0.025, 0.0167, 0.0125 gives back 1.7; alternating
    /// changes give NaN.
    #[test]
    fn observed_order_at_unequal_ratios() {
        let h = [0.025, 0.025 / 1.5, 0.0125];
        let y = h.map(|h: f64| 1.0 + h.powf(1.7));
        assert!((observed_order(h, y) - 1.7).abs() < 1e-9, "{}", observed_order(h, y));
        assert!(observed_order(h, [1.0, 2.0, 1.5]).is_nan());
    }

    #[test]
    fn windows_means_and_integrals_of_a_ramp() {
        let t: Vec<f64> = (0..=100).map(|k| k as f64 * 0.01).collect();
        let y: Vec<f64> = t.iter().map(|t| 2.0 * t).collect();
        assert!((mean_over(&t, &y, 0.2, 0.4) - 0.6).abs() < 1e-12);
        assert_eq!(mean_over(&t, &y, 2.0, 3.0), 0.0);
        assert!((impulse(&t, &y) - 1.0).abs() < 1e-12);
        assert!((slope(&t, &y) - 2.0).abs() < 1e-12);
        assert!((line_at(&t, &y, 3.0) - 6.0).abs() < 1e-12);
        assert!((interp(&t, &y, 0.555) - 1.11).abs() < 1e-12);
        assert_eq!((interp(&t, &y, -1.0), interp(&t, &y, 9.0)), (0.0, 2.0));
        let (p, at) = windowed_peak(&t, &y, 0.1, 0.5);
        assert!((p - 1.0).abs() < 1e-12 && at == 0.5, "{p} {at}");
        assert!(rms_rel(&t, &y, &y, 0.0, 1.0) == 0.0);
        let twice: Vec<f64> = y.iter().map(|v| 2.0 * v).collect();
        assert!((rms_rel(&t, &twice, &y, 0.0, 1.0) - 1.0).abs() < 1e-12);
        assert_eq!(smooth(&t, &y, 0.0), y);
    }

    #[test]
    fn convergence_of_a_second_order_sequence() {
        let (ratio, order) = convergence([1.0 + 0.16, 1.0 + 0.04, 1.0 + 0.01]);
        assert!((ratio - 0.25).abs() < 1e-9 && (order - 2.0).abs() < 1e-9);
        let (ratio, _) = convergence([1.0, 1.01, 1.03]);
        assert!(ratio > 1.0, "a diverging sequence fails a ratio <= 1");
        assert!(last(&[]).is_nan());
        assert_eq!(max_norm(&[[3.0, 0.0, 4.0], [1.0, 0.0, 0.0]]), 5.0);
    }
}
