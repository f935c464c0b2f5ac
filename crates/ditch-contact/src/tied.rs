//! Tied contact: slave points held to material points of master faces by penalty springs
//! that pull both ways, for an artificial interface inside one body of water.
//!
//! Groenenboom & Siemann (2015, section 2.2) use "a tied contact ... in case sliding does not
//! need to be considered, such as when an artificial interface between particles and
//! volumetric elements is used to represent a contiguous volume of fluid"; their ditching
//! model (section 4.2) has the far field of the pool in FE solids under a shallow SPH layer.
//! The master faces are the outer faces of that hex block (segments in 2D, triangles in 3D,
//! as a [`MasterSurface`] whose normals point into the particles); the slaves are the
//! particles found within a tie distance of them by [`TiedContact::tie`].
//!
//! Each tie remembers its face, the barycentric weights w of the slave's closest point on it
//! and the slave's signed normal offset g0 from the face at the moment it was tied. Every
//! step the slave i (mass m_i) feels a spring and dashpot back to that configuration,
//!
//! ```text
//!   k_i = kappa m_i (c / t)^2,   d_i = 2 zeta sqrt(k_i m_i)                       (1)
//!   free sliding (default):  g = (x_i - x_f) . n - g0,   f_i = -(k_i g + d_i (v_i - v_f) . n) n   (2)
//!   tied tangentially:       e = x_i - x_f - g0 n,       f_i = -(k_i e + d_i (v_i - v_f - g0 dn/dt)) (3)
//!   on the face's nodes a:   f_a = -w_a f_i,   x_f = sum_a w_a x_a,   v_f = sum_a w_a v_a        (4)
//! ```
//!
//! with n the face's current unit normal, t the tie thickness, c the reference sound speed
//! and zeta the fraction of critical damping: the stiffness rule (1) is that of the penalty
//! contact ([`crate::Contact`]). Unlike it, (2) and (3) act in tension as well as in
//! compression, so a pressure pulse, or the suction behind it, crosses the interface, and
//! since the weights sum to one, (4) makes action equal reaction to round-off.
//!
//! Tangential choice ([`Tangential`]). Water has no shear stiffness: the particles next to
//! the hex block slide along it as freely as along any other plane in the water, and a
//! tangential spring would give the interface a shear strength the fluid does not have
//! (it would drag the SPH layer along with the mesh, and turn the elements' hourglass or
//! numerical viscosity into a wall friction). So the default, [`Tangential::Free`], ties
//! the normal gap alone (2), and the tie point slides with the slave: each step the weights
//! are those of the slave's current closest point, on its face or, once that point reaches
//! the face's rim, on the nearest face sharing a node with it. Force and reaction then lie
//! on one normal line, so the pair also conserves angular momentum. [`Tangential::Tied`]
//! (3) keeps the material point of the face fixed, for an interface that must not slip
//! (a viscous fluid, a solid bonded to the particles).
//!
//! Particles are re-sorted by cell in the fluid, so their array index changes: ties are
//! keyed by the stable particle id (`ids`, e.g. `Particles::id`), and every call maps the
//! ids back to the current indices. Ids are small integers (below a few times the
//! particle count, as ditch-particles assigns them) and unique within one call.

use ditch_math::{Face, Vector};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::grid::FaceGrid;
use crate::{MasterSurface, Slaves};

/// Smallest chunk of slaves or ties given to one rayon task: below twice this count one
/// thread does all, as the work would not pay for the split.
const PAR_MIN: usize = 1024;

/// A slave id or index that is not there.
const NONE: u32 = u32::MAX;

/// What the tie does along the face.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Tangential {
    /// Normal-only tie, free sliding along the face (eq. 2 of the module docs): right for
    /// an inviscid fluid on both sides.
    #[default]
    Free,
    /// Tied to the face's material point in every direction (eq. 3).
    Tied,
}

/// Tied contact numerics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TiedParams {
    /// Tie thickness t [m], the length of the stiffness rule k = kappa m (c/t)^2.
    /// 0 means half the particle spacing (filled in by the scene).
    pub thickness: f64,
    /// Dimensionless penalty factor kappa (default 1).
    pub kappa: f64,
    /// Damping as a fraction of critical damping of the slave on its spring (default 0.1).
    pub damping: f64,
    /// Free sliding (default) or tangentially tied.
    pub tangential: Tangential,
}

