//! Two-sided faces (shell and beam mid-surfaces): which side of the surface each slave came
//! from, and where the surface ends. The rule is in the crate docs ("Two-sided faces"); here
//! is how it is found and why it is found so.
//!
//! - Memory. Per slave id, a [`Memo`]: the face, the side of it (relative to its normal),
//!   whether the slave is behind that side now (counted already), and the stamp of the call
//!   that wrote it. A memory is valid only at the call after the one that wrote it, so a
//!   slave out of reach (or absent) at a call is forgotten without a write and a stale
//!   entry pushes no one; the table grows to the largest id once.
//! - Sheets and flips. Faces joined by manifold edges (3D: an edge of exactly two faces; 2D:
//!   a node of exactly two segments) form a sheet, and each face gets a flip bit so that its
//!   normal, negated by it, points to the same side of the sheet as its neighbours' (a union
//!   find with parity over the shared edges: a 2D node that ends one segment and starts the
//!   other, a 3D edge run one way by one face and the other way by the other, keeps the
//!   orientation). When the nearest face changes, the side relative to the new face is the
//!   old side, negated when the two flips differ. The sign of the two normals' dot product
//!   would say the same on a gently curved shell and the opposite round a fold sharper than
//!   90 degrees (a hairpin, the trailing edge of a thin foil), where a slave sliding round
//!   the outside would be taken for a crossing and pushed through. Only faces of one sheet
//!   that share a node relate so: a jump farther (between the turns of a spiral the same
//!   sheet has opposite sides facing each other) or across a T-junction takes the side
//!   afresh. A non-orientable sheet (a Moebius strip) has one seam where the flips are wrong.
//! - Sign at a face's rim. On an edge (3D) or end node (2D) shared with one neighbour, the
//!   side a slave is on is the sign of its offset along the pseudo-normal, the sum of the
//!   two consistently oriented face normals: the face normal alone gives the wrong sign
//!   outside a fold sharper than 90 degrees. Baerentzen & Aanaes (2005, "Signed distance
//!   computation using the angle weighted pseudonormal", IEEE TVCG 11(3), theorem 1) prove
//!   this sign for the closest point on an edge of a closed manifold. At a 3D vertex (which
//!   needs their angle-weighted sum over the fan) and on a non-manifold edge or node the
//!   side is ambiguous: the memory is kept as it was and no crossing is decided there. The
//!   push itself keeps the memoryless direction (the face normal to the side the slave is
//!   on) wherever the slave is not behind, so that nothing changes where nothing crosses.
//! - Free edges and nodes: an edge of one face, every node on one (3D); a node of one
//!   segment (2D). The push from a free edge is along x - c, and the memory takes the side
//!   the slave is on (water goes round a free edge legitimately).
//!
//! What the memory catches: a slave seen within reach on its side at one call and within
//! reach behind the mid-surface at the next, so a relative normal speed below the reach per
//! step, v dt < t + h/2 (the contact's stable step t/c allows v up to about c). A slave
//! found out of reach behind its remembered face (through the face's interior) is counted,
//! then forgotten: it got through.

use ditch_math::{Face, Vector};

use crate::MasterSurface;

/// A face or slave that is not there.
const NONE: u32 = u32::MAX;
/// Flag bit: local vertex `v` of the face is a free node.
const fn free_vertex(v: usize) -> u8 {
    1 << v
}
/// Flag bit: local edge `e` (from vertex e to vertex e + 1) of the face is free (3D).
const fn free_edge(e: usize) -> u8 {
    1 << (3 + e)
}
/// Flag bit: the face's normal, negated, points to the side of its sheet that the sheet's
/// reference face's normal points to.
const FLIPPED: u8 = 1 << 6;

/// What a slave remembers of its last call within reach of a two-sided face.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Memo {
    /// The face.
    pub face: u32,
    /// The call it was written at ([`Sides::last`] at the next call if it is valid).
    stamp: u32,
    /// The side of the face it belongs to: +1 on the normal's side, -1 behind.
    pub side: i8,
    /// Found behind that side (crossed, counted already).
    pub behind: bool,
}

impl Memo {
    const NEVER: Memo = Memo { face: NONE, stamp: 0, side: 1, behind: false };
}

