//! [`CellGrid`]: a uniform cell list built by counting sort.

use std::ops::Range;

use ditch_math::Vector;
use rayon::prelude::*;

/// Largest number of cells a grid may hold for `n` points; beyond it the cell
/// size is enlarged (a sparse cloud in a huge box would otherwise allocate
/// mostly empty cells).
fn max_cells(n: usize) -> f64 {
    (4 * n).max(4096) as f64
}

/// Points per rayon task in the cheap per-point passes.
const MIN_LEN: usize = 4096;

/// A uniform cell list over the bounding box of a point set.
///
/// Cells are numbered row-major with the **last** axis fastest (z in 3D, the
/// second component in 2D), so the cells of one row along that axis are
/// contiguous in [`CellGrid::sorted_indices`]: a neighbourhood query reads
/// 3 (2D) or 9 (3D) contiguous runs instead of 9 or 27 cells.
///
/// The grid is built by counting sort (cell start offsets + point indices
/// sorted by cell, ascending index within a cell). All buffers are kept
/// across [`CellGrid::build`] calls: once warm, a rebuild of a point set of the
/// same size and extent does not allocate.
#[derive(Clone, Debug)]
pub struct CellGrid<V> {
    origin: V,
    cell: f64,
    inv: f64,
    /// Cells per internal axis; for 2D the first entry is 1.
    dims: [usize; 3],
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
            origin: V::ZERO,
            cell: 1.0,
            inv: 1.0,
            dims: [1; 3],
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