impl Default for TiedParams {
    fn default() -> Self {
        Self { thickness: 0.0, kappa: 1.0, damping: 0.1, tangential: Tangential::Free }
    }
}

/// One tie: a slave (by stable id) and the point of a face it is held to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tie {
    /// Stable id of the slave.
    pub id: u32,
    /// The face (index into [`MasterSurface::faces`]); with [`Tangential::Free`] the face
    /// of the slave's closest point at the last step.
    pub face: u32,
    /// Barycentric weights of the tie point on the face's nodes (the third is 0 in 2D).
    pub w: [f64; 3],
    /// Signed normal offset g0 of the slave from the face when it was tied [m].
    pub offset: f64,
}

/// A tie's result at one step: the slave's current index (or [`NONE`]) and its force.
#[derive(Clone, Copy, Debug)]
struct Pull<V> {
    slot: u32,
    force: V,
}

/// Tied contact between slaves (particles) and one master surface (an FE block's outer faces).
///
/// Stable step ([`TiedContact::stable_dt`]): a slave on its spring (1) has omega =
/// sqrt(kappa) c / t; the rule t / (sqrt(kappa) c) = 1/omega is half the central-difference
/// limit 2/omega, as for [`crate::Contact`]. Coupled to face nodes of comparable mass the
/// highest frequency of the network is up to sqrt(2) higher (two equal masses on one spring),
/// within that margin for damping fractions up to about 0.3; nodes lighter than the slaves
/// they carry have their own rule, [`TiedContact::stable_dt_nodes`].
#[derive(Clone, Debug)]
pub struct TiedContact<V> {
    /// Numerics.
    pub params: TiedParams,
    c_ref: f64,
    ties: Vec<Tie>,
    pulls: Vec<Pull<V>>,
    // id -> current slave index, refreshed at each call; ids at or above its length are untied
    index: Vec<u32>,
    // the spring stiffness each node carries, sum over ties of w_a k_i, at the last apply
    node_k: Vec<f64>,
    // faces around each node (compressed rows), for the sliding walk to neighbour faces
    node_faces_start: Vec<u32>,
    node_faces: Vec<u32>,
    grid: FaceGrid<V>,
    // scratch of `tie`
    found: Vec<Option<Tie>>,
    tied: Vec<bool>,
}

impl<V: Vector> TiedContact<V> {
    /// A tied contact with reference sound speed `c_ref` [m/s] for the stiffness rule.
    pub fn new(params: TiedParams, c_ref: f64) -> Self {
        Self {
            params,
            c_ref,
            ties: Vec::new(),
            pulls: Vec::new(),
            index: Vec::new(),
            node_k: Vec::new(),
            node_faces_start: Vec::new(),
            node_faces: Vec::new(),
            grid: FaceGrid::new(),
            found: Vec::new(),
            tied: Vec::new(),
        }
    }

    /// Number of ties.
    pub fn n_tied(&self) -> usize {
        self.ties.len()
    }

    /// The ties, in the order their reactions are gathered.
    pub fn ties(&self) -> &[Tie] {
        &self.ties
    }

    /// Keep only the ties for which `keep` is true: for instance, drop the ties of particles
    /// that a periodic boundary has just wrapped to the other side (a tie would pull them
    /// back across the domain), then [`TiedContact::tie`] them again where they are now.
    pub fn retain(&mut self, keep: impl FnMut(&Tie) -> bool) {
        self.ties.retain(keep);
    }

    /// Drop the ties whose slave is now farther than `reach` [m] from its tie point (the
    /// point of the last step): a slave a periodic boundary wrapped to the other side of
    /// the domain, which its tie would pull back across it. The slave's springs hold it
    /// within a fraction of the tie thickness of that point, so a reach of a few tie
    /// distances drops only jumps. Returns how many were dropped; [`TiedContact::tie`]
    /// ties those slaves again where they are.
    pub fn release_jumped(
        &mut self,
        slaves: Slaves<'_, V>,
        ids: &[u32],
        surface: &MasterSurface<V>,
        reach: f64,
    ) -> usize {
        self.refresh_index(ids);
        let (index, before) = (&self.index, self.ties.len());
        self.ties.retain(|t| {
            let i = index[t.id as usize];
            if i == NONE {
                return true;
            }
            let xf = at_tie(&surface.nodes, surface.faces[t.face as usize], &t.w);
            (slaves.pos[i as usize] - xf).norm2() <= reach * reach
        });
        before - self.ties.len()
    }

