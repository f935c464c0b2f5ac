//! Penalty node-to-face contact with a bucket search over the faces.

use ditch_math::{Face, Vector};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::grid::FaceGrid;
use crate::sides::{self, Sides};

/// Contact numerics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactParams {
    /// Contact thickness t [m]: the distance from a face at which contact starts.
    /// 0 means half the particle spacing (filled in by the scene).
    pub thickness: f64,
    /// Dimensionless penalty factor kappa of the stiffness rule (default 1).
    pub kappa: f64,
    /// Damping as a fraction of critical damping of the slave on its spring (default 0.1).
    pub damping: f64,
    /// Coulomb friction coefficient mu (default 0: free slip).
    pub friction: f64,
}

impl Default for ContactParams {
    fn default() -> Self {
        Self { thickness: 0.0, kappa: 1.0, damping: 0.1, friction: 0.0 }
    }
}

/// Friction is Coulomb's, `|f_t| = mu f_n` against the sliding velocity v_t, regularised
/// as `mu f_n v_t / sqrt(|v_t|^2 + v_eps^2)` so that it vanishes smoothly at rest; v_eps is
/// this fraction of the reference sound speed (a few cm/s in water at c0 = 100 m/s).
const FRICTION_REGULARISATION: f64 = 1e-4;

/// The penalty spring, dashpot and friction of [`ContactParams`] for one reference sound
/// speed (the stiffness rule of [`Contact`]).
#[derive(Clone, Copy, Debug)]
struct Spring {
    kappa: f64,
    zeta: f64,
    mu: f64,
    c_ref: f64,
    v_eps2: f64,
}

impl Spring {
    fn new(p: &ContactParams, c_ref: f64) -> Self {
        let v_eps2 = (FRICTION_REGULARISATION * c_ref).powi(2);
        Self { kappa: p.kappa, zeta: p.damping, mu: p.friction, c_ref, v_eps2 }
    }

    /// The force on a slave of mass `m` moving at `v_rel` against the face, at signed
    /// distance `s` from it along the unit push direction `n`, within the reach `tk`.
    fn force<V: Vector>(&self, m: f64, v_rel: V, n: V, s: f64, tk: f64) -> V {
        let w_c = self.c_ref / tk;
        let k_pen = self.kappa * m * w_c * w_c;
        let vn = v_rel.dot(n);
        let fn_ = (k_pen * (tk - s) - 2.0 * self.zeta * (k_pen * m).sqrt() * vn).max(0.0);
        let mut force = n * fn_;
        if self.mu > 0.0 {
            let vt = v_rel - n * vn;
            force -= vt * (self.mu * fn_ / (vt.norm2() + self.v_eps2).sqrt());
        }
        force
    }
}

/// Slave points: positions, velocities and masses (read-only).
#[derive(Clone, Copy)]
pub struct Slaves<'a, V> {
    /// Positions.
    pub pos: &'a [V],
    /// Velocities.
    pub vel: &'a [V],
    /// Masses.
    pub mass: &'a [f64],
}

/// A master surface: nodes with velocities, faces as node triples (a 2D
/// segment uses the first two), the half thickness of each face, and the
/// forces the contact puts on its nodes.
///
/// A face with half thickness 0 is the outer face of a solid: one-sided, slaves live on
/// the side its normal points to, and a slave just behind it is pushed back out. A face
/// with half thickness > 0 is the mid-surface of a shell or beam: two-sided, the contact
/// thickness grows by the half thickness, and each slave is pushed back to the side it came
/// from, which the surface remembers by particle id from one [`Contact::apply`] to the next;
/// at a free edge the push is away from the edge ([the crate docs] say how, and where it
/// stops working).
///
/// [the crate docs]: crate#two-sided-faces-no-water-through-a-thin-shell
///
/// The two-sided topology (free edges, sheets) is found once, by
/// [`MasterSurface::with_half_thickness`] or the first [`Contact::apply`], and again only
/// if the faces or the number of nodes change (the nodes move freely); a new topology
/// forgets the side memory.
#[derive(Clone, Debug)]
pub struct MasterSurface<V> {
    /// Node positions.
    pub nodes: Vec<V>,
    /// Node velocities.
    pub node_vel: Vec<V>,
    /// Faces as node indices; the normal of a one-sided face points to the side slaves live on.
    pub faces: Vec<[u32; 3]>,
    /// Half thickness of each face (empty: all 0), added to the contact thickness.
    pub half_thickness: Vec<f64>,
    /// Contact forces on the nodes, accumulated by [`Contact::apply`].
    pub node_force: Vec<V>,
    /// Topology and side memory of the two-sided faces.
    pub(crate) sides: Sides,
}