/// The two-sided state of a [`MasterSurface`]: its topology and the slaves' side memory.
#[derive(Clone, Default)]
pub(crate) struct Sides {
    /// (a checksum of the faces, the node count) the topology was found for.
    built: Option<(u64, usize)>,
    /// Per face: free vertices and edges, the flip bit.
    flags: Vec<u8>,
    /// Per face: its sheet (a representative face).
    sheet: Vec<u32>,
    /// Per face: the face across local edge e (3D) or at end node e (2D), or [`NONE`]
    /// (free, or shared by more than two faces).
    across: Vec<[u32; 3]>,
    /// Per slave id.
    memo: Vec<Memo>,
    /// The stamp of the memories of the last call.
    last: u32,
}

impl std::fmt::Debug for Sides {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let free = self.flags.iter().map(|b| (b >> 3 & 7).count_ones()).sum::<u32>();
        f.debug_struct("Sides")
            .field("built", &self.built)
            .field("free_edges", &free)
            .field("remembered", &self.memo.iter().filter(|m| m.stamp == self.last).count())
            .finish()
    }
}

/// Where on face k the closest point lies, for the two-sided rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Rim {
    /// Inside the face (no weight 0).
    Interior,
    /// On a free edge or node.
    Free,
    /// On an edge (3D) or end node (2D) shared with exactly this other face.
    Across(u32),
    /// On a 3D vertex, or an edge or node shared by more than two faces.
    Ambiguous,
}

/// The two-sided rule's answer for one slave.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Resolved<V> {
    /// Unit direction of the push.
    pub dir: V,
    /// Signed distance from the mid-surface on the slave's side (negative: crossed).
    pub s: f64,
    /// The side to remember (+1 or -1, relative to the face's normal).
    pub side: i8,
    /// Found behind its side.
    pub behind: bool,
    /// Found behind for the first time: a crossing.
    pub crossed: bool,
}

impl Sides {
    /// Find the topology if the faces or the node count changed since it was found (a
    /// checksum of the faces, a pass over them: cheap beside the face grid's build); a new
    /// topology forgets every memory (face indices changed meaning).
    pub(crate) fn prepare(&mut self, faces: &[[u32; 3]], n_nodes: usize, nv: usize) {
        // FNV-1a over the node ids and the count
        let sum = faces.iter().flatten().fold(0xcbf2_9ce4_8422_2325u64 ^ faces.len() as u64, |h, &a| {
            (h ^ u64::from(a)).wrapping_mul(0x0000_0100_0000_01b3)
        });
        if self.built != Some((sum, n_nodes)) {
            self.build(faces, n_nodes, nv);
            self.built = Some((sum, n_nodes));
            self.forget();
        }
    }

    /// Forget every slave's side (no allocation: the memories become stale).
    pub(crate) fn forget(&mut self) {
        self.last = self.last.wrapping_add(1);
        if self.last == 0 {
            // after 2^32 calls: stamps would repeat
            self.memo.fill(Memo::NEVER);
            self.last = 1;
        }
    }

    /// The end of a call: what was written at it becomes the memory of the next.
    pub(crate) fn end_call(&mut self) {
        self.forget();
    }

    /// The memory of slave `id` from the last call, if any.
    pub(crate) fn recall(&self, id: u32) -> Option<Memo> {
        self.memo.get(id as usize).copied().filter(|m| m.stamp == self.last && self.last != 0)
    }

    /// Remember, for the next call, that slave `id` is near `face` on `side`.
    pub(crate) fn remember(&mut self, id: u32, face: u32, side: i8, behind: bool) {
        let i = id as usize;
        if i >= self.memo.len() {
            self.memo.resize(i + 1, Memo::NEVER);
        }
        self.memo[i] = Memo { face, stamp: self.last.wrapping_add(1), side, behind };
    }

