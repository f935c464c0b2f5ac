//! [`NeighbourList`] (CSR) and [`VerletSearch`] (Verlet pair list with a skin).

use std::ops::Range;

use ditch_math::Vector;
use rayon::prelude::*;

use crate::grid::CellGrid;

/// Particles per rayon task in the neighbour passes.
const BLOCK: usize = 256;
/// Particles per rayon task in the cheap per-particle passes.
const MIN_LEN: usize = 4096;
/// Cell edge as a fraction of the largest cut-off `max R + skin`.
const CELL_FRACTION: f64 = 0.5;

/// A compressed (CSR) neighbour list: for particle `i`, its neighbours are
/// `indices[offsets[i]..offsets[i + 1]]`, every `j != i`, sorted ascending.
///
/// The fixed order makes sums over neighbours bit-identical whatever the
/// number of threads. The list is symmetric: `j` is a neighbour of `i` exactly
/// when `i` is one of `j`, so every unordered pair is stored twice.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NeighbourList {
    offsets: Vec<u32>,
    indices: Vec<u32>,
}

impl Default for NeighbourList {
    fn default() -> Self {
        Self::new()
    }
}

impl NeighbourList {
    /// An empty list (no particles).
    pub fn new() -> Self {
        Self { offsets: vec![0], indices: Vec::new() }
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
/// For memory locality keep the particles in cell order: reorder every
/// per-particle array by `grid().sorted_indices()` (or
/// [`crate::cell_sort_permutation`]) with [`crate::apply_permutation`] every few
/// rebuilds. In the grid's own order the neighbours come out already sorted
/// and the build is about twice as fast. After a reorder call
/// [`VerletSearch::rebuild`]: the list refers to particle indices.
#[derive(Clone, Debug)]
pub struct VerletSearch<V> {
    skin: f64,
    grid: CellGrid<V>,
    list: NeighbourList,
    /// Positions and radii at the last build.
    x_ref: Vec<V>,
    r_ref: Vec<f64>,
    /// Coordinates (`DIM` columns) and radii in cell order (scratch of the build).
    scoord: Vec<f64>,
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
        assert!(skin >= 0.0 && skin.is_finite(), "skin must be >= 0 and finite, got {skin}");
        Self {
            skin,
            grid: CellGrid::new(),
            list: NeighbourList::new(),
            x_ref: Vec::new(),
            r_ref: Vec::new(),
            scoord: Vec::new(),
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
            .fold(|| (f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)))
            .reduce(|| (f64::INFINITY, 0.0), |(a, b), (c, d)| (a.min(c), b.max(d)));
        assert!(
            n == 0 || (r_min >= 0.0 && r_max.is_finite() && !radius.iter().any(|r| r.is_nan())),
            "radii must be >= 0 and finite (min {r_min}, max {r_max})"
        );
        let cut_max = r_max + self.skin;
        let cell = if cut_max > 0.0 { CELL_FRACTION * cut_max } else { 1.0 };
        self.grid.build(pos, cell);

        // Coordinates (one column per axis) and radii in cell order: the inner
        // loop reads them contiguously and the count pass vectorises.
        let order = self.grid.sorted_indices();
        self.scoord.resize(V::DIM * n, 0.0);
        self.srad.resize(n, 0.0);
        if n > 0 {
            for (a, col) in self.scoord.chunks_exact_mut(n).enumerate() {
                col.par_iter_mut()
                    .zip(order.par_iter())
                    .with_min_len(MIN_LEN)
                    .for_each(|(x, &i)| *x = pos[i as usize][a]);
            }
        }
        self.srad
            .par_iter_mut()
            .zip(order.par_iter())
            .with_min_len(MIN_LEN)
            .for_each(|(r, &i)| *r = radius[i as usize]);

        let ctx = Ctx {
            grid: &self.grid,
            order,
            scoord: &self.scoord,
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
        offsets[1..].par_iter_mut().enumerate().with_min_len(BLOCK).for_each(|(i, c)| *c = ctx.count(i));
        // Prefix sum.
        let mut total = 0u64;
        for c in offsets[1..].iter_mut() {
            total += u64::from(*c);
            assert!(total < u64::from(u32::MAX), "neighbour list too long for u32 offsets");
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
    /// `DIM` columns of `n` coordinates, in cell order.
    scoord: &'a [f64],
    srad: &'a [f64],
    pos: &'a [V],
    radius: &'a [f64],
    skin: f64,
    r_max: f64,
}

impl<V: Vector> Ctx<'_, V> {
    /// Call `f(run, view)` for every run of candidate slots near particle `i`
    /// (`i`'s own slot included); `view.pass(k)` tells whether slot `k` is a
    /// neighbour. The values `f` returns are summed.
    #[inline]
    fn scan<const D: usize>(&self, i: usize, mut f: impl FnMut(Range<usize>, &Run<'_, D>) -> u32) -> u32 {
        let n = self.order.len();
        let (x, ri) = (self.pos[i], self.radius[i]);
        let search = 0.5 * (ri + self.r_max) + self.skin;
        let mut total = 0;
        self.grid.for_each_run(x, search, |run| {
            let view = Run {
                cols: std::array::from_fn(|a| &self.scoord[a * n + run.start..a * n + run.end]),
                rad: &self.srad[run.clone()],
                base: run.start,
                xi: std::array::from_fn(|a| x[a]),
                ri,
                skin: self.skin,
            };
            total += f(run, &view);
        });
        total
    }

    /// Number of neighbours `j != i` of particle `i`.
    #[inline]
    fn count(&self, i: usize) -> u32 {
        let m = match V::DIM {
            1 => self.count_d::<1>(i),
            2 => self.count_d::<2>(i),
            _ => self.count_d::<3>(i),
        };
        // A finite `i` was scanned once itself (its cell is always covered) and
        // passed when 0 < (R_i + skin)^2; a non-finite one scans nothing.
        let c = 0.5 * (self.radius[i] + self.radius[i]) + self.skin;
        m - u32::from(self.pos[i].is_finite_v() && 0.0 < c * c)
    }

    #[inline]
    fn count_d<const D: usize>(&self, i: usize) -> u32 {
        self.scan::<D>(i, |run, v| run.map(|k| u32::from(v.pass(k))).sum())
    }

    /// Write the neighbours `j != i` of particle `i` into `out` (exactly
    /// [`Ctx::count`] long) and sort them.
    #[inline]
    fn fill_one(&self, i: usize, out: &mut [u32]) {
        let w = match V::DIM {
            1 => self.fill_one_d::<1>(i, out),
            2 => self.fill_one_d::<2>(i, out),
            _ => self.fill_one_d::<3>(i, out),
        };
        debug_assert_eq!(w as usize, out.len());
        // Already ascending when the particles are in the grid's cell order.
        if !out.is_sorted() {
            out.sort_unstable();
        }
    }

    #[inline]
    fn fill_one_d<const D: usize>(&self, i: usize, out: &mut [u32]) -> u32 {
        let mut w = 0usize;
        let mut spill = 0u32;
        self.scan::<D>(i, |run, v| {
            // Branch-free: every candidate is written at the cursor, which
            // advances only for a neighbour (a full slice writes to `spill`).
            // Locals keep the cursor and `i` in registers.
            let (mut c, me) = (w, i as u32);
            let order = &self.order[run.clone()];
            for (k, &j) in run.zip(order) {
                let keep = v.pass(k) & (j != me);
                let dst = if c < out.len() { &mut out[c] } else { &mut spill };
                *dst = j;
                c += usize::from(keep);
            }
            w = c;
            0
        });
        w as u32
    }
}

/// One contiguous run of candidate slots for particle `i`.
struct Run<'a, const D: usize> {
    cols: [&'a [f64]; D],
    rad: &'a [f64],
    base: usize,
    xi: [f64; D],
    ri: f64,
    skin: f64,
}

impl<const D: usize> Run<'_, D> {
    /// True when slot `k` is within `0.5 (R_i + R_k) + skin` of `x_i`.
    #[inline(always)]
    fn pass(&self, k: usize) -> bool {
        let k = k - self.base;
        // Same arithmetic as (x_k - x_i).norm2(): ((dx dx + dy dy) + dz dz).
        let d = self.cols[0][k] - self.xi[0];
        let mut d2 = d * d;
        for a in 1..D {
            let d = self.cols[a][k] - self.xi[a];
            d2 += d * d;
        }
        let c = 0.5 * (self.ri + self.rad[k]) + self.skin;
        d2 < c * c
    }
}

/// Fill the neighbours of particles `range` into `out` (which starts at
/// `offsets[range.start]`), splitting the work with `rayon::join`.
fn fill<V: Vector>(ctx: &Ctx<'_, V>, range: Range<usize>, out: &mut [u32], offsets: &[u32]) {
    if range.len() <= BLOCK {
        let base = offsets[range.start] as usize;
        for i in range {
            ctx.fill_one(i, &mut out[offsets[i] as usize - base..offsets[i + 1] as usize - base]);
        }
        return;
    }
    let mid = range.start + range.len() / 2;
    let (left, right) = out.split_at_mut((offsets[mid] - offsets[range.start]) as usize);
    rayon::join(|| fill(ctx, range.start..mid, left, offsets), || fill(ctx, mid..range.end, right, offsets));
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
        let pos: Vec<DVec2> = (0..100).map(|k| DVec2::new((k % 10) as f64, (k / 10) as f64)).collect();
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
        let pos: Vec<DVec3> =
            (0..64).map(|k| DVec3::new((k % 4) as f64, ((k / 4) % 4) as f64, (k / 16) as f64)).collect();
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
    fn non_finite_positions_have_no_neighbours() {
        let mut pos: Vec<DVec3> =
            (0..27).map(|k| DVec3::new((k % 3) as f64, ((k / 3) % 3) as f64, (k / 9) as f64)).collect();
        pos[4].y = f64::NAN;
        pos[7].x = f64::INFINITY;
        let r = vec![1.5; 27];
        let mut s = VerletSearch::new(0.1);
        s.rebuild(&pos, &r);
        assert!(s.list().neighbours(4).is_empty() && s.list().neighbours(7).is_empty());
        assert_eq!(as_vecs(s.list()), brute(&pos, &r, 0.1));
        assert!(s.update(&pos, &r), "a NaN displacement forces a rebuild");
    }

    #[test]
    fn rebuild_reuses_buffers() {
        let pos: Vec<DVec2> = (0..400).map(|k| DVec2::new((k % 20) as f64, (k / 20) as f64)).collect();
        let r = vec![2.6; 400];
        let mut s = VerletSearch::new(0.3);
        s.rebuild(&pos, &r);
        let p0 = (s.list.indices.as_ptr(), s.list.offsets.as_ptr(), s.scoord.as_ptr(), s.x_ref.as_ptr());
        let shifted: Vec<DVec2> = pos.iter().map(|&x| x + DVec2::new(0.5, 0.0)).collect();
        assert!(s.update(&shifted, &r));
        assert_eq!(p0, (s.list.indices.as_ptr(), s.list.offsets.as_ptr(), s.scoord.as_ptr(), s.x_ref.as_ptr()));
    }
}
