//! [`CellGrid`]: a cell list built by counting sort, on one or several levels
//! of cell size.

use std::ops::Range;

use ditch_math::Vector;
use rayon::prelude::*;

use crate::periodic::Periodic;

/// Largest number of levels a grid may have.
pub(crate) const MAX_LEVELS: usize = 8;

/// Largest number of cells a level may hold for `n` points; beyond it the cell
/// size is enlarged (a sparse cloud in a huge box would otherwise allocate
/// mostly empty cells).
fn max_cells(n: usize) -> f64 {
    (4 * n).max(4096) as f64
}

/// Points per rayon task in the cheap per-point passes.
const MIN_LEN: usize = 4096;

/// The geometry of one level: a uniform grid over the box of its points.
#[derive(Clone, Copy, Debug)]
struct Level<V> {
    origin: V,
    cell: f64,
    inv: f64,
    /// Cells per internal axis; for 2D the first entry is 1.
    dims: [usize; 3],
    /// Number of the level's first cell in the grid-wide numbering.
    base: usize,
}

impl<V: Vector> Level<V> {
    fn n_cells(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Grid-wide cell number of `x` (clamped into the level; NaN goes to cell
    /// 0 of its axis).
    #[inline]
    fn key(&self, x: V) -> u32 {
        let off = 3 - V::DIM;
        let mut c = [0usize; 3];
        for a in 0..V::DIM {
            let t = (x[a] - self.origin[a]) * self.inv;
            // Truncation is floor once negatives are clamped to 0 (and is
            // inlined, where `floor` is a libm call without SSE4.1); `as usize`
            // saturates (NaN -> 0); clamp the top.
            c[off + a] = (t.max(0.0) as usize).min(self.dims[off + a] - 1);
        }
        (self.base + (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2]) as u32
    }

    /// First and last cell along vector axis `a` meeting `[xa - r, xa + r]`,
    /// or `None` when that interval misses the level (or is NaN).
    #[inline]
    fn axis_range(&self, a: usize, xa: f64, r: f64) -> Option<(usize, usize)> {
        let l = (xa - r - self.origin[a]) * self.inv;
        let h = (xa + r - self.origin[a]) * self.inv;
        let top = self.dims[3 - V::DIM + a] - 1;
        // floor(h) >= 0 and floor(l) <= top, without `floor` (see `key`);
        // also rejects NaN (comparisons false).
        if !(h >= 0.0 && l < (top + 1) as f64) {
            return None;
        }
        Some((l.max(0.0) as usize, (h as usize).min(top)))
    }
}

/// Per-level tally of a point set: count and box of the finite points.
#[derive(Clone, Copy)]
struct Span<V> {
    n: usize,
    lo: V,
    hi: V,
    finite: bool,
}

impl<V: Vector> Span<V> {
    const EMPTY: Self = Self { n: 0, lo: V::ZERO, hi: V::ZERO, finite: false };

    fn add(mut self, x: V) -> Self {
        self.n += 1;
        if x.is_finite_v() {
            (self.lo, self.hi) = if self.finite { (self.lo.min_c(x), self.hi.max_c(x)) } else { (x, x) };
            self.finite = true;
        }
        self
    }

    fn merge(self, o: Self) -> Self {
        let (lo, hi) = match (self.finite, o.finite) {
            (true, true) => (self.lo.min_c(o.lo), self.hi.max_c(o.hi)),
            (true, false) => (self.lo, self.hi),
            _ => (o.lo, o.hi),
        };
        Self { n: self.n + o.n, lo, hi, finite: self.finite | o.finite }
    }
}

/// A cell list over the bounding box of a point set, on one level of cell
/// size or several.
///
/// [`CellGrid::build`] makes one level: a uniform grid. [`crate::VerletSearch`]
/// builds several, one per band of interaction radius, each a uniform grid
/// with its own cell size over the box of its own points; every point lies on
/// exactly one level, and the queries ([`CellGrid::for_each_within`]) visit
/// all levels, so they are correct for any radius.
///
/// Cells are numbered level after level, and within a level row-major with
/// the **last** axis fastest (z in 3D, the second component in 2D), so the
/// cells of one row along that axis are contiguous in
/// [`CellGrid::sorted_indices`]: a neighbourhood query reads 3 (2D) or 9 (3D)
/// contiguous runs per level instead of 9 or 27 cells.
///
/// The grid is built by counting sort (cell start offsets + point indices
/// sorted by cell, ascending index within a cell). All buffers are kept
/// across builds: once warm, a rebuild of a point set of the same size and
/// extent does not allocate.
#[derive(Clone, Debug)]
pub struct CellGrid<V> {
    /// One entry per level, finest first.
    levels: Vec<Level<V>>,
    /// `start[c]..start[c + 1]` are the slots of cell `c` in `order`.
    start: Vec<u32>,
    /// Point indices sorted by cell.
    order: Vec<u32>,
    /// Cell of each point (scratch of the counting sort).
    key: Vec<u32>,
}

impl<V: Vector> Default for CellGrid<V> {
    fn default() -> Self {
        Self::new()
    }
}

impl<V: Vector> CellGrid<V> {
    /// An empty grid; [`CellGrid::build`] fills it.
    pub fn new() -> Self {
        assert!(V::DIM >= 1 && V::DIM <= 3, "CellGrid supports 1 to 3 dimensions");
        Self {
            levels: vec![Level { origin: V::ZERO, cell: 1.0, inv: 1.0, dims: [1; 3], base: 0 }],
            start: vec![0, 0],
            order: Vec::new(),
            key: Vec::new(),
        }
    }

    /// A grid built over `pos` with cells of edge `cell`.
    pub fn from_points(pos: &[V], cell: f64) -> Self {
        let mut g = Self::new();
        g.build(pos, cell);
        g
    }

    /// Rebuild the grid over `pos` as one level with cells of edge `cell` (at
    /// least; see [`CellGrid::cell_size`]).
    ///
    /// The box is that of the finite points. Points with a non-finite
    /// coordinate are kept (in a clamped cell) but never lie within any
    /// finite radius of a query.
    ///
    /// # Panics
    /// If `cell` is not positive and finite, or there are `u32::MAX` points or more.
    pub fn build(&mut self, pos: &[V], cell: f64) {
        self.build_levels(pos, &[cell], |_| 0);
    }

    /// Rebuild over `pos` with `cells.len()` levels: point `i` goes to level
    /// `level_of(i)` (< `cells.len()`), whose cells have edge `cells[level]`
    /// (at least). Levels should be given finest first.
    ///
    /// # Panics
    /// As [`CellGrid::build`] for each cell size, or if there are no levels or
    /// more than [`MAX_LEVELS`].
    pub(crate) fn build_levels(&mut self, pos: &[V], cells: &[f64], level_of: impl Fn(usize) -> usize + Sync) {
        let n_levels = cells.len();
        assert!((1..=MAX_LEVELS).contains(&n_levels), "1 to {MAX_LEVELS} levels, got {n_levels}");
        for &cell in cells {
            assert!(cell > 0.0 && cell.is_finite(), "cell size must be positive and finite, got {cell}");
        }
        let n = pos.len();
        assert!(n < u32::MAX as usize, "too many points for u32 indices: {n}");

        let mut spans = [Span::EMPTY; MAX_LEVELS];
        if n_levels == 1 {
            spans[0] = pos
                .par_iter()
                .with_min_len(MIN_LEN)
                .fold(|| Span::EMPTY, |s, &x| s.add(x))
                .reduce(|| Span::EMPTY, Span::merge);
        } else {
            // Chunks tallied in place: a per-point fold would move the array.
            spans = pos
                .par_chunks(MIN_LEN)
                .enumerate()
                .map(|(c, chunk)| {
                    let mut s = [Span::EMPTY; MAX_LEVELS];
                    for (i, &x) in (c * MIN_LEN..).zip(chunk) {
                        let l = level_of(i);
                        s[l] = s[l].add(x);
                    }
                    s
                })
                .reduce(|| [Span::EMPTY; MAX_LEVELS], |a, b| std::array::from_fn(|l| a[l].merge(b[l])));
        }

        self.levels.clear();
        let mut base = 0;
        for (span, &cell) in spans.iter().zip(cells) {
            let lv = Level::fit(span, cell, base);
            base += lv.n_cells();
            self.levels.push(lv);
        }
        let n_cells = base;
        assert!(n_cells < u32::MAX as usize, "too many cells for u32 keys: {n_cells}");

        // Counting sort: keys, counts, prefix sum, stable scatter.
        self.key.resize(n, 0);
        let levels = &self.levels[..];
        if n_levels == 1 {
            let lv = levels[0];
            self.key.par_iter_mut().with_min_len(MIN_LEN).zip(pos.par_iter()).for_each(|(k, &x)| *k = lv.key(x));
        } else {
            self.key
                .par_iter_mut()
                .with_min_len(MIN_LEN)
                .enumerate()
                .for_each(|(i, k)| *k = levels[level_of(i)].key(pos[i]));
        }
        self.start.clear();
        self.start.resize(n_cells + 1, 0);
        for &k in &self.key {
            self.start[k as usize + 1] += 1;
        }
        for c in 0..n_cells {
            self.start[c + 1] += self.start[c];
        }
        self.order.resize(n, 0);
        // Scatter using start[c] as a running cursor, then shift back.
        for (i, &k) in self.key.iter().enumerate() {
            let s = &mut self.start[k as usize];
            self.order[*s as usize] = i as u32;
            *s += 1;
        }
        for c in (1..=n_cells).rev() {
            self.start[c] = self.start[c - 1];
        }
        self.start[0] = 0;
    }

    /// Number of points the grid was built over.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// True when the grid holds no points.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// The cell edge actually used on the finest level (the only one of a
    /// grid from [`CellGrid::build`]): the one asked for, or larger when the
    /// points are so sparse that the level would hold more than
    /// max(4 n, 4096) cells.
    pub fn cell_size(&self) -> f64 {
        self.levels[0].cell
    }

    /// Number of levels (1 for a grid from [`CellGrid::build`]).
    pub fn n_levels(&self) -> usize {
        self.levels.len()
    }

    /// Number of cells, over all levels.
    pub fn n_cells(&self) -> usize {
        self.start.len() - 1
    }

    /// Point indices sorted by cell (level after level, ascending index within
    /// a cell): a permutation of `0..len()`.
    pub fn sorted_indices(&self) -> &[u32] {
        &self.order
    }

    /// Call `f(j)` for every point `j` with `|pos[j] - x| < r` (strictly),
    /// cell by cell; `x` may lie anywhere, also outside the grid.
    ///
    /// `pos` is the slice the grid was built from, or the same points moved
    /// since: the cells are those of the build, the distance test uses `pos`.
    /// If no point moved by more than `d` since the build, every point with
    /// `|pos[j] - x| < r - d` is visited (so query with `r` = the wanted
    /// radius + `d` and filter).
    pub fn for_each_within(&self, pos: &[V], x: V, r: f64, mut f: impl FnMut(usize)) {
        debug_assert_eq!(pos.len(), self.order.len(), "pos is not the slice the grid was built from");
        let r2 = r * r;
        for l in 0..self.levels.len() {
            self.for_each_run(l, x, r, |run| {
                for &j in &self.order[run] {
                    let j = j as usize;
                    if (pos[j] - x).norm2() < r2 {
                        f(j);
                    }
                }
            });
        }
    }

    /// As [`CellGrid::for_each_within`] with minimum-image distances in the
    /// periodic box `periodic`: `f(j)` for every `j` with
    /// `|periodic.delta(pos[j], x)| < r`, each once, for any `r`.
    ///
    /// The grid must have been built over points inside the (closed) box, as
    /// [`crate::VerletSearch::grid`] is when the search is periodic; `pos`
    /// may hold the same points moved since, wrapped into the box or not (if
    /// none moved by more than `d`, every point within `r - d` is visited).
    pub fn for_each_within_periodic(&self, pos: &[V], x: V, r: f64, periodic: &Periodic<V>, mut f: impl FnMut(usize)) {
        debug_assert_eq!(pos.len(), self.order.len(), "pos is not the slice the grid was built from");
        if r.is_nan() || r <= 0.0 {
            return;
        }
        let x = periodic.wrap(x);
        let r2 = r * r;
        let rq = inflate(r);
        let off = 3 - V::DIM;
        for (l, lv) in self.levels.iter().enumerate() {
            if self.level_is_empty(l) {
                continue;
            }
            // Per axis, the cell ranges of the images x - L, x, x + L that the
            // query needs, made disjoint: every cell is read once, so every
            // point is reported once (the test is the minimum-image distance,
            // so which image reads a cell does not matter).
            let mut ranges = [[(0usize, 0usize); 3]; 3];
            let mut n_ranges = [1usize; 3];
            for a in 0..V::DIM {
                let len = periodic.length(a);
                let mut k = 0;
                let mut last: Option<usize> = None;
                let lo = periodic.lo()[a];
                let hi = periodic.hi()[a];
                let periodic_axis = periodic.axes()[a];
                for (shift, needed) in [(-len, x[a] + rq >= hi), (0.0, true), (len, x[a] - rq <= lo)] {
                    if !needed || (shift != 0.0 && !periodic_axis) {
                        continue;
                    }
                    if let Some((mut c0, c1)) = lv.axis_range(a, x[a] + shift, rq) {
                        if let Some(p) = last {
                            c0 = c0.max(p + 1);
                        }
                        if c0 <= c1 {
                            ranges[off + a][k] = (c0, c1);
                            k += 1;
                            last = Some(c1);
                        }
                    }
                }
                if k == 0 {
                    n_ranges = [0; 3];
                    break;
                }
                n_ranges[off + a] = k;
            }
            for k0 in 0..n_ranges[0] {
                for k1 in 0..n_ranges[1] {
                    for k2 in 0..n_ranges[2] {
                        let (a0, a1, a2) = (ranges[0][k0], ranges[1][k1], ranges[2][k2]);
                        self.for_each_run_in(lv, [a0.0, a1.0, a2.0], [a0.1, a1.1, a2.1], |run| {
                            for &j in &self.order[run] {
                                let j = j as usize;
                                if periodic.delta(pos[j], x).norm2() < r2 {
                                    f(j);
                                }
                            }
                        });
                    }
                }
            }
        }
    }

    /// True when level `l` holds no point.
    #[inline]
    fn level_is_empty(&self, l: usize) -> bool {
        let lv = &self.levels[l];
        self.start[lv.base] == self.start[lv.base + lv.n_cells()]
    }

    /// Call `f` with every contiguous run of slots (indices into
    /// [`CellGrid::sorted_indices`]) whose cells on level `l` meet the box
    /// `x ± r`. The box is inflated by a relative 1e-12 so rounding never
    /// drops a point that passes a distance test against `r`.
    #[inline]
    pub(crate) fn for_each_run(&self, l: usize, x: V, r: f64, f: impl FnMut(Range<usize>)) {
        if r.is_nan() || r <= 0.0 || self.level_is_empty(l) {
            return;
        }
        let lv = &self.levels[l];
        let r = inflate(r);
        let off = 3 - V::DIM;
        let (mut lo, mut hi) = ([0usize; 3], [0usize; 3]);
        for a in 0..V::DIM {
            match lv.axis_range(a, x[a], r) {
                Some((l, h)) => (lo[off + a], hi[off + a]) = (l, h),
                None => return,
            }
        }
        self.for_each_run_in(lv, lo, hi, f);
    }

    /// Call `f` with the runs of slots of the cells `lo..=hi` (internal axes)
    /// of level `lv`, one run per row along the last axis.
    #[inline]
    fn for_each_run_in(&self, lv: &Level<V>, lo: [usize; 3], hi: [usize; 3], mut f: impl FnMut(Range<usize>)) {
        let [_, d1, d2] = lv.dims;
        for c0 in lo[0]..=hi[0] {
            for c1 in lo[1]..=hi[1] {
                let row = lv.base + (c0 * d1 + c1) * d2;
                let a = self.start[row + lo[2]] as usize;
                let b = self.start[row + hi[2] + 1] as usize;
                if a < b {
                    f(a..b);
                }
            }
        }
    }
}

impl<V: Vector> Level<V> {
    /// The level over the points tallied in `span`, cells of edge `cell` at
    /// least, numbered from `base`.
    fn fit(span: &Span<V>, cell: f64, base: usize) -> Self {
        let (lo, hi) = if span.finite { (span.lo, span.hi) } else { (V::ZERO, V::ZERO) };
        // Enlarge the cell until the level is not absurdly sparse.
        let mut cell = cell;
        loop {
            let mut total = 1.0f64;
            for a in 0..V::DIM {
                total *= ((hi[a] - lo[a]) / cell).floor() + 1.0;
            }
            if total <= max_cells(span.n) {
                break;
            }
            cell *= (total / max_cells(span.n)).powf(1.0 / V::DIM as f64).max(1.0 + 1e-3);
        }
        let inv = 1.0 / cell;
        let off = 3 - V::DIM;
        let mut dims = [1; 3];
        for a in 0..V::DIM {
            dims[off + a] = (((hi[a] - lo[a]) * inv).floor() as usize + 1).max(1);
        }
        Self { origin: lo, cell, inv, dims, base }
    }
}

/// `r` enlarged by a relative 1e-12 (and the smallest positive f64), so a cell
/// range computed from it never drops a point that passes a test against `r`.
#[inline]
fn inflate(r: f64) -> f64 {
    r * (1.0 + 1e-12) + f64::MIN_POSITIVE
}

/// An ordering of the points by cell (the cells of edge `cell`, row-major,
/// last axis fastest; ascending index within a cell), for memory locality:
/// `perm[k]` is the index of the point that goes to slot `k`. Apply it to
/// every per-particle array with [`apply_permutation`], then rebuild any
/// neighbour list (its indices refer to the old order).
///
/// Builds a temporary [`CellGrid`]; to avoid that allocation in a loop, keep a
/// grid and copy its [`CellGrid::sorted_indices`].
pub fn cell_sort_permutation<V: Vector>(pos: &[V], cell: f64, perm: &mut Vec<u32>) {
    let g = CellGrid::from_points(pos, cell);
    perm.clear();
    perm.extend_from_slice(g.sorted_indices());
}

/// Reorder `data` so that `data_new[k] = data_old[perm[k]]`, using `scratch`
/// as the buffer (the two are swapped, so no allocation once both are warm).
///
/// # Panics
/// If `perm.len() != data.len()` or an entry is out of range.
pub fn apply_permutation<T: Copy>(perm: &[u32], data: &mut Vec<T>, scratch: &mut Vec<T>) {
    assert_eq!(perm.len(), data.len(), "permutation and data lengths differ");
    scratch.clear();
    scratch.extend(perm.iter().map(|&p| data[p as usize]));
    std::mem::swap(data, scratch);
}
#[cfg(test)]
mod tests {
    use super::*;
    use ditch_math::{DVec2, DVec3};

    /// `for_each_within` reports exactly the points a brute-force scan finds, for each
    /// query point and radius.
    fn assert_within_is_brute_force(g: &CellGrid<DVec2>, p: &[DVec2], queries: &[DVec2], radii: &[f64]) {
        for &q in queries {
            for &r in radii {
                let mut got = Vec::new();
                g.for_each_within(p, q, r, |j| got.push(j));
                got.sort_unstable();
                let want: Vec<usize> = (0..p.len()).filter(|&j| (p[j] - q).norm2() < r * r).collect();
                assert_eq!(got, want, "q {q:?} r {r}");
            }
        }
    }

    fn cloud3(n: usize, seed: u64) -> Vec<DVec3> {
        let mut s = seed;
        let mut u = move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n).map(|_| DVec3::new(u(), 2.0 * u(), 0.5 * u())).collect()
    }

    #[test]
    fn sorted_indices_is_a_permutation_grouped_by_cell() {
        let p = cloud3(1000, 1);
        let g = CellGrid::from_points(&p, 0.1);
        let mut seen = vec![false; p.len()];
        let mut last = 0;
        for &i in g.sorted_indices() {
            assert!(!seen[i as usize]);
            seen[i as usize] = true;
            let k = g.levels[0].key(p[i as usize]);
            assert!(k >= last);
            last = k;
        }
        assert_eq!(g.n_cells(), 10 * 20 * 5); // box just under 1 x 2 x 0.5
    }

    #[test]
    fn within_matches_brute_force_2d_including_outside_queries() {
        let p: Vec<DVec2> = cloud3(500, 7).iter().map(|v| DVec2::new(v.x, v.y)).collect();
        let g = CellGrid::from_points(&p, 0.07);
        let queries = [DVec2::new(0.5, 1.0), DVec2::new(-0.05, 0.3), DVec2::new(1.2, 2.1), DVec2::new(9.0, 9.0)];
        assert_within_is_brute_force(&g, &p, &queries, &[0.01, 0.1, 0.3, 5.0]);
    }

    #[test]
    fn empty_sparse_and_non_finite_points() {
        let g = CellGrid::<DVec3>::from_points(&[], 1.0);
        g.for_each_within(&[], DVec3::ZERO, 1.0, |_| panic!("no points"));
        // Two points 1e9 cells apart: the cell is enlarged, the grid stays small.
        let p = vec![DVec2::ZERO, DVec2::new(1e9, 1e9), DVec2::new(f64::NAN, 0.0), DVec2::new(0.5, 0.0)];
        let g = CellGrid::from_points(&p, 1.0);
        assert!(g.n_cells() <= 4096 && g.cell_size() > 1.0);
        let mut got = Vec::new();
        g.for_each_within(&p, DVec2::ZERO, 1.0, |j| got.push(j));
        got.sort_unstable();
        assert_eq!(got, vec![0, 3]);
    }

    #[test]
    fn rebuild_reuses_buffers() {
        let p = cloud3(2000, 3);
        let mut g = CellGrid::from_points(&p, 0.1);
        let ptrs = (g.start.as_ptr(), g.order.as_ptr(), g.key.as_ptr());
        let q: Vec<DVec3> = p.iter().map(|&x| x * 0.99).collect();
        g.build(&q, 0.1);
        assert_eq!(ptrs, (g.start.as_ptr(), g.order.as_ptr(), g.key.as_ptr()));
    }

    #[test]
    fn levels_hold_their_own_points_and_queries_visit_all() {
        let p: Vec<DVec2> = cloud3(600, 11).iter().map(|v| DVec2::new(v.x, v.y)).collect();
        let mut g = CellGrid::new();
        // Points with x < 0.5 on a fine level, the others on a coarse one.
        g.build_levels(&p, &[0.02, 0.3], |i| usize::from(p[i].x >= 0.5));
        assert_eq!(g.n_levels(), 2);
        assert_eq!(g.cell_size(), 0.02);
        let n_fine = p.iter().filter(|x| x.x < 0.5).count();
        assert!(g.sorted_indices()[..n_fine].iter().all(|&i| p[i as usize].x < 0.5));
        let queries = [DVec2::new(0.5, 1.0), DVec2::new(0.1, 0.3), DVec2::new(1.2, 2.1)];
        assert_within_is_brute_force(&g, &p, &queries, &[0.01, 0.1, 0.7, 5.0]);
    }

    #[test]
    fn periodic_within_reports_each_point_once_for_any_radius() {
        // Cells as large as half the box: the images' cell ranges overlap.
        let per = Periodic::new(DVec2::ZERO, DVec2::new(1.0, 2.0), [true, true, false]);
        let p: Vec<DVec2> = cloud3(300, 13).iter().map(|v| DVec2::new(v.x, v.y)).collect();
        for cell in [0.05, 0.5, 3.0] {
            let g = CellGrid::from_points(&p, cell);
            // Query the same points moved by a box length (unwrapped).
            let moved: Vec<DVec2> = p.iter().map(|&x| x + DVec2::new(-1.0, 4.0)).collect();
            for q in [DVec2::new(0.02, 1.99), DVec2::new(0.5, 1.0), DVec2::new(-3.3, 7.9)] {
                for r in [0.05, 0.3, 0.6, 1.5] {
                    let mut got = Vec::new();
                    g.for_each_within_periodic(&moved, q, r, &per, |j| got.push(j));
                    got.sort_unstable();
                    let want: Vec<usize> = (0..p.len()).filter(|&j| per.delta(p[j], q).norm2() < r * r).collect();
                    assert_eq!(got, want, "cell {cell} q {q:?} r {r}");
                }
            }
        }
    }

    #[test]
    fn permutation_sorts_by_cell() {
        let mut p = cloud3(300, 5);
        let mut perm = Vec::new();
        cell_sort_permutation(&p, 0.2, &mut perm);
        let ids: Vec<u32> = (0..p.len() as u32).collect();
        let (mut ids2, mut scratch) = (ids.clone(), Vec::new());
        apply_permutation(&perm, &mut ids2, &mut scratch);
        assert_eq!(ids2, perm);
        let mut s = Vec::new();
        apply_permutation(&perm, &mut p, &mut s);
        // Now sorted: the permutation of the sorted points is the identity.
        cell_sort_permutation(&p, 0.2, &mut perm);
        assert_eq!(perm, ids);
    }
}