    /// Free edges and nodes, sheets and flips, neighbours across edges.
    fn build(&mut self, faces: &[[u32; 3]], n_nodes: usize, nv: usize) {
        let nf = faces.len();
        self.flags.clear();
        self.flags.resize(nf, 0);
        self.across.clear();
        self.across.resize(nf, [NONE; 3]);
        let mut parent: Vec<u32> = (0..nf as u32).collect();
        let mut parity = vec![0u8; nf];
        let mut free_node = vec![false; n_nodes];
        // (the node pair, the face, its local edge or node, the direction) of every edge
        // (3D) or end node (2D), sorted so that the uses of one edge or node are adjacent
        let mut uses: Vec<(u32, u32, u32, u8, bool)> = Vec::with_capacity(nv * nf);
        for (k, f) in faces.iter().enumerate() {
            if nv == 2 {
                uses.push((f[0], f[0], k as u32, 0, false));
                if f[1] != f[0] {
                    uses.push((f[1], f[1], k as u32, 1, true));
                }
            } else {
                for e in 0..3 {
                    let (a, b) = (f[e], f[(e + 1) % 3]);
                    if a != b {
                        uses.push((a.min(b), a.max(b), k as u32, e as u8, a < b));
                    }
                }
            }
        }
        uses.sort_unstable();
        for group in uses.chunk_by(|p, q| (p.0, p.1) == (q.0, q.1)) {
            match *group {
                [(a, b, k, e, _)] => {
                    if nv == 3 {
                        self.flags[k as usize] |= free_edge(e as usize);
                    }
                    (free_node[a as usize], free_node[b as usize]) = (true, true);
                }
                // Consistent orientation: a 2D node that ends one segment and starts the
                // other; a 3D edge run one way by one face and the other way by the other.
                [(_, _, k, e, dk), (_, _, j, g, dj)] if k != j => {
                    self.across[k as usize][e as usize] = j;
                    self.across[j as usize][g as usize] = k;
                    union(&mut parent, &mut parity, k, j, u8::from(dk == dj));
                }
                _ => {}
            }
        }
        self.sheet.clear();
        for (k, f) in faces.iter().enumerate() {
            for v in 0..nv {
                if free_node[f[v] as usize] {
                    self.flags[k] |= free_vertex(v);
                }
            }
            let (root, p) = find(&mut parent, &mut parity, k as u32);
            self.sheet.push(root);
            if p == 1 {
                self.flags[k] |= FLIPPED;
            }
        }
    }

    /// Where on face `k` the closest point of weights `w` lies.
    fn rim(&self, k: usize, w: &[f64; 3], nv: usize) -> Rim {
        let flags = self.flags[k];
        let feature = |free: u8, slot: usize| {
            if flags & free != 0 {
                Rim::Free
            } else {
                match self.across[k][slot] {
                    NONE => Rim::Ambiguous,
                    j => Rim::Across(j),
                }
            }
        };
        if nv == 2 {
            return match (w[0] == 0.0, w[1] == 0.0) {
                (_, true) => feature(free_vertex(0), 0),
                (true, false) => feature(free_vertex(1), 1),
                (false, false) => Rim::Interior,
            };
        }
        match w.iter().filter(|&&wv| wv == 0.0).count() {
            0 => Rim::Interior,
            1 => {
                let z = w.iter().position(|&wv| wv == 0.0).unwrap_or(0);
                let e = (z + 1) % 3;
                feature(free_edge(e), e)
            }
            2 => {
                let u = w.iter().position(|&wv| wv != 0.0).unwrap_or(0);
                if flags & free_vertex(u) != 0 { Rim::Free } else { Rim::Ambiguous }
            }
            _ => Rim::Ambiguous,
        }
    }

    /// True when faces `a` and `b` have opposite flips (their normals point to opposite
    /// sides of their sheet).
    fn flipped(&self, a: usize, b: usize) -> bool {
        (self.flags[a] ^ self.flags[b]) & FLIPPED != 0
    }

    /// The side `m` remembered, carried to face `k`: the same face, or a face of its sheet
    /// sharing a node with it; `None` otherwise.
    fn carry(&self, faces: &[[u32; 3]], nv: usize, m: Memo, k: u32) -> Option<i8> {
        if m.face == k {
            return Some(m.side);
        }
        let (a, b) = (m.face as usize, k as usize);
        let share = faces[a][..nv].iter().any(|n| faces[b][..nv].contains(n));
        if self.sheet[a] != self.sheet[b] || !share {
            return None;
        }
        Some(if self.flipped(a, b) { -m.side } else { m.side })
    }
}

/// Weighted union with parity: faces `a` and `b` join one sheet, `rel` = 1 when their
/// orientations are opposite.
fn union(parent: &mut [u32], parity: &mut [u8], a: u32, b: u32, rel: u8) {
    let (ra, pa) = find(parent, parity, a);
    let (rb, pb) = find(parent, parity, b);
    if ra != rb {
        parent[rb as usize] = ra;
        parity[rb as usize] = pa ^ pb ^ rel;
    }
    // ra == rb with pa ^ pb != rel: a non-orientable sheet; the flip stays that of the tree
}

