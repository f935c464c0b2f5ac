//! [`NeighbourList`] (CSR) and [`VerletSearch`] (Verlet pair list with a skin).

use std::ops::Range;

use ditch_math::Vector;
use rayon::prelude::*;

use crate::grid::CellGrid;

/// Particles per rayon task in the neighbour passes.
const BLOCK: usize = 256;
/// Particles per rayon task in the cheap per-particle passes.
const MIN_LEN: usize = 4096;

/// A compressed (CSR) neighbour list: for particle `i`, its neighbours are
/// `indices[offsets[i]..offsets[i + 1]]`, every `j != i`, sorted ascending.
///
/// The fixed order makes sums over neighbours bit-identical whatever the
/// number of threads. The list is symmetric: `j` is a neighbour of `i` exactly
/// when `i` is one of `j`, so every unordered pair is stored twice.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct NeighbourList {
    offsets: Vec<u32>,
    indices: Vec<u32>,
}

impl NeighbourList {
    /// An empty list (no particles).
    pub fn new() -> Self {
        Self {
            offsets: vec![0],
            indices: Vec::new(),
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// True when the list holds no particles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of stored (i, j) entries: twice the number of unordered pairs.
    pub fn n_pairs(&self) -> usize {
        self.indices.len()
    }

    /// The neighbours of particle `i`, ascending.
    #[inline]
    pub fn neighbours(&self, i: usize) -> &[u32] {
        &self.indices[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Offsets into [`NeighbourList::indices`], `len() + 1` entries, starting at 0.
    pub fn offsets(&self) -> &[u32] {
        &self.offsets
    }

    /// All neighbour indices, particle after particle.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }
}

/// A Verlet pair list with a skin, rebuilt only when particles moved enough.
///
/// Pair criterion at build time: `|x_i - x_j| < 0.5 (R_i + R_j) + skin`,
/// where `R_i` is the interaction radius of particle `i` (the kernel support,
/// 2 h_i for a Wendland kernel). Between rebuilds the list holds every pair
/// with `|x_i - x_j| < 0.5 (R_i + R_j)` as long as every particle moved by at
/// most `skin / 2` (and radii grew by at most `skin` minus twice the
/// displacement); [`VerletSearch::update`] checks exactly that.
///
/// The build uses a [`CellGrid`] with cells of edge `max R + skin`, runs in
/// parallel with rayon (count pass, prefix sum, fill pass into disjoint slices)
/// and gives the same list whatever the thread count. Buffers are reused across
/// rebuilds; `update` does not allocate when nothing needs rebuilding.
///
/// After the particles are reordered (for example with
/// [`crate::cell_sort_permutation`]), call [`VerletSearch::rebuild`]: the list
/// refers to particle indices.
#[derive(Clone, Debug)]
pub struct VerletSearch<V> {
    skin: f64,
    grid: CellGrid<V>,
    list: NeighbourList,
    /// Positions and radii at the last build.
    x_ref: Vec<V>,
    r_ref: Vec<f64>,
    /// Positions and radii in cell order (scratch of the build).
    spos: Vec<V>,
    srad: Vec<f64>,
    built: bool,
    n_rebuilds: u64,
    n_updates: u64,
}

impl<V: Vector> VerletSearch<V> {
    /// A search with the given skin (a length, >= 0); nothing is built until
    /// the first [`VerletSearch::update`] or [`VerletSearch::rebuild`].
    ///
    /// # Panics
    /// If `skin` is negative or not finite.
    pub fn new(skin: f64) -> Self {
        assert!(
            skin >= 0.0 && skin.is_finite(),
            "skin must be >= 0 and finite, got {skin}"
        );
        Self {
            skin,
            grid: CellGrid::new(),
            list: NeighbourList::new(),
            x_ref: Vec::new(),
            r_ref: Vec::new(),
            spos: Vec::new(),
            srad: Vec::new(),
            built: false,
            n_rebuilds: 0,
            n_updates: 0,
        }
    }

    /// The skin.
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// The neighbour list of the last build.
    pub fn list(&self) -> &NeighbourList {
        &self.list
    }

    /// The cell grid of the last build (over the positions of that build,
    /// cells of edge `max R + skin` at least).
    pub fn grid(&self) -> &CellGrid<V> {
        &self.grid
    }

    /// How many times the list was built.
    pub fn n_rebuilds(&self) -> u64 {
        self.n_rebuilds
    }

    /// How many times [`VerletSearch::update`] was called.
    pub fn n_updates(&self) -> u64 {
        self.n_updates
    }

    /// Largest `|x_i - x_i,build| + 0.5 max(R_i - R_i,build, 0)` since the
    /// last build (infinite when never built, the count changed, or a value is
    /// NaN). The list is valid while this is at most `skin / 2`.
    pub fn staleness(&self, pos: &[V], radius: &[f64]) -> f64 {
        if !self.built || pos.len() != self.x_ref.len() || radius.len() != pos.len() {
            return f64::INFINITY;
        }
        pos.par_iter()
            .zip(&self.x_ref[..])
            .zip(radius.par_iter().zip(&self.r_ref[..]))
            .with_min_len(MIN_LEN)
            .map(|((&x, &x0), (&r, &r0))| {
                let e = (x - x0).norm() + 0.5 * (r - r0).max(0.0);
                if e.is_nan() { f64::INFINITY } else { e }
            })
            .reduce(|| 0.0, f64::max)
    }

    /// Rebuild the list if the particle count changed or the largest
    /// displacement since the last build (plus half the radius growth) exceeds
    /// `skin / 2`; returns true when it rebuilt.
    ///
    /// # Panics
    /// As [`VerletSearch::rebuild`].
    pub fn update(&mut self, pos: &[V], radius: &[f64]) -> bool {
        self.n_updates += 1;
        if self.staleness(pos, radius) <= 0.5 * self.skin {
            return false;
        }
        self.rebuild(pos, radius);
        true
    }

    /// Build the list now.
    ///
    /// # Panics
    /// If `radius.len() != pos.len()`, a radius is negative or not finite, or
    /// the list would hold `u32::MAX` entries or more.
    pub fn rebuild(&mut self, pos: &[V], radius: &[f64]) {
        let n = pos.len();
        assert_eq!(radius.len(), n, "one radius per particle");
        let (r_min, r_max) = radius
            .par_iter()
            .with_min_len(MIN_LEN)
            .fold(
                || (f64::INFINITY, 0.0f64),
                |(a, b), &r| (a.min(r), b.max(r)),
            )
            .reduce(
                || (f64::INFINITY, 0.0),
                |(a, b), (c, d)| (a.min(c), b.max(d)),
            );
        assert!(
            n == 0 || (r_min >= 0.0 && r_max.is_finite() && !radius.iter().any(|r| r.is_nan())),
            "radii must be >= 0 and finite (min {r_min}, max {r_max})"
        );
        let cut_max = r_max + self.skin;
        self.grid
            .build(pos, if cut_max > 0.0 { cut_max } else { 1.0 });

        // Positions and radii in cell order: the inner loop reads them contiguously.
        let order = self.grid.sorted_indices();
        self.spos.resize(n, V::ZERO);
        self.srad.resize(n, 0.0);
        self.spos
            .par_iter_mut()
            .zip(self.srad.par_iter_mut())
            .zip(order.par_iter())
            .with_min_len(MIN_LEN)
            .for_each(|((x, r), &i)| {
                *x = pos[i as usize];
                *r = radius[i as usize];
            });

        let ctx = Ctx {
            grid: &self.grid,
            order,
            spos: &self.spos,
            srad: &self.srad,
            pos,
            radius,
            skin: self.skin,
            r_max,
        };
        // Count pass.
        let offsets = &mut self.list.offsets;
        offsets.resize(n + 1, 0);
        offsets[0] = 0;
        offsets[1..]
            .par_iter_mut()
            .enumerate()
            .with_min_len(BLOCK)
            .for_each(|(i, c)| {
                let mut m = 0u32;
                ctx.visit(i, |_| m += 1);
                *c = m;
            });
        // Prefix sum.
        let mut total = 0u64;
        for c in offsets[1..].iter_mut() {
            total += u64::from(*c);
            assert!(
                total < u64::from(u32::MAX),
                "neighbour list too long for u32 offsets"
            );
            *c = total as u32;
        }
        // Fill pass into disjoint slices, each sorted.
        let indices = &mut self.list.indices;
        indices.resize(total as usize, 0);
        fill(&ctx, 0..n, indices, offsets);

        self.x_ref.clear();
        self.x_ref.extend_from_slice(pos);
        self.r_ref.clear();
        self.r_ref.extend_from_slice(radius);
        self.built = true;
        self.n_rebuilds += 1;
    }
}

/// What a neighbour pass reads.
struct Ctx<'a, V> {
    grid: &'a CellGrid<V>,
    order: &'a [u32],
    spos: &'a [V],
    srad: &'a [f64],
    pos: &'a [V],
    radius: &'a [f64],
    skin: f64,
    r_max: f64,
}

impl<V: Vector> Ctx<'_, V> {
    /// Call `f(j)` for every `j != i` within `0.5 (R_i + R_j) + skin` of `i`, in cell order.
    #[inline]
    fn visit(&self, i: usize, mut f: impl FnMut(u32)) {
        let (xi, ri) = (self.pos[i], self.radius[i]);
        let search = 0.5 * (ri + self.r_max) + self.skin;
        let skin = self.skin;
        self.grid.for_each_run(xi, search, |run| {
            let (sp, sr, so) = (
                &self.spos[run.clone()],
                &self.srad[run.clone()],
                &self.order[run],
            );
            for k in 0..sp.len() {
                let c = 0.5 * (ri + sr[k]) + skin;
                if (sp[k] - xi).norm2() < c * c && so[k] as usize != i {
                    f(so[k]);
                }
            }
        });
    }
}

/// Fill the neighbours of particles `range` into `out` (which starts at
/// `offsets[range.start]`), splitting the work with `rayon::join`.
fn fill<V: Vector>(ctx: &Ctx<'_, V>, range: Range<usize>, out: &mut [u32], offsets: &[u32]) {
    if range.len() <= BLOCK {
        let base = offsets[range.start] as usize;
        for i in range {
            let s = &mut out[offsets[i] as usize - base..offsets[i + 1] as usize - base];
            let mut w = 0;
            ctx.visit(i, |j| {
                s[w] = j;
                w += 1;
            });
            debug_assert_eq!(w, s.len());
            s.sort_unstable();
        }
        return;
    }
    let mid = range.start + range.len() / 2;
    let (left, right) = out.split_at_mut((offsets[mid] - offsets[range.start]) as usize);
    rayon::join(
        || fill(ctx, range.start..mid, left, offsets),
        || fill(ctx, mid..range.end, right, offsets),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use ditch_math::{DVec2, DVec3};

    fn brute<V: Vector>(pos: &[V], radius: &[f64], skin: f64) -> Vec<Vec<u32>> {
        (0..pos.len())
            .map(|i| {
                (0..pos.len())
                    .filter(|&j| {
                        let c = 0.5 * (radius[i] + radius[j]) + skin;
                        j != i && (pos[j] - pos[i]).norm2() < c * c
                    })
                    .map(|j| j as u32)
                    .collect()
            })
            .collect()
    }

    fn as_vecs(l: &NeighbourList) -> Vec<Vec<u32>> {
        (0..l.len()).map(|i| l.neighbours(i).to_vec()).collect()
    }

    #[test]
    fn lattice_2d_counts() {
        // 10 x 10 lattice, dx = 1, R = 1.5: 4 edge + 4 diagonal neighbours inside.
        let pos: Vec<DVec2> = (0..100)
            .map(|k| DVec2::new((k % 10) as f64, (k / 10) as f64))
            .collect();
        let r = vec![1.5; 100];
        let mut s = VerletSearch::new(0.0);
        assert!(s.update(&pos, &r));
        assert_eq!(s.list().neighbours(55), &[44, 45, 46, 54, 56, 64, 65, 66]);
        assert_eq!(s.list().neighbours(0), &[1, 10, 11]);
        assert_eq!(as_vecs(s.list()), brute(&pos, &r, 0.0));
        assert!(!s.update(&pos, &r), "nothing moved");
        assert_eq!((s.n_rebuilds(), s.n_updates()), (1, 2));
    }

    #[test]
    fn update_triggers_on_displacement_count_and_radius_growth() {
        let pos: Vec<DVec3> = (0..64)
            .map(|k| DVec3::new((k % 4) as f64, ((k / 4) % 4) as f64, (k / 16) as f64))
            .collect();
        let mut r = vec![1.2; 64];
        let mut s = VerletSearch::new(0.2);
        assert!(s.update(&pos, &r));
        let mut moved = pos.clone();
        moved[3].x += 0.099;
        assert!(!s.update(&moved, &r));
        moved[3].x += 0.002;
        assert!(s.update(&moved, &r));
        r[5] += 0.21; // half the growth, 0.105 > 0.1
        assert!(s.update(&moved, &r));
        assert!(s.update(&moved[..63], &r[..63]));
        assert_eq!(s.list().len(), 63);
        assert_eq!(s.n_rebuilds(), 4);
    }

    #[test]
    fn empty_and_zero_radius() {
        let mut s = VerletSearch::<DVec2>::new(0.0);
        assert!(s.update(&[], &[]));
        assert!(s.list().is_empty() && s.list().n_pairs() == 0);
        let p = [DVec2::ZERO, DVec2::ZERO];
        s.rebuild(&p, &[0.0, 0.0]);
        assert_eq!(s.list().n_pairs(), 0);
    }

    #[test]
    fn rebuild_reuses_buffers() {
        let pos: Vec<DVec2> = (0..400)
            .map(|k| DVec2::new((k % 20) as f64, (k / 20) as f64))
            .collect();
        let r = vec![2.6; 400];
        let mut s = VerletSearch::new(0.3);
        s.rebuild(&pos, &r);
        let p0 = (
            s.list.indices.as_ptr(),
            s.list.offsets.as_ptr(),
            s.spos.as_ptr(),
            s.x_ref.as_ptr(),
        );
        let shifted: Vec<DVec2> = pos.iter().map(|&x| x + DVec2::new(0.5, 0.0)).collect();
        assert!(s.update(&shifted, &r));
        assert_eq!(
            p0,
            (
                s.list.indices.as_ptr(),
                s.list.offsets.as_ptr(),
                s.spos.as_ptr(),
                s.x_ref.as_ptr()
            )
        );
    }
}
