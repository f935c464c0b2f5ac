//! Ghost particles: mirror images of the particles near walls, made
//! automatically for any wall shape so that the colour is complete at walls
//! (Groenenboom & Siemann 2015, section 3.3: ghosts that "resemble the
//! reflection of the interior particles ... in the final configuration").
//!
//! A ghost is a particle reflected across the plane of one wall face whose
//! foot (the perpendicular projection) lies on that face; at edges and corners
//! these images are reflected again across the other walls within reach (up to
//! `DIM` reflections: the 3 images of a 2D corner, the 7 of a 3D one). An
//! image is kept only when it lies outside the region and is no nearer than
//! half a spacing to the particle or to another of its images (so coplanar
//! faces of a mesh and a finely faceted curve give one image, not several).
//! A ghost stores its source and its planes, so between neighbour rebuilds it
//! follows its source exactly.
//!
//! Across a periodic axis of a box the images are translations by the period
//! instead: of the particle and of each of its mirror images, for the particles
//! within reach of either face of that axis (the walls of a box are
//! perpendicular to the periodic axes, so translations and reflections commute).

use ditch_math::Face;
use rayon::prelude::*;

use crate::domain::Domain;
use crate::geom::FillDim;

/// Most images of one particle (a particle of a narrow 3D channel within reach
/// of five walls has 5 + 8 + 4 = 17).
pub(crate) const MAX_IMAGES: usize = 32;

/// Particles per rayon task in the ghost passes.
const MIN_LEN: usize = 1024;

/// One ghost: its source particle, the planes (wall faces) it is reflected across, in
/// order, and the periods it is then translated by along each axis.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct GhostMap {
    /// Index of the source particle.
    pub(crate) source: u32,
    planes: [u32; 3],
    n: u8,
    shift: [i8; 3],
}

impl GhostMap {
    /// The image of `x` under this ghost's reflections and translations.
    #[inline]
    pub(crate) fn apply<V: FillDim>(&self, domain: &Domain<V>, x: V) -> V {
        let mut g = x;
        for &p in &self.planes[..self.n as usize] {
            let (a, n) = domain.plane(p as usize);
            g -= n * (2.0 * (g - a).dot(n));
        }
        for a in 0..V::DIM {
            if self.shift[a] != 0 {
                g[a] += f64::from(self.shift[a]) * domain.period(a).unwrap_or(0.0);
            }
        }
        g
    }
}

/// The ghosts of a particle set, regenerated at each neighbour rebuild.
#[derive(Clone, Debug, Default)]
pub(crate) struct Ghosts {
    maps: Vec<GhostMap>,
    offsets: Vec<u32>,
}

impl Ghosts {
    /// The ghosts, grouped by ascending source.
    pub(crate) fn maps(&self) -> &[GhostMap] {
        &self.maps
    }

    /// Make the ghosts of particles `pos` (sizes `h`, spacing `h / h_factor`):
    /// images within `reach(h_i)` of a wall.
    pub(crate) fn regenerate<V: FillDim>(
        &mut self,
        domain: &Domain<V>,
        pos: &[V],
        h: &[f64],
        h_factor: f64,
        reach: impl Fn(f64) -> f64 + Sync,
    ) {
        let n = pos.len();
        let one = |i: usize, out: &mut [GhostMap; MAX_IMAGES]| {
            images(domain, i, pos[i], reach(h[i]).min(domain.walls().reach()), 0.5 * h[i] / h_factor, out)
        };
        // Count, prefix sum, fill: two passes over the images, no per-particle buffers.
        self.offsets.resize(n + 1, 0);
        self.offsets[0] = 0;
        self.offsets[1..].par_iter_mut().enumerate().with_min_len(MIN_LEN).for_each(|(i, c)| {
            *c = one(i, &mut [GhostMap::default(); MAX_IMAGES]) as u32;
        });
        for i in 0..n {
            self.offsets[i + 1] += self.offsets[i];
        }
        self.maps.resize(self.offsets[n] as usize, GhostMap::default());
        let offsets = &self.offsets;
        let mut rest: &mut [GhostMap] = &mut self.maps;
        // Split the output into one slice per particle-block, filled in parallel.
        let blocks: Vec<(usize, &mut [GhostMap])> = (0..n.div_ceil(MIN_LEN))
            .map(|b| {
                let (lo, hi) = (b * MIN_LEN, ((b + 1) * MIN_LEN).min(n));
                let len = (offsets[hi] - offsets[lo]) as usize;
                let (head, tail) = std::mem::take(&mut rest).split_at_mut(len);
                rest = tail;
                (lo, head)
            })
            .collect();
        blocks.into_par_iter().for_each(|(lo, out)| {
            let mut buf = [GhostMap::default(); MAX_IMAGES];
            let mut at = 0;
            for i in lo..(lo + MIN_LEN).min(n) {
                let m = one(i, &mut buf);
                out[at..at + m].copy_from_slice(&buf[..m]);
                at += m;
            }
        });
    }

    /// Write the ghosts' positions and sizes after the `n` particles of `pos` and `h`
    /// (both resized to `n` + ghosts).
    pub(crate) fn place<V: FillDim>(&self, domain: &Domain<V>, n: usize, pos: &mut Vec<V>, h: &mut Vec<f64>) {
        let total = n + self.maps.len();
        pos.resize(total, V::ZERO);
        h.resize(total, 0.0);
        let (p, g) = pos.split_at_mut(n);
        let (hp, hg) = h.split_at_mut(n);
        g.par_iter_mut().zip(hg.par_iter_mut()).zip(self.maps.par_iter()).with_min_len(MIN_LEN).for_each(
            |((x, hx), m)| {
                *x = m.apply(domain, p[m.source as usize]);
                *hx = hp[m.source as usize];
            },
        );
    }
}

