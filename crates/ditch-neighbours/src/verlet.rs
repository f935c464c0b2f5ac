//! [`NeighbourList`] (CSR per block) and [`VerletSearch`] (Verlet pair list with a skin).

use ditch_math::Vector;
use rayon::prelude::*;

use crate::grid::{CellGrid, MAX_LEVELS};
use crate::periodic::Periodic;

/// Particles per rayon task in the neighbour passes.
const BLOCK: usize = 256;
/// Particles per rayon task in the cheap per-particle passes.
const MIN_LEN: usize = 4096;
/// Cell edge as a fraction of a level's largest cut-off `max R + skin`.
const CELL_FRACTION: f64 = 0.5;

/// A compressed neighbour list: the neighbours of particle `i` (every
/// `j != i`, sorted ascending) are one contiguous slice.
///
/// Storage is CSR per block of [`NeighbourList::BLOCK`] consecutive
/// particles: each block has its own index buffer, filled in a single pass by
/// the thread that owns it (no count pass, no copy), and reused by the next
/// build.
///
/// The fixed order makes sums over neighbours bit-identical whatever the
/// number of threads. The list is symmetric: `j` is a neighbour of `i` exactly
/// when `i` is one of `j`, so every unordered pair is stored twice.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// Per particle, its slice `start..end` of its block's buffer.
    spans: Vec<[u32; 2]>,
    /// One buffer per block; only the spans' ranges are meaningful.
    blocks: Vec<Vec<u32>>,
    n_pairs: usize,
}

impl PartialEq for NeighbourList {
    fn eq(&self, o: &Self) -> bool {
        self.len() == o.len() && (0..self.len()).all(|i| self.neighbours(i) == o.neighbours(i))
    }
}

impl Eq for NeighbourList {}

impl NeighbourList {
    /// Particles per block of storage (and per rayon task of the build).
    pub const BLOCK: usize = BLOCK;

    /// An empty list (no particles).
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.spans.len()
    }

    /// True when the list holds no particles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of stored (i, j) entries: twice the number of unordered pairs.
    pub fn n_pairs(&self) -> usize {
        self.n_pairs
    }

    /// The neighbours of particle `i`, ascending.
    #[inline]
    pub fn neighbours(&self, i: usize) -> &[u32] {
        let [a, b] = self.spans[i];
        &self.blocks[i / BLOCK][a as usize..b as usize]
    }
}

/// A Verlet pair list with a skin, rebuilt only when particles moved enough.
///
/// Pair criterion at build time: `|x_i - x_j| < 0.5 (R_i + R_j) + skin`,
/// where `R_i` is the interaction radius of particle `i` (the kernel support,
/// 2 h_i for a Wendland kernel). The pair support is that of the pair's mean
/// radius, as for a kernel W(r, h_ij) with h_ij = (h_i + h_j) / 2: the
/// criterion is symmetric, so the list is too and pairwise forces stay equal
/// and opposite. Between rebuilds the list holds every pair with
/// `|x_i - x_j| < 0.5 (R_i + R_j)` as long as every particle moved by at most
/// `skin / 2` (and radii grew by at most `skin` minus twice the
/// displacement); [`VerletSearch::update`] checks exactly that.
///
/// # Multi-level cells
/// Particles are put on levels by their cut-off `R_i + skin`: level `k`
/// holds `2^k <= (R_i + skin) / (R_min + skin) < 2^(k + 1)` (the last level
/// takes the rest; see [`VerletSearch::set_max_levels`]), and each level has
/// its own cells, of edge half its largest `R + skin`. A query of particle
/// `i` reads, on every level, the cells within `0.5 (R_i + R_max,level) +
/// skin`. So a fine particle reads fine cells and a coarse one coarse cells,
/// and the cost per pair stays near that of a uniform radius, where one grid
/// sized by the largest radius makes a fine particle read (ratio)^DIM times
/// more candidates. When every cut-off is within a factor 2 of the smallest
/// there is one level and the build is that of a plain cell list.
///
/// # Periodic images
/// With [`VerletSearch::set_periodic`], pairs are found between nearest
/// images across the faces of the periodic axes: the criterion uses the
/// minimum-image distance `|Periodic::delta(x_i, x_j)|`, and so do
/// [`VerletSearch::staleness`] and [`VerletSearch::update`], so a particle
/// that the caller wraps (moves by a box length) is not counted as moved. The
/// list stores `j` only; take the pair's separation from
/// [`Periodic::delta`]. Positions may be given wrapped into the box or not.
/// Each periodic box length must exceed `2 (max R + skin)` (twice the largest
/// pair support plus skin), so that one image at most is within reach;
/// [`VerletSearch::rebuild`] panics otherwise.
///
/// The build runs in parallel with rayon, in one pass over blocks of
/// particles (each writes its own buffer of the list), and gives the same
/// list whatever the thread count.
/// Buffers are reused across rebuilds; `update` does not allocate when
/// nothing needs rebuilding.
///
/// For memory locality keep the particles in cell order: reorder every
/// per-particle array by `grid().sorted_indices()` (or
/// [`crate::cell_sort_permutation`]) with [`crate::apply_permutation`] every few
/// rebuilds. In the grid's own order the neighbours come out already sorted
/// (unless periodic), the build skips sorting them and is about 1.5x faster
/// in 2D. After a
/// reorder call [`VerletSearch::rebuild`]: the list refers to particle indices.
#[derive(Clone, Debug)]
pub struct VerletSearch<V> {
    skin: f64,
    periodic: Option<Periodic<V>>,
    max_levels: usize,
    grid: CellGrid<V>,
    list: NeighbourList,
    /// Positions and radii at the last build.
    x_ref: Vec<V>,
    r_ref: Vec<f64>,
    /// Positions wrapped into the periodic box (scratch of a periodic build).
    wpos: Vec<V>,
    /// Coordinates (`DIM` columns) and radii in cell order (scratch of the build).
    scoord: Vec<f64>,
    srad: Vec<f64>,
    built: bool,
    n_rebuilds: u64,
    n_updates: u64,
}

