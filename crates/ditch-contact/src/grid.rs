//! A bucket grid over the faces of a [`MasterSurface`]: each cell lists the faces whose
//! bounding box, grown by the face's reach, overlaps it, so that a point finds every face
//! within reach by looking in its own cell alone.

use ditch_math::{Face, Vector};

use crate::MasterSurface;

/// Faces bucketed by cell; the scratch of the build is kept, so a rebuild allocates
/// nothing once warm.
#[derive(Clone, Debug)]
pub(crate) struct FaceGrid<V> {
    origin: V,
    cell: f64,
    dims: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
    boxes: Vec<(V, V)>,
    ranges: Vec<[(usize, usize); 3]>,
    fill: Vec<u32>,
}

impl<V: Vector> FaceGrid<V> {
    /// An empty grid.
    pub(crate) fn new() -> Self {
        Self {
            origin: V::ZERO,
            cell: 1.0,
            dims: [1; 3],
            start: Vec::new(),
            items: Vec::new(),
            boxes: Vec::new(),
            ranges: Vec::new(),
            fill: Vec::new(),
        }
    }

    /// The cell holding `x`, `None` outside the grid.
    fn cell_of(&self, x: V) -> Option<usize> {
        let mut idx = 0;
        let mut stride = 1;
        for a in 0..V::DIM {
            let c = ((x[a] - self.origin[a]) / self.cell).floor();
            if c < 0.0 || c >= self.dims[a] as f64 {
                return None;
            }
            idx += c as usize * stride;
            stride *= self.dims[a];
        }
        Some(idx)
    }

    /// The faces that may lie within their reach of `x` (empty outside the grid).
    pub(crate) fn candidates(&self, x: V) -> &[u32] {
        match self.cell_of(x) {
            Some(c) => &self.items[self.start[c] as usize..self.start[c + 1] as usize],
            None => &[],
        }
    }

    /// Bucket the faces of `s`: every cell that face k's box, grown by `reach_of(k)`, overlaps.
    /// `reach_min` is a floor on the cell size's reach (the largest reach is used when larger).
    pub(crate) fn build(&mut self, s: &MasterSurface<V>, reach_min: f64, reach_of: impl Fn(usize) -> f64) {
        let reach = (0..s.faces.len()).map(&reach_of).fold(reach_min, f64::max);
        let mut boxes = std::mem::take(&mut self.boxes);
        boxes.clear();
        boxes.extend((0..s.faces.len()).map(|k| {
            let f = s.face(k);
            let (mut lo, mut hi) = (f.vertex(0), f.vertex(0));
            for v in 1..<V::Face as Face<V>>::NV {
                lo = lo.min_c(f.vertex(v));
                hi = hi.max_c(f.vertex(v));
            }
            let mut e = V::ZERO;
            for a in 0..V::DIM {
                e[a] = reach_of(k);
            }
            (lo - e, hi + e)
        }));
        let (mut lo, mut hi) = boxes.first().copied().unwrap_or((V::ZERO, V::ZERO));
        for &(a, b) in &boxes {
            lo = lo.min_c(a);
            hi = hi.max_c(b);
        }
        // Cells about the size of a face's reach box, but no more than ~1e6 of them.
        let mut cell = (2.0 * reach).max(1e-12);
        let ext = hi - lo;
        loop {
            let n: f64 = (0..V::DIM).map(|a| (ext[a] / cell).ceil().max(1.0)).product();
            if n <= 1e6 {
                break;
            }
            cell *= 2.0;
        }
        self.origin = lo;
        self.cell = cell;
        self.dims = [1; 3];
        for a in 0..V::DIM {
            self.dims[a] = (ext[a] / cell).ceil().max(1.0) as usize;
        }
        let ncell: usize = self.dims.iter().product();
        self.start.clear();
        self.start.resize(ncell + 1, 0);
        self.items.clear();
        // count, then fill (two passes over the same cell ranges)
        let mut ranges = std::mem::take(&mut self.ranges);
        ranges.clear();
        for &(a, b) in &boxes {
            let mut r = [(0usize, 0usize); 3];
            for d in 0..V::DIM {
                let i0 = ((a[d] - lo[d]) / cell).floor().max(0.0) as usize;
                let i1 = (((b[d] - lo[d]) / cell).floor() as usize).min(self.dims[d] - 1);
                r[d] = (i0, i1);
            }
            ranges.push(r);
        }
        let for_cells = |r: &[(usize, usize); 3], dims: &[usize; 3], f: &mut dyn FnMut(usize)| {
            let (z0, z1) = if V::DIM == 3 { r[2] } else { (0, 0) };
            for z in z0..=z1 {
                for y in r[1].0..=r[1].1 {
                    for x in r[0].0..=r[0].1 {
                        f(x + dims[0] * (y + dims[1] * z));
                    }
                }
            }
        };
        for r in &ranges {
            for_cells(r, &self.dims, &mut |c| self.start[c + 1] += 1);
        }
        for c in 0..ncell {
            self.start[c + 1] += self.start[c];
        }
        self.items.resize(self.start[ncell] as usize, 0);
        let mut fill = std::mem::take(&mut self.fill);
        fill.clear();
        fill.extend_from_slice(&self.start);
        for (k, r) in ranges.iter().enumerate() {
            for_cells(r, &self.dims, &mut |c| {
                self.items[fill[c] as usize] = k as u32;
                fill[c] += 1;
            });
        }
        (self.boxes, self.ranges, self.fill) = (boxes, ranges, fill);
    }
}