impl<V: Vector> MasterSurface<V> {
    /// A surface at rest from nodes and one-sided faces.
    pub fn new(nodes: Vec<V>, faces: Vec<[u32; 3]>) -> Self {
        let n = nodes.len();
        let node_force = vec![V::ZERO; n];
        Self {
            nodes,
            node_vel: vec![V::ZERO; n],
            faces,
            half_thickness: Vec::new(),
            node_force,
            sides: Sides::default(),
        }
    }

    /// The same surface with a half thickness per face (shell and beam mid-surfaces); with
    /// a face of half thickness > 0, its two-sided topology is found here.
    pub fn with_half_thickness(mut self, half_thickness: Vec<f64>) -> Self {
        assert_eq!(half_thickness.len(), self.faces.len(), "one half thickness per face");
        self.half_thickness = half_thickness;
        self.prepare_sides();
        self
    }

    /// True when a face is two-sided (half thickness > 0); then make sure the topology is
    /// that of the faces.
    fn prepare_sides(&mut self) -> bool {
        let two_sided = self.half_thickness.iter().any(|&h| h > 0.0);
        if two_sided {
            self.sides.prepare(&self.faces, self.nodes.len(), <V::Face as Face<V>>::NV);
        }
        two_sided
    }

    /// Forget which side of the two-sided faces every slave came from, as if none had been
    /// within reach at the last [`Contact::apply`]: for slaves moved by other means than
    /// their velocity (a periodic wrap), which would otherwise be pushed back to the side
    /// they were on before the jump if they land within reach of the same face. Allocates
    /// nothing.
    pub fn forget_sides(&mut self) {
        self.sides.forget();
    }

    /// Half thickness of face `k`.
    pub fn face_half_thickness(&self, k: usize) -> f64 {
        self.half_thickness.get(k).copied().unwrap_or(0.0)
    }

    /// Face `k` as geometry.
    pub fn face(&self, k: usize) -> V::Face {
        let f = self.faces[k];
        V::Face::from_nodes([self.nodes[f[0] as usize], self.nodes[f[1] as usize], self.nodes[f[2] as usize]])
    }

    /// The nearest of faces `ks` to `x` by the gap to the face's surface (distance to the
    /// face minus its half thickness), the first of a draw.
    fn nearest(&self, x: V, ks: impl Iterator<Item = u32>) -> Option<Nearest<V>> {
        let (mut best, mut best_gap) = (None, f64::INFINITY);
        for k in ks {
            let face = self.face(k as usize);
            let (c, w) = face.closest(x);
            let ht = self.face_half_thickness(k as usize);
            let d = (x - c).norm2().sqrt();
            if d - ht < best_gap {
                best_gap = d - ht;
                best = Some(Nearest { k, face, w, c, d, ht });
            }
        }
        best
    }

    /// Velocity of the point of face `k` at weights `w`.
    fn point_velocity(&self, k: usize, w: &[f64; 3]) -> V {
        let nodes = self.faces[k];
        (0..<V::Face as Face<V>>::NV).fold(V::ZERO, |vf, v| vf + self.node_vel[nodes[v] as usize] * w[v])
    }

    /// Sum of the contact forces on the nodes (the force on the body).
    pub fn total_force(&self) -> V {
        self.node_force.iter().fold(V::ZERO, |a, &f| a + f)
    }
}

/// A slave's nearest face: its index, the face, the closest point's weights, the closest
/// point, the distance to it and the face's half thickness.
struct Nearest<V: Vector> {
    k: u32,
    face: V::Face,
    w: [f64; 3],
    c: V,
    d: f64,
    ht: f64,
}

/// One slave's contact: which face, the side it belongs to (two-sided faces; 0 on a
/// one-sided face) and whether it is behind it, the closest point's weights, the force on
/// the slave.
#[derive(Clone, Copy, Debug)]
struct Hit<V> {
    face: u32,
    side: i8,
    behind: bool,
    w: [f64; 3],
    force: V,
}

/// One slave's result: its contact, if within reach of a face, and whether it was found
/// on the wrong side of its remembered face for the first time (a crossing).
#[derive(Clone, Copy, Debug)]
struct Slot<V> {
    hit: Option<Hit<V>>,
    crossed: bool,
}