    /// Largest stable step of the slaves on their springs [s]: t / (sqrt(kappa) c), infinite
    /// with no ties.
    pub fn stable_dt(&self) -> f64 {
        if self.ties.is_empty() {
            return f64::INFINITY;
        }
        self.params.thickness / (self.params.kappa.sqrt() * self.c_ref)
    }

    /// Largest stable step of the face nodes on the springs they carry [s], by the same rule
    /// 1/omega with omega^2 = K_a / M_a, K_a = sum over ties of w_a k_i at the last
    /// [`TiedContact::apply`] (or [`TiedContact::tie`]) and `node_mass[a]` the lumped mass of
    /// surface node a; infinite when no node carries a spring.
    pub fn stable_dt_nodes(&self, node_mass: &[f64]) -> f64 {
        self.node_k
            .iter()
            .zip(node_mass)
            .filter(|&(&k, _)| k > 0.0)
            .map(|(&k, &m)| (m / k).sqrt())
            .fold(f64::INFINITY, f64::min)
    }

    /// Tie every slave within `distance` [m] of a face of `surface` (distance to its closest
    /// point) that is not tied yet, to that closest point; returns how many were added.
    ///
    /// Call it once at the start; calling it again (say at a neighbour rebuild) ties the
    /// particles that have come within reach since, and keeps the existing ties. The faces'
    /// half thickness plays no part here. The surface's topology (nodes and faces) must stay
    /// that of this call for the contact's life; its nodes may move.
    pub fn tie(&mut self, slaves: Slaves<'_, V>, ids: &[u32], surface: &MasterSurface<V>, distance: f64) -> usize {
        assert_eq!(ids.len(), slaves.pos.len(), "one id per slave");
        assert!(self.params.thickness > 0.0, "the tie thickness must be set (> 0)");
        if surface.faces.is_empty() {
            return 0;
        }
        self.build_node_faces(surface);
        self.grid.build(surface, distance, |_| distance);
        let max_id = ids.iter().chain(self.ties.iter().map(|t| &t.id)).copied().max().unwrap_or(0);
        let mut tied = std::mem::take(&mut self.tied);
        tied.clear();
        tied.resize(max_id as usize + 1, false);
        for t in &self.ties {
            tied[t.id as usize] = true;
        }
        let mut found = std::mem::take(&mut self.found);
        found.clear();
        found.resize(slaves.pos.len(), None);
        let grid = &self.grid;
        found.par_iter_mut().with_min_len(PAR_MIN).enumerate().for_each(|(i, out)| {
            if tied[ids[i] as usize] {
                return;
            }
            let x = slaves.pos[i];
            let mut best_d = f64::INFINITY;
            for &k in grid.candidates(x) {
                let face = surface.face(k as usize);
                let (c, w) = face.closest(x);
                let d = (x - c).norm();
                // the nearest face within reach; the first of a draw
                if d <= distance && (out.is_none() || d < best_d) {
                    best_d = d;
                    *out = Some(Tie { id: ids[i], face: k, w, offset: (x - c).dot(face.normal()) });
                }
            }
        });
        let before = self.ties.len();
        self.ties.extend(found.iter().flatten());
        (self.found, self.tied) = (found, tied);
        self.node_k.clear();
        self.node_k.resize(surface.nodes.len(), 0.0);
        let (kappa, w_c) = (self.params.kappa, self.c_ref / self.params.thickness);
        self.refresh_index(ids);
        for t in &self.ties {
            let i = self.index[t.id as usize];
            if i != NONE {
                let k = kappa * slaves.mass[i as usize] * w_c * w_c;
                let nodes = surface.faces[t.face as usize];
                for v in 0..<V::Face as Face<V>>::NV {
                    self.node_k[nodes[v] as usize] += k * t.w[v];
                }
            }
        }
        self.ties.len() - before
    }