/// The sheet of face `k` and its parity against the sheet's root, compressing the path.
fn find(parent: &mut [u32], parity: &mut [u8], k: u32) -> (u32, u8) {
    let (mut root, mut p) = (k, 0);
    while parent[root as usize] != root {
        p ^= parity[root as usize];
        root = parent[root as usize];
    }
    let (mut x, mut px) = (k, p);
    while x != root {
        let next = parent[x as usize];
        let p_next = px ^ parity[x as usize];
        parent[x as usize] = root;
        parity[x as usize] = px;
        (x, px) = (next, p_next);
    }
    (root, p)
}

/// The two-sided rule for a slave at `x` whose nearest face is `k` (a face with half
/// thickness > 0, unit normal `n`), closest point `c` at weights `w`, distance `d` within
/// reach, and its memory `memo` from the last call (see the module docs).
pub(crate) fn resolve<V: Vector>(
    surf: &MasterSurface<V>,
    (k, n): (u32, V),
    x: V,
    (c, w): (V, &[f64; 3]),
    d: f64,
    memo: Option<Memo>,
) -> Resolved<V> {
    let sides = &surf.sides;
    let nv = <V::Face as Face<V>>::NV;
    let r = x - c;
    let side = r.dot(n);
    // the memoryless rule: pushed away from the side of the normal it is on
    let away = if side < 0.0 { -n } else { n };
    let carried = memo.and_then(|m| sides.carry(&surf.faces, nv, m, k).map(|s| (s, m.behind)));
    let here = |along: f64| if along < 0.0 { -1 } else { 1 };
    let offset = match sides.rim(k as usize, w, nv) {
        Rim::Free if d > 0.0 => {
            let now = if side == 0.0 { carried.map_or(1, |(s, _)| s) } else { here(side) };
            return Resolved { dir: r / d, s: d, side: now, behind: false, crossed: false };
        }
        Rim::Free | Rim::Interior => side,
        Rim::Across(j) => {
            let nj = surf.face(j as usize).normal();
            r.dot(if sides.flipped(k as usize, j as usize) { n - nj } else { n + nj })
        }
        Rim::Ambiguous => {
            let (sigma, behind) = carried.unwrap_or((here(side), false));
            return Resolved { dir: away, s: d, side: sigma, behind, crossed: false };
        }
    };
    let Some((sigma, was_behind)) = carried else {
        return Resolved { dir: away, s: d, side: here(offset), behind: false, crossed: false };
    };
    let behind = offset * f64::from(sigma) < 0.0;
    if !behind {
        // exactly on the mid-surface plane: to the remembered side
        let dir = if side == 0.0 && sigma < 0 { -n } else { away };
        return Resolved { dir, s: d, side: sigma, behind, crossed: false };
    }
    let dir = if sigma < 0 { -n } else { n };
    Resolved { dir, s: -d, side: sigma, behind, crossed: !was_behind }
}

