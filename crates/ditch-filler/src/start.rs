//! Start positions: as many particles as the size field asks for, placed by
//! error diffusion over an adaptive grid of cells, so that their local
//! density already follows dx(x)^-DIM.
//!
//! The bounding box is cut into cells about `dx_max` wide (a whole number
//! along each axis); a cell that should hold more than 1.5 particles
//! (`cell volume / dx(centre)^DIM`) is halved along every axis, recursively.
//! The leaves inside the domain are visited in order (children in Morton
//! order) and each gets the particles its expected count carries the running
//! sum across: the count is the integral of dx^-DIM to within one particle. A
//! uniform field in a box whose sides are whole multiples of dx gives the
//! cubic lattice of cell centres.

use crate::domain::Domain;
use crate::error::FillError;
use crate::geom::FillDim;
use crate::size::Size;

/// Largest recursion depth of the cell grid.
const MAX_DEPTH: u32 = 24;

/// The start positions; `jitter` places each particle at a random point of its
/// cell (deterministic from the seed) instead of the cell centre.
pub(crate) fn positions<V: FillDim>(
    domain: &Domain<V>,
    size: &Size<V>,
    h_factor: f64,
    jitter: Option<u64>,
    max_particles: usize,
) -> Result<Vec<V>, FillError> {
    let st = diffuse(domain, size, h_factor, jitter, max_particles, false)?;
    if st.out.len() > max_particles {
        return Err(FillError::TooManyParticles { needed: st.expected.round() as usize, limit: max_particles });
    }
    if st.out.is_empty() {
        return Err(FillError::Empty { volume: domain.volume(), h_min: size.bounds().0 });
    }
    Ok(st.out)
}

/// How many particles [`positions`] would place, without placing them (nor any limit on the count).
pub(crate) fn count<V: FillDim>(domain: &Domain<V>, size: &Size<V>, h_factor: f64) -> Result<usize, FillError> {
    Ok(diffuse(domain, size, h_factor, None, usize::MAX, true)?.placed)
}

/// The error diffusion over the adaptive grid; with `count_only` the positions are counted, not kept.
fn diffuse<'a, V: FillDim>(
    domain: &'a Domain<V>,
    size: &'a Size<V>,
    h_factor: f64,
    jitter: Option<u64>,
    max_particles: usize,
    count_only: bool,
) -> Result<State<'a, V>, FillError> {
    let bbox = domain.bbox();
    let ext = bbox.extent();
    let dx_max = size.bounds().1 / h_factor;
    let mut counts = [1usize; 3];
    let mut cell = V::ZERO;
    let mut total_cells = 1.0;
    for a in 0..V::DIM {
        counts[a] = ((ext[a] / dx_max).round() as usize).max(1);
        cell[a] = ext[a] / counts[a] as f64;
        total_cells *= counts[a] as f64;
    }
    if !count_only && total_cells > 4.0 * max_particles as f64 + 1e6 {
        return Err(FillError::TooManyParticles { needed: total_cells as usize, limit: max_particles });
    }
    let mut st = State {
        domain,
        size,
        h_factor,
        jitter,
        acc: 0.0,
        expected: 0.0,
        leaf: 0,
        out: Vec::new(),
        placed: 0,
        count_only,
        max_particles,
    };
    for i in 0..counts[0] {
        for j in 0..counts[1] {
            for k in 0..counts[2] {
                let mut lo = bbox.min;
                let idx = [i, j, k];
                for a in 0..V::DIM {
                    lo[a] += idx[a] as f64 * cell[a];
                }
                st.visit(lo, cell, 0);
            }
        }
    }
    Ok(st)
}

struct State<'a, V: FillDim> {
    domain: &'a Domain<V>,
    size: &'a Size<V>,
    h_factor: f64,
    jitter: Option<u64>,
    /// Running error of the diffusion.
    acc: f64,
    /// Sum of the expected counts.
    expected: f64,
    leaf: u64,
    out: Vec<V>,
    /// Particles placed (kept in `out` unless `count_only`).
    placed: usize,
    count_only: bool,
    max_particles: usize,
}

