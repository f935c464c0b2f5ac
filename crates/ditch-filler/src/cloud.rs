//! The working particle set of a fill: positions and sizes of the particles
//! followed by their ghosts (structure of arrays), the neighbour list, and the
//! scratch buffers the passes reuse, so that an iteration does not allocate.

use ditch_kernels::{Kernel, Wendland};
use ditch_neighbours::{NeighbourList, VerletSearch};
use rayon::prelude::*;

use crate::domain::Domain;
use crate::geom::FillDim;
use crate::ghosts::Ghosts;
use crate::size::Size;

/// Particles per rayon task in the gather passes (and per partial sum).
const CHUNK: usize = 256;

/// Ghosts are made for particles within this many kernel supports (plus the skin) of a wall.
const GHOST_MARGIN: f64 = 1.2;

/// The particle set being relaxed.
pub(crate) struct Cloud<'a, V: FillDim> {
    pub(crate) domain: &'a Domain<V>,
    pub(crate) size: &'a Size<V>,
    /// h / dx.
    pub(crate) h_factor: f64,
    /// Number of particles; ghosts follow them in `pos` and `h`.
    pub(crate) n: usize,
    pub(crate) pos: Vec<V>,
    pub(crate) h: Vec<f64>,
    radius: Vec<f64>,
    /// Target field values at the particles (before the global scale).
    raw: Vec<f64>,
    /// New positions written by a pass.
    pub(crate) next: Vec<V>,
    pub(crate) ghosts: Ghosts,
    ghosts_on: bool,
    search: VerletSearch<V>,
    /// Skin over h: particle i's interaction radius in the list is (2 + skin) h_i.
    skin: f64,
    /// Positions and sizes at the last rebuild (particles and ghosts).
    x_ref: Vec<V>,
    h_ref: Vec<f64>,
    rebuilds: usize,
    /// Partial results of the passes, one per chunk, combined in order (deterministic).
    partial: Vec<[f64; 8]>,
}

impl<'a, V: FillDim> Cloud<'a, V> {
    /// A set at `pos`; `skin` is the Verlet skin over h (each particle's own skin is `skin h_i`).
    pub(crate) fn new(
        domain: &'a Domain<V>,
        size: &'a Size<V>,
        h_factor: f64,
        pos: Vec<V>,
        ghosts_on: bool,
        skin: f64,
    ) -> Self {
        let n = pos.len();
        Self {
            domain,
            size,
            h_factor,
            n,
            pos,
            h: vec![0.0; n],
            radius: Vec::new(),
            raw: vec![0.0; n],
            next: vec![V::ZERO; n],
            ghosts: Ghosts::default(),
            ghosts_on,
            search: VerletSearch::new(0.0),
            skin,
            x_ref: Vec::new(),
            h_ref: Vec::new(),
            rebuilds: 0,
            partial: Vec::new(),
        }
    }

    /// Number of neighbour-list builds so far.
    pub(crate) fn rebuilds(&self) -> usize {
        self.rebuilds
    }

    /// Evaluate the size field at the particles and return the scale k for
    /// which sum_i (k h(x_i) / h_factor)^DIM equals the domain volume.
    pub(crate) fn eval_sizes(&mut self) -> f64 {
        let (size, pos) = (self.size, &self.pos);
        self.raw.par_iter_mut().enumerate().with_min_len(CHUNK).for_each(|(i, r)| *r = size.eval(pos[i]));
        let hf = self.h_factor;
        let raw = &self.raw;
        let s = reduce(&mut self.partial, self.n, |i| [(raw[i] / hf).powi(V::DIM as i32), 0.0], sum2)[0];
        (self.domain.volume() / s).powf(1.0 / V::DIM as f64)
    }

    /// Set h_i = k h(x_i) from the last [`Cloud::eval_sizes`].
    pub(crate) fn scale_sizes(&mut self, k: f64) {
        let raw = &self.raw;
        self.h[..self.n].par_iter_mut().enumerate().with_min_len(CHUNK).for_each(|(i, h)| *h = k * raw[i]);
    }

