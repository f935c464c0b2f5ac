//! Point clouds for the neighbour-search benchmarks, shared (by `#[path]`)
//! with the `multilevel_search` validation cases of xtask, so that both
//! measure the same clouds.

use ditch_math::Vector;

/// Uniform numbers in [0, 1) (xorshift64), reproducible from `seed`.
pub fn rng(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Points on a lattice of `dims` (one count per axis) with spacing `dx`
/// from `origin`, each jittered by up to ±0.2 dx.
pub fn block<V: Vector>(dims: &[usize], dx: f64, origin: V, u: &mut impl FnMut() -> f64) -> Vec<V> {
    let n: usize = dims.iter().product();
    (0..n)
        .map(|k| {
            let (mut x, mut k) = (origin, k);
            for (a, &m) in dims.iter().enumerate() {
                x[a] += dx * ((k % m) as f64 + 0.4 * (u() - 0.5));
                k /= m;
            }
            x
        })
        .collect()
}

/// Two scales and a uniform cloud (seed 7): a fine block (spacing 1,
/// radius `r`) with a coarse one beside it along +x, a mean spacing away
/// (spacing and radius times `ratio`); and a uniform block (spacing 1,
/// radius `r`). Returns (positions, radii) of the two-scale cloud, then of
/// the uniform one.
#[allow(clippy::type_complexity)]
pub fn two_scale<V: Vector>(
    fine: &[usize],
    coarse: &[usize],
    uniform: &[usize],
    r: f64,
    ratio: f64,
) -> ((Vec<V>, Vec<f64>), (Vec<V>, Vec<f64>)) {
    let mut u = rng(7);
    let mut pos = block::<V>(fine, 1.0, V::ZERO, &mut u);
    let mut radius = vec![r; pos.len()];
    let x0 = V::unit(0) * (fine[0] as f64 - 1.0 + 0.5 * (1.0 + ratio));
    pos.extend(block::<V>(coarse, ratio, x0, &mut u));
    radius.resize(pos.len(), ratio * r);
    let uni = block::<V>(uniform, 1.0, V::ZERO, &mut u);
    let uni_r = vec![r; uni.len()];
    ((pos, radius), (uni, uni_r))
}