/// The images of particle `i` at `x` within `r` of a wall, into `out`; returns how many.
fn images<V: FillDim>(domain: &Domain<V>, i: usize, x: V, r: f64, tol: f64, out: &mut [GhostMap; MAX_IMAGES]) -> usize {
    let mut pts = [V::ZERO; MAX_IMAGES];
    let mut m = 0;
    let add = |g: V, map: GhostMap, pts: &mut [V; MAX_IMAGES], out: &mut [GhostMap; MAX_IMAGES], m: &mut usize| {
        if *m == MAX_IMAGES || (g - x).norm() < tol || pts[..*m].iter().any(|&p| (p - g).norm() < tol) {
            return;
        }
        if domain.inside(g) {
            return;
        }
        pts[*m] = g;
        out[*m] = map;
        *m += 1;
    };
    // One reflection: across the faces whose perpendicular foot lies on the face.
    domain.walls().for_each_candidate(x, |k, face| {
        let (c, _) = face.closest(x);
        let d = (x - c).norm();
        if d >= r {
            return;
        }
        let (a, nrm) = domain.plane(k);
        let s = (x - a).dot(nrm);
        let foot = x - nrm * s;
        if (foot - c).norm() > 1e-9 * r {
            return;
        }
        let map = GhostMap { source: i as u32, planes: [k as u32, 0, 0], n: 1, shift: [0; 3] };
        add(x - nrm * (2.0 * s), map, &mut pts, out, &mut m);
    });
    // Further reflections of those images across the other walls within reach (edges, corners).
    let mut lo = 0;
    for level in 1..V::DIM {
        let hi = m;
        for q in lo..hi {
            let (g, base) = (pts[q], out[q]);
            domain.walls().for_each_candidate(g, |k, face| {
                if (g - face.closest(g).0).norm() >= r {
                    return;
                }
                let (a, nrm) = domain.plane(k);
                let mut map = base;
                map.planes[level] = k as u32;
                map.n = level as u8 + 1;
                add(g - nrm * (2.0 * (g - a).dot(nrm)), map, &mut pts, out, &mut m);
            });
        }
        lo = hi;
    }
    // Translations by one period along each periodic axis, toward each of its faces within
    // `r` (both, in a period shorter than 2 r): of the particle, its mirror images and the
    // images made along earlier axes.
    let b = domain.bbox();
    for a in 0..V::DIM {
        let Some(l) = domain.period(a) else { continue };
        let m0 = m;
        for (s, near) in [(1i8, x[a] - b.min[a] < r), (-1, b.max[a] - x[a] < r)] {
            if !near {
                continue;
            }
            for q in 0..=m0 {
                let (mut g, mut map) =
                    if q == m0 { (x, GhostMap { source: i as u32, ..GhostMap::default() }) } else { (pts[q], out[q]) };
                map.shift[a] = s;
                g[a] += f64::from(s) * l;
                add(g, map, &mut pts, out, &mut m);
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::DomainSpec;
    use ditch_math::{DVec2, DVec3};

    #[test]
    fn corner_particles_get_all_corner_images() {
        let spec = DomainSpec::Box { min: vec![0.0, 0.0], max: vec![1.0, 1.0] };
        let d = Domain::<DVec2>::new(&spec, &[], 0.5, 0.5).unwrap();
        let mut g = Ghosts::default();
        let pos = vec![DVec2::new(0.1, 0.2), DVec2::new(0.5, 0.5), DVec2::new(0.5, 0.9)];
        g.regenerate(&d, &pos, &[0.1; 3], 1.0, |h| 2.5 * h);
        let src: Vec<u32> = g.maps().iter().map(|m| m.source).collect();
        assert_eq!(src, vec![0, 0, 0, 2]);
        let (mut p, mut h) = (pos.clone(), vec![0.1; 3]);
        g.place(&d, 3, &mut p, &mut h);
        let mut img: Vec<[i64; 2]> =
            p[3..6].iter().map(|q| [(q.x * 10.0).round() as i64, (q.y * 10.0).round() as i64]).collect();
        img.sort();
        assert_eq!(img, vec![[-1, -2], [-1, 2], [1, -2]]);
        assert!((p[6] - DVec2::new(0.5, 1.1)).length() < 1e-12);

        let spec = DomainSpec::Box { min: vec![0.0; 3], max: vec![1.0; 3] };
        let d = Domain::<DVec3>::new(&spec, &[], 0.5, 0.5).unwrap();
        let pos = vec![DVec3::new(0.1, 0.15, 0.2)];
        g.regenerate(&d, &pos, &[0.15], 1.0, |h| 2.0 * h);
        assert_eq!(g.maps().len(), 7, "two triangles per box side give one image per side");

        // Periodic in x over 0.3 with reach 0.2: a particle at x = 0.15 is within reach of
        // both faces and has an image on each side (and their floor mirrors).
        let spec = DomainSpec::Box { min: vec![0.0, 0.0], max: vec![0.3, 1.0] };
        let d = Domain::<DVec2>::new(&spec, &[0], 0.5, 0.5).unwrap();
        g.regenerate(&d, &[DVec2::new(0.15, 0.1)], &[0.1], 1.0, |h| 2.0 * h);
        let (mut p, mut h) = (vec![DVec2::new(0.15, 0.1)], vec![0.1]);
        g.place(&d, 1, &mut p, &mut h);
        let mut img: Vec<[i64; 2]> =
            p[1..].iter().map(|q| [(q.x * 100.0).round() as i64, (q.y * 100.0).round() as i64]).collect();
        img.sort();
        assert_eq!(img, vec![[-15, -10], [-15, 10], [15, -10], [45, -10], [45, 10]]);
    }
}