/// The contact between one set of slaves and master surfaces, with its bucket grid.
///
/// Stiffness rule: each slave rides on a spring k_i = kappa m_i (c / t)^2, with c
/// the fluid's reference sound speed and t the contact thickness: the spring's
/// period 2 pi t / (sqrt(kappa) c) is that of a sound wave crossing the contact
/// layer, so the contact is as stiff as the water it holds and a penetration under
/// the acoustic pressure rho c V stays a small fraction of t. Its stable step,
/// t / (sqrt(kappa) c), enters the scene's time step ([`Contact::stable_dt`]).
///
/// One contact may serve several surfaces in turn (its grid and hits are scratch); the
/// side memory of two-sided faces lives in each [`MasterSurface`], and the crossing
/// counts ([`Contact::crossings`], [`Contact::total_crossings`]) are the contact's.
pub struct Contact<V> {
    /// Numerics.
    pub params: ContactParams,
    c_ref: f64,
    hits: Vec<Slot<V>>,
    grid: FaceGrid<V>,
    crossings: usize,
    total_crossings: u64,
}

impl<V: Vector> Contact<V> {
    /// A contact with reference sound speed `c_ref` [m/s] for the stiffness rule.
    pub fn new(params: ContactParams, c_ref: f64) -> Self {
        Self { params, c_ref, hits: Vec::new(), grid: FaceGrid::new(), crossings: 0, total_crossings: 0 }
    }

    /// Largest stable step of the penalty springs [s] (half the undamped limit 2/omega).
    pub fn stable_dt(&self) -> f64 {
        self.params.thickness / (self.params.kappa.sqrt() * self.c_ref)
    }

    /// Contact forces between `slaves` and `surface`: adds the force on each slave
    /// to `slave_force` and the reactions to `surface.node_force` (which it clears first).
    /// Each slave meets at most one face, its nearest (so a particle over the joint of
    /// two faces of a flat wall is not pushed twice); nodal reactions are gathered in
    /// slave order, so the result does not depend on the thread count.
    ///
    /// `ids` are the slaves' stable ids (e.g. `Particles::id`, which a re-sort of the
    /// particles does not change), one per slave and unique within the call: two-sided
    /// faces remember by id which side each slave came from, and push it back there
    /// (see [`MasterSurface`]). Ids are small integers (the memory is a table indexed by
    /// id); one-sided surfaces do not read them.
    pub fn apply(&mut self, slaves: Slaves<'_, V>, ids: &[u32], surface: &mut MasterSurface<V>, slave_force: &mut [V]) {
        assert_eq!(ids.len(), slaves.pos.len(), "one id per slave");
        let t = self.params.thickness;
        for f in surface.node_force.iter_mut() {
            *f = V::ZERO;
        }
        self.crossings = 0;
        if surface.faces.is_empty() {
            // no slave in contact (not the hits of the last surface)
            self.hits.clear();
            return;
        }
        let two_sided = surface.prepare_sides();
        self.grid.build(surface, t, |k| t + surface.face_half_thickness(k));
        let spring = Spring::new(&self.params, self.c_ref);
        let mut hits = std::mem::take(&mut self.hits);
        hits.resize(slaves.pos.len(), Slot { hit: None, crossed: false });
        let this = &*self;
        let surf = &*surface;
        hits.par_iter_mut().enumerate().for_each(|(i, slot)| {
            *slot = Slot { hit: None, crossed: false };
            let x = slaves.pos[i];
            let best = surf.nearest(x, this.grid.candidates(x).iter().copied());
            let memo = if two_sided { surf.sides.recall(ids[i]) } else { None };
            let Some(Nearest { k, face, w, c, d, ht }) = best else {
                // out of the grid, so out of reach of every face
                slot.crossed = memo.is_some_and(|m| sides::leaked(surf, m, x));
                return;
            };
            let tk = t + ht;
            let mut n = face.normal();
            // Signed distance: the true distance to the closest point (which may be an edge
            // or vertex), on the side the normal says. Behind a one-sided face by more than t
            // a slave has tunnelled or belongs to the other side; a two-sided face pushes
            // each slave back to the side it came from (`sides::resolve`).
            let (s, side, behind) = if ht > 0.0 && d < tk {
                let r = sides::resolve(surf, (k, n), x, (c, &w), d, memo);
                (n, slot.crossed) = (r.dir, r.crossed);
                (r.s, r.side, r.behind)
            } else if ht > 0.0 {
                (d, 0, false)
            } else {
                (d.copysign((x - c).dot(n)), 0, false)
            };
            if s >= tk || s <= -tk {
                // out of reach of every face: forgotten at the next call
                slot.crossed = memo.is_some_and(|m| sides::leaked(surf, m, x));
                return;
            }
            let v_rel = slaves.vel[i] - surf.point_velocity(k as usize, &w);
            let force = spring.force(slaves.mass[i], v_rel, n, s, tk);
            slot.hit = Some(Hit { face: k, side, behind, w, force });
        });
        let mut crossings = 0;
        for (i, slot) in hits.iter().enumerate() {
            crossings += usize::from(slot.crossed);
            if let Some(h) = &slot.hit {
                slave_force[i] += h.force;
                let nodes = surface.faces[h.face as usize];
                for v in 0..<V::Face as Face<V>>::NV {
                    surface.node_force[nodes[v] as usize] -= h.force * h.w[v];
                }
                if h.side != 0 {
                    surface.sides.remember(ids[i], h.face, h.side, h.behind);
                }
            }
        }
        if two_sided {
            surface.sides.end_call();
        }
        self.crossings = crossings;
        self.total_crossings += crossings as u64;
        self.hits = hits;
    }