impl<V: Vector> VerletSearch<V> {
    /// Largest number of cell levels.
    pub const MAX_LEVELS: usize = MAX_LEVELS;

    /// A search with the given skin (a length, >= 0), not periodic, with up
    /// to [`VerletSearch::MAX_LEVELS`] levels; nothing is built until the
    /// first [`VerletSearch::update`] or [`VerletSearch::rebuild`].
    ///
    /// # Panics
    /// If `skin` is negative or not finite.
    pub fn new(skin: f64) -> Self {
        assert!(skin >= 0.0 && skin.is_finite(), "skin must be >= 0 and finite, got {skin}");
        Self {
            skin,
            periodic: None,
            max_levels: MAX_LEVELS,
            grid: CellGrid::new(),
            list: NeighbourList::new(),
            x_ref: Vec::new(),
            r_ref: Vec::new(),
            wpos: Vec::new(),
            scoord: Vec::new(),
            srad: Vec::new(),
            built: false,
            n_rebuilds: 0,
            n_updates: 0,
        }
    }

    /// Make the search periodic in the box `periodic` (or not, with `None`);
    /// the next [`VerletSearch::update`] rebuilds.
    pub fn set_periodic(&mut self, periodic: Option<Periodic<V>>) {
        self.periodic = periodic;
        self.built = false;
    }

    /// The periodic box, if any.
    pub fn periodic(&self) -> Option<&Periodic<V>> {
        self.periodic.as_ref()
    }

    /// Use at most `n` cell levels (1 gives a single grid sized by the largest
    /// radius, whatever the radii); the next [`VerletSearch::update`] rebuilds.
    ///
    /// # Panics
    /// Unless `1 <= n <= VerletSearch::MAX_LEVELS`.
    pub fn set_max_levels(&mut self, n: usize) {
        assert!((1..=MAX_LEVELS).contains(&n), "max_levels must be 1 to {MAX_LEVELS}, got {n}");
        self.max_levels = n;
        self.built = false;
    }

    /// The largest number of cell levels a build may use.
    pub fn max_levels(&self) -> usize {
        self.max_levels
    }

    /// The skin.
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// The neighbour list of the last build.
    pub fn list(&self) -> &NeighbourList {
        &self.list
    }