impl<V: FillDim> State<'_, V> {
    fn visit(&mut self, lo: V, cell: V, depth: u32) {
        let centre = lo + cell * 0.5;
        let dx = self.size.eval(centre) / self.h_factor;
        let vol: f64 = (0..V::DIM).map(|a| cell[a]).product();
        let e = vol / dx.powi(V::DIM as i32);
        if e > 1.5 && depth < MAX_DEPTH {
            let half = cell * 0.5;
            for child in 0..(1usize << V::DIM) {
                let mut l = lo;
                for a in 0..V::DIM {
                    if child >> (V::DIM - 1 - a) & 1 == 1 {
                        l[a] += half[a];
                    }
                }
                self.visit(l, half, depth + 1);
            }
            return;
        }
        if !self.domain.inside(centre) {
            return;
        }
        self.expected += e;
        if self.out.len() > self.max_particles {
            return;
        }
        self.acc += e;
        let k = self.acc.round().max(0.0) as usize;
        self.acc -= k as f64;
        self.placed += k;
        if self.count_only {
            return;
        }
        for m in 0..k {
            self.leaf += 1;
            let p = match self.jitter {
                None if k == 1 => centre,
                None => {
                    let mut p = centre;
                    p[0] = lo[0] + cell[0] * (m as f64 + 0.5) / k as f64;
                    p
                }
                Some(seed) => {
                    let mut p = lo;
                    for a in 0..V::DIM {
                        p[a] += cell[a] * unit(seed, self.leaf * 3 + a as u64);
                    }
                    if self.domain.inside(p) { p } else { centre }
                }
            };
            self.out.push(p);
        }
    }
}

/// A uniform number in [0.05, 0.95) from a seed and a counter (SplitMix64, Steele et al. 2014).
fn unit(seed: u64, k: u64) -> f64 {
    let mut z = seed.wrapping_add(k.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    0.05 + 0.9 * (z >> 11) as f64 / (1u64 << 53) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::DomainSpec;
    use crate::size::SizeSpec;
    use ditch_math::{DVec2, DVec3};

    #[test]
    fn uniform_box_gives_the_cubic_lattice() {
        let d =
            Domain::<DVec2>::new(&DomainSpec::Box { min: vec![0.0, 0.0], max: vec![1.0, 0.5] }, &[], 0.1, 0.1).unwrap();
        let s = Size::<DVec2>::new(&SizeSpec::Constant(0.13), 1.3).unwrap();
        let p = positions(&d, &s, 1.3, None, 1000).unwrap();
        assert_eq!(p.len(), 50);
        assert!((p[0] - DVec2::new(0.05, 0.05)).length() < 1e-12);
    }

    #[test]
    fn ramp_count_matches_the_integral() {
        let d = Domain::<DVec3>::new(&DomainSpec::Box { min: vec![0.0; 3], max: vec![1.0; 3] }, &[], 0.1, 0.1).unwrap();
        let spec =
            SizeSpec::Ramp { from: 0.05, to: 0.2, origin: vec![0.0; 3], direction: vec![1.0, 0.0, 0.0], length: 1.0 };
        let s = Size::<DVec3>::new(&spec, 1.0).unwrap();
        let p = positions(&d, &s, 1.0, Some(7), 1_000_000).unwrap();
        // integral of (0.05 (1 + 3x))^-3 over the unit cube = (1 - 1/16) / (6 * 0.05^3)
        let exact = (1.0 - 1.0 / 16.0) / (6.0 * 0.05f64.powi(3));
        assert!((p.len() as f64 / exact - 1.0).abs() < 0.02, "{} vs {exact}", p.len());
        assert_eq!(count(&d, &s, 1.0).unwrap(), positions(&d, &s, 1.0, None, 1_000_000).unwrap().len());
        let e = positions(&d, &s, 1.0, None, 100).unwrap_err();
        assert!(matches!(e, FillError::TooManyParticles { .. }), "{e}");
    }
}
