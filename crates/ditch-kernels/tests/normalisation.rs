//! Kernel normalisation invariants on fine lattices (proptest over the lattice offset and h).

use ditch_kernels::{CubicSpline, Kernel, Wendland};
use ditch_math::{DVec2, DVec3, Vector};
use proptest::prelude::*;

/// Sum of W and of grad W over a lattice of spacing dx around `x0`, times the cell volume.
fn lattice_moments<K: Kernel, V: Vector>(x0: V, h: f64, dx: f64) -> (f64, V) {
    let n = (K::SUPPORT * h / dx).ceil() as i64 + 1;
    let mut sum = 0.0;
    let mut grad = V::ZERO;
    let mut idx = vec![-n; V::DIM];
    loop {
        let mut x = V::ZERO;
        for a in 0..V::DIM {
            x[a] = idx[a] as f64 * dx;
        }
        let rij = x0 - x;
        let r = rij.norm();
        sum += K::w::<V>(r, h);
        grad += K::grad(rij, r, h);
        // odometer increment over the lattice
        let mut a = 0;
        loop {
            if a == V::DIM {
                let vol = dx.powi(V::DIM as i32);
                return (sum * vol, grad * vol);
            }
            idx[a] += 1;
            if idx[a] <= n {
                break;
            }
            idx[a] = -n;
            a += 1;
        }
    }
}

fn check<K: Kernel, V: Vector>(x0: V, h: f64, dx: f64) -> Result<(), TestCaseError> {
    let (s, g) = lattice_moments::<K, V>(x0, h, dx);
    prop_assert!((s - 1.0).abs() < 1e-6, "integral of W = {s}");
    // grad W scales as 1/h: compare h |integral of grad W| with 1e-6.
    prop_assert!(g.norm() * h < 1e-6, "integral of grad W = {g:?}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    #[test]
    fn kernels_normalised_in_2d(ox in 0.0..1.0f64, oz in 0.0..1.0f64, h in 0.001..10.0f64) {
        let dx = h / 32.0;
        let x0 = DVec2::new(ox, oz) * dx;
        check::<Wendland, DVec2>(x0, h, dx)?;
        check::<CubicSpline, DVec2>(x0, h, dx)?;
    }

    #[test]
    fn kernels_normalised_in_3d(ox in 0.0..1.0f64, oy in 0.0..1.0f64, oz in 0.0..1.0f64, h in 0.001..10.0f64) {
        let dx = h / 24.0;
        let x0 = DVec3::new(ox, oy, oz) * dx;
        check::<Wendland, DVec3>(x0, h, dx)?;
        check::<CubicSpline, DVec3>(x0, h, dx)?;
    }
}