    /// Move the ghosts with their sources and rebuild ghosts and neighbour
    /// list when the list may miss a pair (or `force`).
    ///
    /// The list holds the pairs with r_ij < (2 + skin) h_ij at the build. A
    /// pair within 2 h_ij now is in it as long as every particle moved by
    /// |d_k| and grew by dh_k with |d_k| + max(dh_k, 0) <= skin h_k / 2
    /// (h_k at the build): the test here, a per-particle skin, so large
    /// particles may move farther than small ones between rebuilds.
    pub(crate) fn refresh(&mut self, force: bool) {
        self.place_ghosts();
        if force || self.stale() {
            if self.ghosts_on {
                let skin = self.skin;
                self.ghosts.regenerate(self.domain, &self.pos[..self.n], &self.h[..self.n], self.h_factor, |h| {
                    (GHOST_MARGIN * Wendland::SUPPORT + skin) * h
                });
                self.place_ghosts();
            }
            let (h, skin) = (&self.h, self.skin);
            self.radius
                .par_iter_mut()
                .enumerate()
                .with_min_len(CHUNK)
                .for_each(|(i, r)| *r = (Wendland::SUPPORT + skin) * h[i]);
            self.search.rebuild(&self.pos, &self.radius);
            self.x_ref.clone_from(&self.pos);
            self.h_ref.clone_from(&self.h);
            self.rebuilds += 1;
        }
    }

    /// True when some particle moved or grew too much for the list (see [`Cloud::refresh`]).
    fn stale(&self) -> bool {
        if self.x_ref.len() != self.pos.len() {
            return true;
        }
        let half = 0.5 * self.skin;
        (0..self.pos.len()).into_par_iter().with_min_len(4 * CHUNK).any(|k| {
            let e = (self.pos[k] - self.x_ref[k]).norm() + (self.h[k] - self.h_ref[k]).max(0.0);
            e.is_nan() || e > half * self.h_ref[k]
        })
    }

    fn place_ghosts(&mut self) {
        self.ghosts.place(self.domain, self.n, &mut self.pos, &mut self.h);
        self.radius.resize(self.h.len(), 0.0);
    }

    /// The neighbour list (particles and ghosts; pairs within (2 + skin) h_ij at the last build).
    pub(crate) fn list(&self) -> &NeighbourList {
        self.search.list()
    }

    /// Accept the positions of the last pass, wrapped along the periodic axes (a wrapped
    /// particle has moved a period: the next refresh rebuilds the list).
    pub(crate) fn commit(&mut self) {
        let (n, domain) = (self.n, self.domain);
        self.pos[..n].par_iter_mut().zip(self.next[..n].par_iter()).with_min_len(CHUNK).for_each(|(x, &y)| {
            *x = domain.wrap(y);
        });
    }

    /// Run `f(i) -> (new position, partial)` over the particles in parallel,
    /// writing the positions to `next` and combining the partials with `op` in
    /// a fixed order: bit-identical whatever the thread count.
    pub(crate) fn gather(
        &mut self,
        f: impl Fn(&Self, usize) -> (V, [f64; 8]) + Sync,
        op: fn([f64; 8], [f64; 8]) -> [f64; 8],
    ) -> [f64; 8] {
        let mut next = std::mem::take(&mut self.next);
        let mut partial = std::mem::take(&mut self.partial);
        let n = self.n;
        partial.resize(n.div_ceil(CHUNK), [0.0; 8]);
        let me = &*self;
        next[..n].par_chunks_mut(CHUNK).zip(partial.par_iter_mut()).enumerate().for_each(|(c, (out, acc))| {
            let mut a: Option<[f64; 8]> = None;
            for (k, o) in out.iter_mut().enumerate() {
                let (x, p) = f(me, c * CHUNK + k);
                *o = x;
                a = Some(a.map_or(p, |a| op(a, p)));
            }
            *acc = a.unwrap_or([0.0; 8]);
        });
        let total = partial.iter().copied().reduce(op).unwrap_or([0.0; 8]);
        self.next = next;
        self.partial = partial;
        total
    }
}

/// Combine per-particle values `f(i)` over `0..n` in fixed chunks (deterministic sum).
fn reduce(
    partial: &mut Vec<[f64; 8]>,
    n: usize,
    f: impl Fn(usize) -> [f64; 2] + Sync,
    op: fn([f64; 2], [f64; 2]) -> [f64; 2],
) -> [f64; 2] {
    partial.resize(n.div_ceil(CHUNK), [0.0; 8]);
    partial.par_iter_mut().enumerate().for_each(|(c, acc)| {
        let r = (c * CHUNK..((c + 1) * CHUNK).min(n)).map(&f).reduce(op).unwrap_or([0.0; 2]);
        acc[0] = r[0];
        acc[1] = r[1];
    });
    partial.iter().map(|a| [a[0], a[1]]).reduce(op).unwrap_or([0.0; 2])
}

fn sum2(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

/// Element-wise sum of partials.
pub(crate) fn sum8(a: [f64; 8], b: [f64; 8]) -> [f64; 8] {
    std::array::from_fn(|k| a[k] + b[k])
}