    /// The cell grid of the last build, over all particles at the positions
    /// of that build (wrapped into the box when periodic), on as many levels
    /// as the build used. Its [`CellGrid::for_each_within`] (or
    /// [`CellGrid::for_each_within_periodic`] when periodic) is correct for
    /// any radius.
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
    /// last build, the displacement a minimum image when periodic (infinite
    /// when never built, the count changed, or a value is NaN). The list is
    /// valid while this is at most `skin / 2`.
    pub fn staleness(&self, pos: &[V], radius: &[f64]) -> f64 {
        if !self.built || pos.len() != self.x_ref.len() || radius.len() != pos.len() {
            return f64::INFINITY;
        }
        match &self.periodic {
            None => self.worst_move(pos, radius, |x, x0| (x - x0).norm()),
            Some(p) => self.worst_move(pos, radius, |x, x0| p.delta(x, x0).norm()),
        }
    }

    /// Largest `disp(x_i, x_i,build) + 0.5 max(R_i - R_i,build, 0)` (infinite for NaN).
    fn worst_move(&self, pos: &[V], radius: &[f64], disp: impl Fn(V, V) -> f64 + Sync) -> f64 {
        pos.par_iter()
            .zip(&self.x_ref[..])
            .zip(radius.par_iter().zip(&self.r_ref[..]))
            .with_min_len(MIN_LEN)
            .map(|((&x, &x0), (&r, &r0))| {
                let e = disp(x, x0) + 0.5 * (r - r0).max(0.0);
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
    /// If `radius.len() != pos.len()`, a radius is negative or not finite,
    /// the list would hold `u32::MAX` entries or more, or, when periodic, a
    /// periodic box length is not above `2 (max R + skin)`.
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
        let skin = self.skin;
        if let Some(p) = &self.periodic {
            for a in 0..V::DIM {
                let len = p.length(a);
                assert!(
                    len > 2.0 * (r_max + skin),
                    "periodic box length {len} along axis {a} must exceed twice the largest pair support plus \
                     skin, 2 (max R + skin) = {}",
                    2.0 * (r_max + skin)
                );
            }
        }

        // Levels by cut-off R + skin, powers of 2 of the smallest; empty ones dropped.
        let q_min = r_min + skin;
        let mut level_rmax = [0.0f64; MAX_LEVELS];
        // Levels whose radii are all equal: their cut-offs need no per-slot radius.
        let mut level_uniform = [false; MAX_LEVELS];
        let mut compact = [0u8; MAX_LEVELS];
        let top = self.max_levels;
        let n_levels = if top == 1 || n == 0 || r_max + skin < 2.0 * q_min {
            level_rmax[0] = r_max;
            level_uniform[0] = r_min == r_max;
            1
        } else {
            // Smallest and largest radius on each raw level (largest < 0: empty).
            let raw = radius
                .par_chunks(MIN_LEN)
                .map(|chunk| {
                    let mut m = [(f64::INFINITY, -1.0f64); MAX_LEVELS];
                    for &r in chunk {
                        let l = raw_level(r + skin, q_min, top);
                        m[l] = (m[l].0.min(r), m[l].1.max(r));
                    }
                    m
                })
                .reduce(
                    || [(f64::INFINITY, -1.0); MAX_LEVELS],
                    |a, b| std::array::from_fn(|l| (a[l].0.min(b[l].0), a[l].1.max(b[l].1))),
                );
            let mut k = 0;
            for (l, &(lo, hi)) in raw.iter().enumerate() {
                if hi >= 0.0 {
                    compact[l] = k as u8;
                    level_rmax[k] = hi;
                    level_uniform[k] = lo == hi;
                    k += 1;
                }
            }
            k
        };
        let level_rmax = &level_rmax[..n_levels];
        let mut cells = [0.0f64; MAX_LEVELS];
        for (c, &r) in cells.iter_mut().zip(level_rmax) {
            let cut = r + skin;
            *c = if cut > 0.0 { CELL_FRACTION * cut } else { 1.0 };
        }
        let cells = &cells[..n_levels];

        // Periodic: search the positions wrapped into the box.
        let src: &[V] = match &self.periodic {
            None => pos,
            Some(p) => {
                self.wpos.resize(n, V::ZERO);
                self.wpos.par_iter_mut().zip(pos.par_iter()).with_min_len(MIN_LEN).for_each(|(w, &x)| *w = p.wrap(x));
                &self.wpos
            }
        };
        if n_levels == 1 {
            self.grid.build_levels(src, cells, |_| 0);
        } else {
            self.grid.build_levels(src, cells, |i| usize::from(compact[raw_level(radius[i] + skin, q_min, top)]));
        }

        // Coordinates (one column per axis) and radii in cell order: the inner
        // loop reads them contiguously.
        let order = self.grid.sorted_indices();
        self.scoord.resize(V::DIM * n, 0.0);
        self.srad.resize(n, 0.0);
        if n > 0 {
            for (a, col) in self.scoord.chunks_exact_mut(n).enumerate() {
                col.par_iter_mut()
                    .zip(order.par_iter())
                    .with_min_len(MIN_LEN)
                    .for_each(|(x, &i)| *x = src[i as usize][a]);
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
            pos: src,
            radius,
            skin,
            level_rmax,
            level_uniform: &level_uniform[..n_levels],
            periodic: self.periodic.as_ref(),
            // Slots are visited level by level, row by row, ascending: in
            // the grid's own order (and with no images) they are particle
            // indices ascending.
            ascending: self.periodic.is_none()
                && order.par_iter().enumerate().with_min_len(MIN_LEN).all(|(k, &i)| k == i as usize),
        };
        // One pass: each block of particles writes its own buffer.
        let list = &mut self.list;
        list.spans.resize(n, [0, 0]);
        list.blocks.resize_with(n.div_ceil(BLOCK), Vec::new);
        list.n_pairs = list
            .spans
            .par_chunks_mut(BLOCK)
            .zip(list.blocks.par_iter_mut())
            .enumerate()
            .map(|(b, (spans, buf))| ctx.fill_block(b * BLOCK, spans, buf))
            .sum();

        self.x_ref.clear();
        self.x_ref.extend_from_slice(pos);
        self.r_ref.clear();
        self.r_ref.extend_from_slice(radius);
        self.built = true;
        self.n_rebuilds += 1;
    }
}

/// Level of a particle of cut-off `q` (>= `q_min`): floor(log2(q / q_min)),
/// at most `top - 1`, read from the exponent bits (exact, and cheap enough
/// for a per-particle pass).
#[inline]
fn raw_level(q: f64, q_min: f64, top: usize) -> usize {
    if q <= q_min {
        return 0;
    }
    // q / q_min > 1 is normal or infinite: its biased exponent is >= 1023.
    let e = ((q / q_min).to_bits() >> 52) as usize - 1023;
    e.min(top - 1)
}

/// What a neighbour pass reads.
struct Ctx<'a, V> {
    grid: &'a CellGrid<V>,
    order: &'a [u32],
    /// `DIM` columns of `n` coordinates, in cell order.
    scoord: &'a [f64],
    srad: &'a [f64],
    /// The positions the grid was built over (wrapped when periodic).
    pos: &'a [V],
    radius: &'a [f64],
    skin: f64,
    /// Largest radius on each level.
    level_rmax: &'a [f64],
    /// Levels whose radii are all equal (to their largest).
    level_uniform: &'a [bool],
    periodic: Option<&'a Periodic<V>>,
    /// Every particle's neighbours come out ascending.
    ascending: bool,
}

impl<V: Vector> Ctx<'_, V> {
    /// Call `f(run, view)` for every run of candidate slots near particle `i`
    /// (`i`'s own slot included), on every level and, when periodic, around
    /// every image of `x_i` that reaches into the box; [`Run::compress`] keeps
    /// the slots within the cut-off of that image (the box lengths exceed
    /// twice the cut-offs, so one image at most passes).
    #[inline]
    fn scan<const D: usize>(&self, i: usize, mut f: impl FnMut(&Run<'_, D>)) {
        let n = self.order.len();
        let (x, ri) = (self.pos[i], self.radius[i]);
        for (l, (&rl, &uniform)) in self.level_rmax.iter().zip(self.level_uniform).enumerate() {
            let search = 0.5 * (ri + rl) + self.skin;
            let mut around = |y: V| {
                self.grid.for_each_run(l, y, search, |run| {
                    let view = Run {
                        cols: std::array::from_fn(|a| &self.scoord[a * n + run.start..a * n + run.end]),
                        rad: (!uniform).then(|| &self.srad[run.clone()]),
                        rl,
                        order: &self.order[run.clone()],
                        xi: std::array::from_fn(|a| y[a]),
                        ri,
                        skin: self.skin,
                    };
                    f(&view);
                })
            };
            match self.periodic {
                None => around(x),
                Some(p) => p.for_each_image(x, search, around),
            }
        }
    }

    /// Write the neighbours of particles `first..first + spans.len()` into
    /// `buf` one after the other, each sorted, and their ranges into `spans`;
    /// returns how many were written. `buf` only grows.
    fn fill_block(&self, first: usize, spans: &mut [[u32; 2]], buf: &mut Vec<u32>) -> usize {
        let mut w = 0;
        for (i, span) in (first..).zip(spans) {
            let start = w;
            w = match V::DIM {
                1 => self.fill_one::<1>(i, buf, w),
                2 => self.fill_one::<2>(i, buf, w),
                _ => self.fill_one::<3>(i, buf, w),
            };
            let out = &mut buf[start..w];
            if !self.ascending && !out.is_sorted() {
                out.sort_unstable();
            }
            assert!(w < u32::MAX as usize, "neighbour block too long for u32 offsets");
            *span = [start as u32, w as u32];
        }
        w
    }

    /// Append the neighbours `j != i` of particle `i` to `buf` from slot `w`;
    /// returns the new end.
    #[inline]
    fn fill_one<const D: usize>(&self, i: usize, buf: &mut Vec<u32>, mut w: usize) -> usize {
        self.scan::<D>(i, |v| {
            let m = v.order.len();
            if buf.len() < w + m {
                buf.resize((w + m).max(2 * buf.len()), 0);
            }
            let out = &mut buf[w..w + m];
            w += v.compress(out, i as u32);
        });
        w
    }
}

/// One contiguous run of candidate slots for particle `i`: their
/// coordinates, radii and particle indices (slices of equal length).
struct Run<'a, const D: usize> {
    cols: [&'a [f64]; D],
    /// The slots' radii, or `None` when all are `rl`.
    rad: Option<&'a [f64]>,
    rl: f64,
    order: &'a [u32],
    xi: [f64; D],
    ri: f64,
    skin: f64,
}

impl<const D: usize> Run<'_, D> {
    /// Append the run's slots `j != me` within `0.5 (R_i + R_j) + skin` of
    /// `x_i` to the front of `out` (as long as the run); returns how many.
    #[inline(always)]
    fn compress(&self, out: &mut [u32], me: u32) -> usize {
        match self.rad {
            None => {
                let c = 0.5 * (self.ri + self.rl) + self.skin;
                self.compress_by(out, me, |_| c)
            }
            Some(rad) => self.compress_by(out, me, |k| 0.5 * (self.ri + rad[k]) + self.skin),
        }
    }

    /// [`Run::compress`] with the cut-off of slot `k` given by `cut(k)`.
    #[inline(always)]
    fn compress_by(&self, out: &mut [u32], me: u32, cut: impl Fn(usize) -> f64) -> usize {
        // Branch-free: every slot is written at the cursor, which advances
        // only for a neighbour.
        let mut c = 0;
        for (k, &j) in self.order.iter().enumerate() {
            // Same arithmetic as (x_k - x_i).norm2(): ((dx dx + dy dy) + dz dz).
            let d = self.cols[0][k] - self.xi[0];
            let mut d2 = d * d;
            for a in 1..D {
                let d = self.cols[a][k] - self.xi[a];
                d2 += d * d;
            }
            let r = cut(k);
            out[c] = j;
            c += usize::from((d2 < r * r) & (j != me));
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::periodic::Periodic;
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
        let p0 = (s.list.blocks[0].as_ptr(), s.list.spans.as_ptr(), s.scoord.as_ptr(), s.x_ref.as_ptr());
        let shifted: Vec<DVec2> = pos.iter().map(|&x| x + DVec2::new(0.5, 0.0)).collect();
        assert!(s.update(&shifted, &r));
        assert_eq!(p0, (s.list.blocks[0].as_ptr(), s.list.spans.as_ptr(), s.scoord.as_ptr(), s.x_ref.as_ptr()));
    }

    #[test]
    fn levels_by_powers_of_two_of_the_cut_off() {
        assert_eq!(raw_level(1.0, 1.0, 8), 0);
        assert_eq!(raw_level(1.999, 1.0, 8), 0);
        assert_eq!(raw_level(2.0, 1.0, 8), 1);
        assert_eq!(raw_level(15.9, 1.0, 8), 3);
        assert_eq!(raw_level(1e9, 1.0, 8), 7);
        assert_eq!(raw_level(3.0, 0.0, 4), 3, "q_min 0: the rest go to the last level");
        assert_eq!(raw_level(0.0, 0.0, 4), 0);
    }

    /// A fine lattice (spacing 1, radius `r`) beside a coarse one (spacing 4,
    /// radius 4 r), in 2D.
    fn two_scales(r: f64) -> (Vec<DVec2>, Vec<f64>) {
        let mut pos: Vec<DVec2> = (0..400).map(|k| DVec2::new((k % 20) as f64, (k / 20) as f64)).collect();
        pos.extend((0..64).map(|k| DVec2::new(21.0 + 4.0 * (k % 8) as f64, 4.0 * (k / 8) as f64)));
        let radius = (0..pos.len()).map(|i| if i < 400 { r } else { 4.0 * r }).collect();
        (pos, radius)
    }

    #[test]
    fn two_levels_equal_brute_force_and_one_level() {
        let (pos, r) = two_scales(2.6);
        let mut s = VerletSearch::new(0.26);
        s.rebuild(&pos, &r);
        assert_eq!(s.grid().n_levels(), 2);
        assert_eq!(s.grid().len(), pos.len());
        assert_eq!(as_vecs(s.list()), brute(&pos, &r, 0.26));
        let mut one = VerletSearch::new(0.26);
        one.set_max_levels(1);
        one.rebuild(&pos, &r);
        assert_eq!(one.grid().n_levels(), 1);
        assert_eq!(one.list(), s.list());
        // The coarse particle next to the fine block sees fine ones.
        assert!(s.list().neighbours(400).iter().any(|&j| j < 400));
    }

    #[test]
    fn periodic_pairs_cross_the_faces_and_wraps_are_not_moves() {
        // 10 x 10 lattice of spacing 1 in the periodic box [0, 10)^2: every
        // particle has the 8 neighbours of an interior one.
        let pos: Vec<DVec2> = (0..100).map(|k| DVec2::new((k % 10) as f64, (k / 10) as f64)).collect();
        let r = vec![1.5; 100];
        let per = Periodic::new(DVec2::ZERO, DVec2::splat(10.0), [true, true, false]);
        let mut s = VerletSearch::new(0.2);
        s.set_periodic(Some(per));
        assert!(s.update(&pos, &r));
        assert!((0..100).all(|i| s.list().neighbours(i).len() == 8));
        assert_eq!(s.list().neighbours(0), &[1, 9, 10, 11, 19, 90, 91, 99]);
        // The caller wraps a particle that crossed x = 0: no rebuild.
        let mut moved = pos.clone();
        moved[0].x = -0.05;
        moved[0] = per.wrap(moved[0]);
        assert!((moved[0].x - 9.95).abs() < 1e-12);
        assert!(!s.update(&moved, &r));
        assert!(s.staleness(&moved, &r) < 0.051);
        // Only x periodic: a corner has 5 neighbours.
        s.set_periodic(Some(Periodic::new(DVec2::ZERO, DVec2::splat(10.0), [true, false, false])));
        assert!(s.update(&pos, &r));
        assert_eq!(s.list().neighbours(0), &[1, 9, 10, 11, 19]);
        s.set_periodic(None);
        assert!(s.update(&pos, &r));
        assert_eq!(s.list().neighbours(0), &[1, 10, 11]);
    }

    #[test]
    #[should_panic(expected = "must exceed twice the largest pair support plus skin")]
    fn periodic_box_too_short_panics() {
        let pos = vec![DVec3::ZERO, DVec3::ONE];
        let mut s = VerletSearch::new(0.1);
        s.set_periodic(Some(Periodic::new(DVec3::ZERO, DVec3::new(1.0, 1.0, 2.1), [false, false, true])));
        s.rebuild(&pos, &[1.0, 0.9]);
    }

    #[test]
    fn multi_level_periodic_rebuild_reuses_buffers() {
        let (pos, r) = two_scales(2.6);
        let mut s = VerletSearch::new(0.3);
        s.set_periodic(Some(Periodic::new(DVec2::new(-0.5, -0.5), DVec2::new(60.0, 40.0), [true, true, false])));
        s.rebuild(&pos, &r);
        let p0 = (s.list.blocks[0].as_ptr(), s.wpos.as_ptr(), s.scoord.as_ptr(), s.x_ref.as_ptr());
        let shifted: Vec<DVec2> = pos.iter().map(|&x| x + DVec2::new(0.5, 0.0)).collect();
        assert!(s.update(&shifted, &r));
        assert_eq!(p0, (s.list.blocks[0].as_ptr(), s.wpos.as_ptr(), s.scoord.as_ptr(), s.x_ref.as_ptr()));
    }
}