    /// Rebuild the grid over `pos` with cells of edge `cell` (at least; see
    /// [`CellGrid::cell_size`]).
    ///
    /// The box is that of the finite points. Points with a non-finite
    /// coordinate are kept (in a clamped cell) but never lie within any
    /// finite radius of a query.
    ///
    /// # Panics
    /// If `cell` is not positive and finite, or there are `u32::MAX` points or more.
    pub fn build(&mut self, pos: &[V], cell: f64) {
        assert!(cell > 0.0 && cell.is_finite(), "cell size must be positive and finite, got {cell}");
        let n = pos.len();
        assert!(n < u32::MAX as usize, "too many points for u32 indices: {n}");
        let (lo, hi) = bounds(pos);
        self.origin = lo;
        // Enlarge the cell until the grid is not absurdly sparse.
        let mut cell = cell;
        loop {
            let mut total = 1.0f64;
            for a in 0..V::DIM {
                total *= ((hi[a] - lo[a]) / cell).floor() + 1.0;
            }
            if total <= max_cells(n) {
                break;
            }
            cell *= (total / max_cells(n)).powf(1.0 / V::DIM as f64).max(1.0 + 1e-3);
        }
        self.cell = cell;
        self.inv = 1.0 / cell;
        let off = 3 - V::DIM;
        self.dims = [1; 3];
        for a in 0..V::DIM {
            self.dims[off + a] = (((hi[a] - lo[a]) * self.inv).floor() as usize + 1).max(1);
        }
        let n_cells = self.n_cells();

        // Counting sort: keys, counts, prefix sum, stable scatter.
        self.key.resize(n, 0);
        let (origin, inv, dims) = (self.origin, self.inv, self.dims);
        self.key
            .par_iter_mut()
            .with_min_len(MIN_LEN)
            .zip(pos.par_iter())
            .for_each(|(k, &x)| *k = cell_key(origin, inv, dims, x));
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

    /// The cell edge actually used: the one asked for, or larger when the
    /// points are so sparse that the grid would hold more than
    /// max(4 n, 4096) cells.
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// Number of cells.
    pub fn n_cells(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Point indices sorted by cell (ascending index within a cell): a
    /// permutation of `0..len()`.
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
        self.for_each_run(x, r, |run| {
            for &j in &self.order[run] {
                let j = j as usize;
                if (pos[j] - x).norm2() < r2 {
                    f(j);
                }
            }
        });
    }

    /// Call `f` with every contiguous run of slots (indices into
    /// [`CellGrid::sorted_indices`]) whose cells meet the box `x ± r`.
    /// The box is inflated by a relative 1e-12 so rounding never drops a
    /// point that passes a distance test against `r`.
    pub(crate) fn for_each_run(&self, x: V, r: f64, mut f: impl FnMut(Range<usize>)) {
        if self.order.is_empty() || r.is_nan() || r <= 0.0 {
            return;
        }
        let r = r * (1.0 + 1e-12) + f64::MIN_POSITIVE;
        let off = 3 - V::DIM;
        let mut lo = [0usize; 3];
        let mut hi = [0usize; 3];
        for a in 0..V::DIM {
            let l = ((x[a] - r - self.origin[a]) * self.inv).floor();
            let h = ((x[a] + r - self.origin[a]) * self.inv).floor();
            let top = (self.dims[off + a] - 1) as f64;
            // Also rejects NaN (comparisons false).
            if !(h >= 0.0 && l <= top) {
                return;
            }
            lo[off + a] = l.max(0.0) as usize;
            hi[off + a] = h.min(top) as usize;
        }
        let [_, d1, d2] = self.dims;
        for c0 in lo[0]..=hi[0] {
            for c1 in lo[1]..=hi[1] {
                let row = (c0 * d1 + c1) * d2;
                let a = self.start[row + lo[2]] as usize;
                let b = self.start[row + hi[2] + 1] as usize;
                if a < b {
                    f(a..b);
                }
            }
        }
    }
}

/// Lower and upper corners of the finite points (zero for none).
fn bounds<V: Vector>(pos: &[V]) -> (V, V) {
    let finite = |x: &V| x.is_finite_v();
    let first = match pos.iter().copied().find(finite) {
        Some(x) => x,
        None => return (V::ZERO, V::ZERO),
    };
    pos.par_iter()
        .with_min_len(MIN_LEN)
        .copied()
        .filter(finite)
        .fold(|| (first, first), |(l, h), x| (l.min_c(x), h.max_c(x)))
        .reduce(|| (first, first), |(l1, h1), (l2, h2)| (l1.min_c(l2), h1.max_c(h2)))
}

/// Linear cell index of `x` (clamped into the grid; NaN goes to cell 0 of its axis).
#[inline]
fn cell_key<V: Vector>(origin: V, inv: f64, dims: [usize; 3], x: V) -> u32 {
    let off = 3 - V::DIM;
    let mut c = [0usize; 3];
    for a in 0..V::DIM {
        let t = ((x[a] - origin[a]) * inv).floor();
        // `as usize` saturates (NaN -> 0); clamp the top.
        c[off + a] = (t.max(0.0) as usize).min(dims[off + a] - 1);
    }
    ((c[0] * dims[1] + c[1]) * dims[2] + c[2]) as u32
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
            let k = cell_key(g.origin, g.inv, g.dims, p[i as usize]);
            assert!(k >= last);
            last = k;
        }
        assert_eq!(g.n_cells(), 10 * 20 * 5); // box just under 1 x 2 x 0.5
    }

    #[test]
    fn within_matches_brute_force_2d_including_outside_queries() {
        let p: Vec<DVec2> = cloud3(500, 7).iter().map(|v| DVec2::new(v.x, v.y)).collect();
        let g = CellGrid::from_points(&p, 0.07);
        for q in [DVec2::new(0.5, 1.0), DVec2::new(-0.05, 0.3), DVec2::new(1.2, 2.1), DVec2::new(9.0, 9.0)] {
            for r in [0.01, 0.1, 0.3, 5.0] {
                let mut got = Vec::new();
                g.for_each_within(&p, q, r, |j| got.push(j));
                got.sort_unstable();
                let want: Vec<usize> = (0..p.len()).filter(|&j| (p[j] - q).norm2() < r * r).collect();
                assert_eq!(got, want, "q {q:?} r {r}");
            }
        }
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