/// True when a slave at `x`, out of reach of every face, is behind the face it remembers
/// (through its interior) and was not counted there already: it went through faster than
/// the layer could catch it.
pub(crate) fn leaked<V: Vector>(surf: &MasterSurface<V>, m: Memo, x: V) -> bool {
    if m.behind {
        return false;
    }
    let face = surf.face(m.face as usize);
    let (c, w) = face.closest(x);
    let nv = <V::Face as Face<V>>::NV;
    w[..nv].iter().all(|&wv| wv > 0.0) && (x - c).dot(face.normal()) * f64::from(m.side) < 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn built(faces: &[[u32; 3]], n_nodes: usize, nv: usize) -> Sides {
        let mut s = Sides::default();
        s.prepare(faces, n_nodes, nv);
        s
    }

    /// A 2D polyline: its two end nodes are free, the inner nodes join their segments;
    /// a reversed segment is flipped against its neighbours.
    #[test]
    fn polyline_ends_are_free_and_flips_follow_the_winding() {
        let s = built(&[[0, 1, 0], [1, 2, 1], [3, 2, 3]], 4, 2);
        assert_eq!(s.flags[0] & 3, free_vertex(0));
        assert_eq!(s.flags[1] & 3, 0);
        assert_eq!(s.flags[2] & 3, free_vertex(0), "node 3 starts the reversed segment");
        assert_eq!(s.across, vec![[NONE, 1, NONE], [0, 2, NONE], [NONE, 1, NONE]]);
        assert!(!s.flipped(0, 1) && s.flipped(1, 2) && s.flipped(0, 2));
        assert!(s.sheet.iter().all(|&r| r == s.sheet[0]));
        assert_eq!(s.rim(0, &[1.0, 0.0, 0.0], 2), Rim::Free);
        assert_eq!(s.rim(0, &[0.0, 1.0, 0.0], 2), Rim::Across(1));
        assert_eq!(s.rim(1, &[0.5, 0.5, 0.0], 2), Rim::Interior);
    }

    /// A 2D T: three segments at one node; none is free there, none crosses to another.
    #[test]
    fn a_t_junction_splits_sheets() {
        let s = built(&[[0, 1, 0], [1, 2, 1], [1, 3, 1]], 4, 2);
        assert_eq!(s.rim(0, &[0.0, 1.0, 0.0], 2), Rim::Ambiguous);
        assert_ne!(s.sheet[0], s.sheet[1]);
        let m = Memo { face: 0, stamp: 1, side: 1, behind: false };
        assert_eq!(s.carry(&[[0, 1, 0], [1, 2, 1], [1, 3, 1]], 2, m, 1), None);
    }

    /// A unit square of two quads split in triangles, one quad wound the other way: the
    /// outer edges are free, the diagonals and the middle edge are not; the flips say which
    /// triangles are reversed; a corner node is a free vertex of every triangle at it.
    #[test]
    fn quad_plate_edges_and_flips() {
        // nodes 0 1 2 along y = 0, 3 4 5 along y = 1
        let faces = [[0, 1, 4], [0, 4, 3], [1, 5, 4], [1, 2, 5]];
        let s = built(&faces, 6, 3);
        let free: Vec<u8> = s.flags.iter().map(|b| b >> 3 & 7).collect();
        // [0,1,4]: 0-1 free; 1-4 shared; 4-0 diagonal. [0,4,3]: 4-3 free, 3-0 free.
        // [1,5,4]: 1-5 diagonal, 5-4 free, 4-1 shared. [1,2,5]: 1-2, 2-5 free, 5-1 diagonal.
        assert_eq!(free, vec![0b001, 0b110, 0b010, 0b011]);
        assert!(s.flags.iter().all(|b| b & 7 == 7), "every node is on the boundary");
        assert!(!s.flipped(0, 1), "one quad, same winding");
        // [0,1,4] runs 1->4, [1,5,4] runs 4->1: consistent; [1,2,5] runs 5->1, [1,5,4] runs 1->5
        assert!(!s.flipped(0, 2) && !s.flipped(2, 3));
        let reversed = built(&[[0, 1, 4], [0, 4, 3], [1, 4, 5], [1, 5, 2]], 6, 3);
        assert!(reversed.flipped(0, 2) && !reversed.flipped(2, 3) && reversed.flipped(1, 3));
        assert_eq!(s.rim(0, &[0.5, 0.5, 0.0], 3), Rim::Free, "on edge 0-1");
        assert_eq!(s.rim(0, &[0.0, 0.5, 0.5], 3), Rim::Across(2), "on edge 1-4");
        assert_eq!(s.rim(0, &[0.0, 0.0, 1.0], 3), Rim::Free, "at node 4, on the free edge 4-3");
    }

    /// An interior node of a plate is no free vertex; the closest point on it is ambiguous.
    #[test]
    fn an_inner_vertex_is_ambiguous() {
        // a fan of 4 triangles around node 4 of a 3 x 3 node square
        let faces = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]];
        let s = built(&faces, 5, 3);
        assert_eq!(s.rim(0, &[0.0, 0.0, 1.0], 3), Rim::Ambiguous);
        assert_eq!(s.rim(0, &[0.0, 1.0, 0.0], 3), Rim::Free, "node 1 is on the rim of the fan");
    }

    /// Memories last one call; `forget` drops them; a new face count forgets too.
    #[test]
    fn memories_last_one_call() {
        let faces = [[0, 1, 0]];
        let mut s = built(&faces, 2, 2);
        s.remember(7, 0, -1, false);
        assert_eq!(s.recall(7), None, "not before the call ends");
        s.end_call();
        assert_eq!(s.recall(7).map(|m| m.side), Some(-1));
        assert_eq!(s.recall(3), None);
        s.end_call();
        assert_eq!(s.recall(7), None, "not seen at the last call");
        s.remember(7, 0, 1, false);
        s.end_call();
        s.prepare(&[[0, 1, 0], [1, 2, 1]], 3, 2);
        assert_eq!(s.recall(7), None);
    }
}