    /// Tie forces (eqs. 1-4): adds the force on each tied slave to `slave_force` and the
    /// reactions to `surface.node_force` (which it clears first). Slaves whose id is absent
    /// from `ids` are skipped this call. The reactions are gathered in tie order, so the
    /// result does not depend on the thread count.
    pub fn apply(&mut self, slaves: Slaves<'_, V>, ids: &[u32], surface: &mut MasterSurface<V>, slave_force: &mut [V]) {
        assert_eq!(ids.len(), slaves.pos.len(), "one id per slave");
        assert!(slave_force.len() >= slaves.pos.len(), "one force per slave");
        for f in surface.node_force.iter_mut() {
            *f = V::ZERO;
        }
        self.node_k.clear();
        self.node_k.resize(surface.nodes.len(), 0.0);
        if self.ties.is_empty() {
            return;
        }
        assert_eq!(self.node_faces_start.len(), surface.nodes.len() + 1, "the surface's topology changed since `tie`");
        self.refresh_index(ids);
        let (kappa, zeta, w_c) = (self.params.kappa, self.params.damping, self.c_ref / self.params.thickness);
        let free = self.params.tangential == Tangential::Free;
        self.pulls.resize(self.ties.len(), Pull { slot: NONE, force: V::ZERO });
        let (index, start, around) = (&self.index, &self.node_faces_start, &self.node_faces);
        let surf = &*surface;
        self.ties.par_iter_mut().zip(self.pulls.par_iter_mut()).with_min_len(PAR_MIN).for_each(|(tie, pull)| {
            let i = index[tie.id as usize];
            *pull = Pull { slot: i, force: V::ZERO };
            if i == NONE {
                return;
            }
            let i = i as usize;
            let (x, v, m) = (slaves.pos[i], slaves.vel[i], slaves.mass[i]);
            let k = kappa * m * w_c * w_c;
            let d = 2.0 * zeta * (k * m).sqrt();
            if free {
                slide(surf, start, around, tie, x);
            }
            let face = surf.face(tie.face as usize);
            let nodes = surf.faces[tie.face as usize];
            let (xf, vf) = (at_tie(&surf.nodes, nodes, &tie.w), at_tie(&surf.node_vel, nodes, &tie.w));
            let n = face.normal();
            pull.force = if free {
                let g = (x - xf).dot(n) - tie.offset;
                n * -(k * g + d * (v - vf).dot(n))
            } else {
                let e = x - xf - n * tie.offset;
                let v_target = vf + normal_rate(surf, nodes, n) * tie.offset;
                -(e * k + (v - v_target) * d)
            };
        });
        for (tie, pull) in self.ties.iter().zip(&self.pulls) {
            if pull.slot == NONE {
                continue;
            }
            slave_force[pull.slot as usize] += pull.force;
            let k = kappa * slaves.mass[pull.slot as usize] * w_c * w_c;
            let nodes = surface.faces[tie.face as usize];
            for a in 0..<V::Face as Face<V>>::NV {
                surface.node_force[nodes[a] as usize] -= pull.force * tie.w[a];
                self.node_k[nodes[a] as usize] += k * tie.w[a];
            }
        }
    }

    /// Map the tied ids to their current slave index ([`NONE`] when absent).
    fn refresh_index(&mut self, ids: &[u32]) {
        let len = self.ties.iter().map(|t| t.id as usize + 1).max().unwrap_or(0);
        self.index.clear();
        self.index.resize(len, NONE);
        for (i, &id) in ids.iter().enumerate() {
            if let Some(slot) = self.index.get_mut(id as usize) {
                *slot = i as u32;
            }
        }
    }

    /// The faces around each node, in face order (compressed rows).
    fn build_node_faces(&mut self, s: &MasterSurface<V>) {
        let nv = <V::Face as Face<V>>::NV;
        self.node_faces_start.clear();
        self.node_faces_start.resize(s.nodes.len() + 1, 0);
        for f in &s.faces {
            for &a in &f[..nv] {
                self.node_faces_start[a as usize + 1] += 1;
            }
        }
        for a in 0..s.nodes.len() {
            self.node_faces_start[a + 1] += self.node_faces_start[a];
        }
        self.node_faces.clear();
        self.node_faces.resize(self.node_faces_start[s.nodes.len()] as usize, 0);
        let mut fill = self.node_faces_start.clone();
        for (k, f) in s.faces.iter().enumerate() {
            for &a in &f[..nv] {
                self.node_faces[fill[a as usize] as usize] = k as u32;
                fill[a as usize] += 1;
            }
        }
    }
}

/// The value at a tie point of a nodal field (positions, velocities) of a face with
/// nodes `nodes`: sum over its nodes of w_a values_a.
fn at_tie<V: Vector>(values: &[V], nodes: [u32; 3], w: &[f64; 3]) -> V {
    (0..<V::Face as Face<V>>::NV).fold(V::ZERO, |acc, a| acc + values[nodes[a] as usize] * w[a])
}