    /// Number of slaves in contact at the last [`Contact::apply`].
    pub fn n_active(&self) -> usize {
        self.hits.iter().filter(|h| h.hit.is_some()).count()
    }

    /// Crossings found at the last [`Contact::apply`]: slaves found, for the first time
    /// since they came within reach, behind the two-sided face they remember (they were
    /// pushed back), or out of reach behind it (they got through and are forgotten). A
    /// slave that stays behind for several calls is counted once.
    pub fn crossings(&self) -> usize {
        self.crossings
    }

    /// Sum of [`Contact::crossings`] over every [`Contact::apply`] of this contact (all
    /// the surfaces it served). Zero in a run where the water never crossed a shell.
    pub fn total_crossings(&self) -> u64 {
        self.total_crossings
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ditch_math::{DVec2, DVec3};
    use proptest::prelude::*;

    /// The memoryless rule as it was before the side memory and free edges (issue 13),
    /// with a brute-force search (the same nearest face as the grid's: faces in index order,
    /// the first of a draw): forces on the slaves and on the nodes. The spring is the
    /// contact's ([`Spring`]): what is compared is where and which way a slave is pushed.
    fn old_rule<V: Vector>(
        p: ContactParams,
        c_ref: f64,
        sl: Slaves<'_, V>,
        surf: &MasterSurface<V>,
    ) -> (Vec<V>, Vec<V>) {
        let t = p.thickness;
        let spring = Spring::new(&p, c_ref);
        let mut f = vec![V::ZERO; sl.pos.len()];
        let mut nf = vec![V::ZERO; surf.nodes.len()];
        for i in 0..sl.pos.len() {
            let x = sl.pos[i];
            let Some(Nearest { k, face, w, c, d, ht }) = surf.nearest(x, 0..surf.faces.len() as u32) else { continue };
            let tk = t + ht;
            let mut n = face.normal();
            let side = (x - c).dot(n);
            let s = if ht > 0.0 {
                if side < 0.0 {
                    n = -n;
                }
                d
            } else {
                d.copysign(side)
            };
            if s >= tk || s <= -tk {
                continue;
            }
            let force = spring.force(sl.mass[i], sl.vel[i] - surf.point_velocity(k as usize, &w), n, s, tk);
            f[i] += force;
            let nodes = surf.faces[k as usize];
            for v in 0..<V::Face as Face<V>>::NV {
                nf[nodes[v] as usize] -= force * w[v];
            }
        }
        (f, nf)
    }

    /// A closed regular 12-gon of radius 0.3 (no free end), counter-clockwise.
    fn ring(ht: f64) -> MasterSurface<DVec2> {
        let m = 12u32;
        let nodes =
            (0..m).map(|k| DVec2::from_angle(f64::from(k) * std::f64::consts::TAU / f64::from(m)) * 0.3).collect();
        let faces = (0..m).map(|k| [k, (k + 1) % m, k]).collect();
        MasterSurface::new(nodes, faces).with_half_thickness(vec![ht; m as usize])
    }

    /// A closed octahedron of radius 0.3 (no free edge), normals outward.
    fn octahedron(ht: f64) -> MasterSurface<DVec3> {
        let nodes = [DVec3::X, DVec3::Y, -DVec3::X, -DVec3::Y, DVec3::Z, -DVec3::Z].map(|v| v * 0.3).to_vec();
        let mut faces = Vec::new();
        for k in 0..4 {
            faces.push([k, (k + 1) % 4, 4]);
            faces.push([(k + 1) % 4, k, 5]);
        }
        MasterSurface::new(nodes, faces).with_half_thickness(vec![ht; 8])
    }

    /// Points placed by (face, barycentric pair, signed offset along the face normal), then
    /// moved by `mv` scaled to at most 0.4 of their distance to the surface (so none can
    /// cross it); velocities and node velocities from `mv` too.
    fn place<V: Vector>(s: &MasterSurface<V>, pts: &[(usize, f64, f64, f64)], mv: &[[f64; 3]]) -> [Vec<V>; 3] {
        let dist = |x: V| (0..s.faces.len()).map(|k| (x - s.face(k).closest(x).0).norm()).fold(f64::INFINITY, f64::min);
        let vec = |a: [f64; 3]| V::from_slice(&a[..V::DIM]);
        let (mut a, mut b, mut v) = (Vec::new(), Vec::new(), Vec::new());
        for (i, &(k, u, w, off)) in pts.iter().enumerate() {
            let f = s.face(k % s.faces.len());
            let (u, w) = if u + w > 1.0 { (1.0 - u, 1.0 - w) } else { (u, w) };
            let mut x = f.vertex(0) * (1.0 - u - w) + f.vertex(1) * u + f.normal() * off;
            if V::DIM == 3 {
                x += f.vertex(2) * w;
            } else {
                x += f.vertex(1) * w - f.vertex(0) * w;
            }
            let m = vec(mv[i % mv.len()]);
            a.push(x);
            b.push(x + m * (0.4 * dist(x) / m.norm().max(1e-300)));
            v.push(m * 30.0);
        }
        [a, b, v]
    }

    fn compare<V: Vector>(
        mut s: MasterSurface<V>,
        pts: &[(usize, f64, f64, f64)],
        mv: &[[f64; 3]],
        friction: f64,
    ) -> Result<(), TestCaseError> {
        let p = ContactParams { thickness: 0.01, friction, ..ContactParams::default() };
        let [a, b, vel] = place(&s, pts, mv);
        for (k, v) in s.node_vel.iter_mut().enumerate() {
            *v = V::from_slice(&[0.5, -1.0, 2.0][..V::DIM]) * (k as f64 - 2.5);
        }
        let mass = vec![0.1; a.len()];
        let ids: Vec<u32> = (0..a.len() as u32).rev().collect();
        let mut c = Contact::new(p, 50.0);
        for pos in [&a, &b, &b] {
            let sl = Slaves { pos, vel: &vel, mass: &mass };
            let mut f = vec![V::ZERO; a.len()];
            c.apply(sl, &ids, &mut s, &mut f);
            let (f_old, nf_old) = old_rule(p, 50.0, sl, &s);
            prop_assert!(f == f_old, "slave forces differ");
            prop_assert!(s.node_force == nf_old, "node forces differ");
            prop_assert_eq!(c.crossings(), 0);
        }
        Ok(())
    }

    fn points() -> impl Strategy<Value = Vec<(usize, f64, f64, f64)>> {
        let off = prop_oneof![-0.016..-0.0005f64, 0.0005..0.016f64];
        prop::collection::vec((0..12usize, 0.0..1.0f64, 0.0..1.0f64, off), 1..120)
    }

    proptest! {
        /// Where nothing crosses and no face has a free edge, the forces on the slaves and
        /// the nodes are those of the old memoryless rule bit for bit, over three calls
        /// (memory from the first two in play), two-sided and one-sided, 2D and 3D.
        #[test]
        fn no_crossing_no_free_edge_is_the_old_rule(
            pts in points(),
            mv in prop::collection::vec([-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64], 1..50),
            friction in prop_oneof![Just(0.0), Just(0.3)],
        ) {
            for ht in [0.0, 0.003] {
                compare(ring(ht), &pts, &mv, friction)?;
                compare(octahedron(ht), &pts, &mv, friction)?;
            }
        }
    }
}