/// Rate of the unit normal n of a face with nodes `nodes` moving at their velocities.
///
/// The unnormalised normal M = n |M| (n times the face's length in 2D, area in 3D) is linear
/// (2D) or quadratic (3D) in the nodes, so its rate along the nodal velocities is exactly the
/// central difference (M(h) - M(-h)) / 2h for any h; then dn/dt = (I - n n^T) dM/dt / |M|.
fn normal_rate<V: Vector>(s: &MasterSurface<V>, nodes: [u32; 3], n: V) -> V {
    let nv = <V::Face as Face<V>>::NV;
    let (x, v) = (nodes.map(|a| s.nodes[a as usize]), nodes.map(|a| s.node_vel[a as usize]));
    let v_max = v[..nv].iter().map(|u| u.norm()).fold(0.0, f64::max);
    let m = |h: f64| {
        let f = V::Face::from_nodes([0, 1, 2].map(|a| x[a] + v[a] * h));
        f.normal() * f.measure()
    };
    let here = V::Face::from_nodes(x).measure();
    if v_max == 0.0 || here == 0.0 {
        return V::ZERO;
    }
    // displace the nodes by about the face's size, for round-off
    let h = here.powf(1.0 / (V::DIM - 1) as f64) / v_max;
    let dm = (m(h) - m(-h)) / (2.0 * h);
    (dm - n * n.dot(dm)) / here
}

/// Free sliding: move the tie point to the slave's closest point on its face; when that
/// point is on the face's rim (a weight is 0), to the closest point on the nearest face
/// sharing a node with it (the current face wins a draw, so the walk stays put at a joint).
fn slide<V: Vector>(s: &MasterSurface<V>, start: &[u32], around: &[u32], tie: &mut Tie, x: V) {
    let nv = <V::Face as Face<V>>::NV;
    let (c, w) = s.face(tie.face as usize).closest(x);
    tie.w = w;
    if w[..nv].iter().all(|&wa| wa > 0.0) {
        return;
    }
    let mut best = (x - c).norm2();
    let nodes = s.faces[tie.face as usize];
    for &a in &nodes[..nv] {
        for &k in &around[start[a as usize] as usize..start[a as usize + 1] as usize] {
            let (c, w) = s.face(k as usize).closest(x);
            let d = (x - c).norm2();
            if d < best {
                best = d;
                (tie.face, tie.w) = (k, w);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ditch_math::DVec2;

    fn params() -> TiedParams {
        TiedParams { thickness: 0.01, ..TiedParams::default() }
    }

    /// A floor of two segments along x at z = 0, normals up.
    fn floor() -> MasterSurface<DVec2> {
        let nodes = vec![DVec2::new(-1.0, 0.0), DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.0)];
        MasterSurface::new(nodes, vec![[0, 1, 0], [1, 2, 0]])
    }

    /// Only slaves within the tie distance are tied, with their face, weights and offset;
    /// a second call adds newcomers and keeps the old ties.
    #[test]
    fn tie_selects_by_distance_and_is_additive() {
        let s = floor();
        let mut pos = vec![DVec2::new(-0.25, 0.005), DVec2::new(0.5, 0.03), DVec2::new(0.5, -0.004)];
        let (vel, mass, ids) = (vec![DVec2::ZERO; 3], vec![0.1; 3], vec![7, 3, 5]);
        let mut t = TiedContact::new(params(), 50.0);
        assert_eq!(t.tie(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids, &s, 0.01), 2);
        assert_eq!(t.ties()[0], Tie { id: 7, face: 0, w: [0.25, 0.75, 0.0], offset: 0.005 });
        assert_eq!((t.ties()[1].id, t.ties()[1].face), (5, 1));
        assert!((t.ties()[1].offset + 0.004).abs() < 1e-15, "behind the face: negative offset");
        pos[1].y = 0.008;
        pos[0].y = 0.5; // a tied slave that moved away stays tied
        assert_eq!(t.tie(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids, &s, 0.01), 1);
        assert_eq!(t.ties().iter().map(|t| t.id).collect::<Vec<_>>(), vec![7, 5, 3]);
    }

    /// With free sliding the tie point follows the slave along the surface, across the
    /// joint to the next face, and the slave at its offset feels no force.
    #[test]
    fn free_tie_point_slides_across_faces() {
        let mut s = floor();
        let (vel, mass, ids) = ([DVec2::ZERO], [0.1], [0]);
        let mut t = TiedContact::new(params(), 50.0);
        t.tie(Slaves { pos: &[DVec2::new(-0.5, 0.004)], vel: &vel, mass: &mass }, &ids, &s, 0.01);
        assert_eq!(t.ties()[0].face, 0);
        for x in [-0.1, 0.0, 0.3, 0.9] {
            let mut f = [DVec2::ZERO];
            t.apply(Slaves { pos: &[DVec2::new(x, 0.004)], vel: &vel, mass: &mass }, &ids, &mut s, &mut f);
            assert!(f[0].length() < 1e-9, "at x = {x}: {f:?}");
        }
        assert_eq!(t.ties()[0].face, 1);
        assert!((t.ties()[0].w[1] - 0.9).abs() < 1e-12, "{:?}", t.ties()[0]);
    }

    /// A dropped tie exerts no force and can be tied again where the slave is now.
    #[test]
    fn retain_drops_ties_and_tie_renews_them() {
        let mut s = floor();
        let (vel, mass, ids) = ([DVec2::ZERO; 2], [0.1; 2], [4, 9]);
        let mut t = TiedContact::new(params(), 50.0);
        let pos = [DVec2::new(-0.5, 0.004), DVec2::new(0.5, 0.004)];
        assert_eq!(t.tie(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids, &s, 0.01), 2);
        // slave 9 wraps to the left end
        let wrapped = [DVec2::new(-0.5, 0.004), DVec2::new(-0.9, 0.006)];
        t.retain(|tie| tie.id != 9);
        let mut f = [DVec2::ZERO; 2];
        t.apply(Slaves { pos: &wrapped, vel: &vel, mass: &mass }, &ids, &mut s, &mut f);
        assert_eq!(f, [DVec2::ZERO; 2]);
        assert_eq!(t.tie(Slaves { pos: &wrapped, vel: &vel, mass: &mass }, &ids, &s, 0.01), 1);
        let renewed = t.ties()[1];
        assert_eq!((renewed.id, renewed.face, renewed.offset), (9, 0, 0.006));
        assert!((renewed.w[0] - 0.9).abs() < 1e-12 && (renewed.w[1] - 0.1).abs() < 1e-12, "{renewed:?}");
    }

    /// A slave that jumped (a periodic wrap) loses its tie; one that moved a little keeps it.
    #[test]
    fn a_jumped_slave_is_released() {
        let s = floor();
        let (vel, mass, ids) = ([DVec2::ZERO; 2], [0.1; 2], [4, 9]);
        let mut t = TiedContact::new(params(), 50.0);
        let pos = [DVec2::new(-0.5, 0.004), DVec2::new(0.5, 0.004)];
        t.tie(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids, &s, 0.01);
        let moved = [DVec2::new(-0.49, 0.006), DVec2::new(-0.9, 0.004)];
        assert_eq!(t.release_jumped(Slaves { pos: &moved, vel: &vel, mass: &mass }, &ids, &s, 0.03), 1);
        assert_eq!(t.ties().iter().map(|t| t.id).collect::<Vec<_>>(), vec![4]);
    }

    /// The id map follows a re-sort: forces go to the same particles whatever their index.
    #[test]
    fn ties_follow_ids_through_a_resort() {
        let mut s = floor();
        let pos = [DVec2::new(-0.5, 0.004), DVec2::new(0.5, 0.006)];
        let (vel, mass, ids) = ([DVec2::ZERO; 2], [0.1, 0.2], [0, 1]);
        let mut t = TiedContact::new(params(), 50.0);
        t.tie(Slaves { pos: &pos, vel: &vel, mass: &mass }, &ids, &s, 0.01);
        let moved = [DVec2::new(-0.5, 0.007), DVec2::new(0.5, 0.002)];
        let mut f = [DVec2::ZERO; 2];
        t.apply(Slaves { pos: &moved, vel: &vel, mass: &mass }, &ids, &mut s, &mut f);
        let (rpos, rmass, rids) = ([moved[1], moved[0]], [0.2, 0.1], [1, 0]);
        let mut g = [DVec2::ZERO; 2];
        t.apply(Slaves { pos: &rpos, vel: &vel, mass: &rmass }, &rids, &mut s, &mut g);
        assert_eq!([g[1], g[0]], f);
        assert!(f[0].y < 0.0 && f[1].y > 0.0, "{f:?}");
    }
}
