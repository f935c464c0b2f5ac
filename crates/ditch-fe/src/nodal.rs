//! The nodes of a structure, 2D or 3D, and what [`crate::Model`] and [`crate::Frame2d`]
//! do with them alike: positions, velocities and lumped masses, external and internal
//! forces, fixed and prescribed DOFs, rigid bodies, gravity and the clock.
//!
//! [`Nodal`] holds them for either [`Space`]; [`nodal_methods`] writes the public methods
//! on them once for both structures, each of which keeps its `Nodal` in a field `nodal`.

use crate::error::FeError;
use crate::integrator::{self, Clock, Dof, Loads, Nodes, RigidBody, Space, StepCoef, Sums};
use crate::motion::{Motions, VelocityHistory};

/// Node state of a structure in space `S`.
#[derive(Clone, Debug)]
pub(crate) struct Nodal<S: Space> {
    /// Initial positions.
    pub x0: Vec<S::V>,
    /// Positions x(n+1) of the last step.
    pub x: Vec<S::V>,
    /// Positions x(n) of the last step.
    pub x_prev: Vec<S::V>,
    /// Velocities (half step).
    pub v: Vec<S::V>,
    /// Angular velocities (half step).
    pub w: Vec<S::W>,
    /// External forces (contact, loads).
    pub f_ext: Vec<S::V>,
    /// External moments.
    pub m_ext: Vec<S::W>,
    /// Internal forces of the last element pass.
    pub f_int: Vec<S::V>,
    /// Internal moments of the last element pass.
    pub m_int: Vec<S::W>,
    /// Lumped masses (of a rigid body's nodes: their shares of the body's mass).
    pub mass: Vec<f64>,
    /// Lumped (scaled) rotary inertias.
    pub inertia: Vec<f64>,
    /// Fixed DOFs: translation bits, then rotation bits.
    pub fixed: Vec<u8>,
    /// What the velocity update holds: the fixed DOFs, every DOF of a frozen node.
    pub held: Vec<u8>,
    /// Prescribed DOFs, same bits.
    pub pres: Vec<u8>,
    /// Prescribed velocities, same order.
    pub vpres: Vec<[f64; 6]>,
    /// Prescribed DOFs whose velocity follows a history (rewritten into `vpres` each step).
    pub motions: Motions,
    /// Rigid bodies.
    pub rigid: Vec<RigidBody<S>>,
    /// Rigid body of each node ([`integrator::NONE`]: none).
    pub rigid_of: Vec<u32>,
    /// Acceleration of gravity.
    pub gravity: S::V,
    /// Time state and energies.
    pub clock: Clock,
}

impl<S: Space> Nodal<S> {
    /// DOFs of a node: translations, then rotations.
    const DOFS: usize = S::V::N + S::W::N;

    /// Nodes at rest at `x`, unloaded, with the given masses, fixed DOFs and rigid bodies.
    pub fn new(
        x: Vec<S::V>,
        (mass, inertia, fixed): (Vec<f64>, Vec<f64>, Vec<u8>),
        rigid: Vec<RigidBody<S>>,
        rigid_of: Vec<u32>,
    ) -> Self {
        let nn = x.len();
        let (zv, zw) = (vec![S::V::ZERO; nn], vec![S::W::ZERO; nn]);
        Self {
            x0: x.clone(),
            x_prev: x.clone(),
            x,
            v: zv.clone(),
            w: zw.clone(),
            f_ext: zv.clone(),
            m_ext: zw.clone(),
            f_int: zv,
            m_int: zw,
            mass,
            inertia,
            held: fixed.clone(),
            fixed,
            pres: vec![0; nn],
            vpres: vec![[0.0; 6]; nn],
            motions: Motions::default(),
            rigid,
            rigid_of,
            gravity: S::V::ZERO,
            clock: Clock::default(),
        }
    }

    /// Fix the DOFs of `mask` at a node.
    pub fn fix(&mut self, node: usize, mask: u8) {
        self.fixed[node] |= mask;
        self.held[node] |= mask;
        self.constrain_now(node);
    }

    /// Freeze a node (every DOF held at rest from the next velocity update) or thaw it
    /// (back to its own fixed DOFs). Nodes of rigid bodies move with their body.
    pub fn freeze(&mut self, node: usize, frozen: bool) {
        self.held[node] = if frozen { (1 << Self::DOFS) - 1 } else { self.fixed[node] };
        self.constrain_now(node);
    }

    /// Prescribe the velocity of DOF d of a node.
    pub fn prescribe_velocity(&mut self, node: usize, d: usize, value: f64) -> Result<(), FeError> {
        if node >= self.x.len() || d >= Self::DOFS {
            return Err(FeError::BadNode { node, why: format!("cannot prescribe DOF {d}") });
        }
        self.pres[node] |= 1 << d;
        self.vpres[node][d] = value;
        self.constrain_now(node);
        Ok(())
    }

    /// Prescribe the velocity of DOF d of a node along a history (read at each step's
    /// mid-step time; before the first step, its value at the current time).
    pub fn prescribe_history(&mut self, node: usize, d: usize, h: &VelocityHistory) -> Result<(), FeError> {
        self.prescribe_velocity(node, d, h.at(self.clock.time))?;
        self.motions.add(node, d, h);
        Ok(())
    }

    /// Remove all prescribed velocities of a node.
    pub fn release_prescribed(&mut self, node: usize) {
        self.pres[node] = 0;
        self.motions.release(node);
    }

    /// Before the first step, make the stored velocity obey the constraints; later the
    /// new values take effect in the next velocity update (the stored v(n-1/2) is
    /// still needed by the stress update).
    fn constrain_now(&mut self, n: usize) {
        if self.clock.started {
            return;
        }
        let nv = S::V::N;
        let (fixed, pres, vpres) = (self.held[n], self.pres[n], &self.vpres[n]);
        let low = (1u8 << nv) - 1;
        integrator::constrain(&mut self.v[n], fixed & low, pres & low, &vpres[..nv]);
        integrator::constrain(&mut self.w[n], fixed >> nv, pres >> nv, &vpres[nv..]);
    }

    /// Set the (initial) velocity of a node.
    pub fn set_velocity(&mut self, node: usize, v: S::V) {
        self.v[node] = v;
        self.constrain_now(node);
    }

    /// Set the (initial) angular velocity of a node.
    pub fn set_angular_velocity(&mut self, node: usize, w: S::W) {
        self.w[node] = w;
        self.constrain_now(node);
    }

    /// Initial velocity and angular velocity of rigid body b and its nodes.
    pub fn set_rigid_velocity(&mut self, b: usize, v: S::V, w: S::W) {
        let r = &mut self.rigid[b];
        r.v = v;
        r.w = w;
        for &n in &r.nodes {
            let n = n as usize;
            self.v[n] = v + S::spin(w, self.x[n] - r.centre);
            self.w[n] = w;
        }
    }

    /// Prescribe the velocity of DOF d of rigid body b.
    pub fn prescribe_rigid_velocity(&mut self, b: usize, d: usize, value: f64) {
        assert!(d < Self::DOFS, "rigid body {b}: no DOF {d} ({} DOFs)", Self::DOFS);
        self.rigid[b].pres |= 1 << d;
        self.rigid[b].vpres[d] = value;
    }

    /// The kinetic energy of the velocities as they stand (before the first step: the
    /// initial velocities, constraints applied).
    fn kinetic_now(&self) -> f64 {
        integrator::kinetic(&self.mass, &self.inertia, &self.v, &self.w, &self.rigid_of, &self.rigid)
    }

    /// The energies; before the first step the initial kinetic energy is that of the
    /// velocities set so far (counted once, when the first step starts).
    pub fn energies(&self) -> crate::model::Energies {
        let mut e = self.clock.energy;
        if !self.clock.started {
            e.initial_kinetic = self.kinetic_now();
        }
        e
    }

    /// At the first step: fix the initial kinetic energy and start the clock.
    pub fn start(&mut self) {
        if !self.clock.started {
            self.clock.energy.initial_kinetic = self.kinetic_now();
            self.clock.started = true;
        }
    }

    /// Zero the external forces and moments.
    pub fn clear_forces(&mut self) {
        self.f_ext.fill(S::V::ZERO);
        self.m_ext.fill(S::W::ZERO);
    }

    /// Zero the internal forces and moments (before an element pass).
    pub fn clear_internal(&mut self) {
        self.f_int.fill(S::V::ZERO);
        self.m_int.fill(S::W::ZERO);
    }

    /// Add the internal forces `f` and moments `m` of an element on `nodes`.
    #[inline]
    pub fn add_internal(&mut self, nodes: &[u32], f: &[S::V], m: &[S::W]) {
        for (&n, &f) in nodes.iter().zip(f) {
            self.f_int[n as usize] += f;
        }
        for (&n, &m) in nodes.iter().zip(m) {
            self.m_int[n as usize] += m;
        }
    }

    /// Back to the positions before the last step (after a failed element pass).
    pub fn restore_positions(&mut self) {
        self.x.clone_from(&self.x_prev);
    }

    /// Velocity and position updates of the rigid bodies and the other nodes, with
    /// `ext(f_ext, i)` the external force on node i; returns the energy sums.
    pub fn advance(&mut self, c: &StepCoef, ext: impl Fn(&[S::V], usize) -> S::V) -> Sums {
        self.motions.apply(self.clock.time + 0.5 * c.dt, &mut self.vpres);
        let mut sums = Sums::default();
        let mut nd = Nodes::<S> { x: &mut self.x, x_prev: &mut self.x_prev, v: &mut self.v, w: &mut self.w };
        let f_ext = &self.f_ext;
        let ld = Loads::<S, _> {
            ext: |i: usize| ext(f_ext, i),
            m_ext: &self.m_ext,
            f_int: &self.f_int,
            m_int: &self.m_int,
            gravity: self.gravity,
        };
        integrator::advance_bodies(c, &mut self.rigid, &mut nd, &ld, &mut sums);
        let cons = (&self.held[..], &self.pres[..], &self.vpres[..]);
        integrator::advance_nodes(c, &mut nd, &ld, &self.mass, &self.inertia, cons, &self.rigid_of, &mut sums);
        sums
    }
}

/// The public methods of a structure's nodes, written once for [`crate::Model`] and
/// [`crate::Frame2d`] (`$V` positions and forces, `$W` rotations and moments; the type
/// keeps its [`Nodal`] in a field `nodal` and implements `Explicit`).
macro_rules! nodal_methods {
    ($V:ty, $W:ty) => {
        /// Number of nodes.
        pub fn n_nodes(&self) -> usize {
            self.nodal.x.len()
        }
        /// Current positions, x(n+1) of the last step.
        pub fn positions(&self) -> &[$V] {
            &self.nodal.x
        }
        /// Initial positions.
        pub fn initial_positions(&self) -> &[$V] {
            &self.nodal.x0
        }
        /// Translational velocities (half-step values of the last step).
        pub fn velocities(&self) -> &[$V] {
            &self.nodal.v
        }
        /// Angular velocities (rad/s; in 2D from +x towards +z).
        pub fn angular_velocities(&self) -> &[$W] {
            &self.nodal.w
        }
        /// Position of node i.
        pub fn position(&self, i: usize) -> $V {
            self.nodal.x[i]
        }
        /// Displacement of node i from its initial position.
        pub fn displacement(&self, i: usize) -> $V {
            self.nodal.x[i] - self.nodal.x0[i]
        }
        /// Velocity of node i (half step).
        pub fn velocity(&self, i: usize) -> $V {
            self.nodal.v[i]
        }
        /// Angular velocity of node i (half step).
        pub fn angular_velocity(&self, i: usize) -> $W {
            self.nodal.w[i]
        }
        /// Lumped mass of node i (kg; per unit width in a plate-strip scene).
        pub fn mass(&self, i: usize) -> f64 {
            self.nodal.mass[i]
        }
        /// Lumped masses.
        pub fn masses(&self) -> &[f64] {
            &self.nodal.mass
        }
        /// Lumped (scaled) rotary inertia of node i (kg m^2).
        pub fn rotary_inertia(&self, i: usize) -> f64 {
            self.nodal.inertia[i]
        }
        /// Total mass.
        pub fn total_mass(&self) -> f64 {
            self.nodal.mass.iter().sum()
        }
        /// Simulated time.
        pub fn time(&self) -> f64 {
            self.nodal.clock.time
        }
        /// The last step taken [s] (0 before the first): the next step `dt` kicks the
        /// velocities over [`ditch_math::kick`]`(last_step, dt)`.
        pub fn last_step(&self) -> f64 {
            self.nodal.clock.dt_prev
        }
        /// Steps taken.
        pub fn steps(&self) -> u64 {
            self.nodal.clock.steps
        }
        /// Energies.
        pub fn energies(&self) -> $crate::model::Energies {
            self.nodal.energies()
        }
        /// Zero the external nodal forces and moments (call before adding the step's loads).
        pub fn clear_forces(&mut self) {
            self.nodal.clear_forces()
        }
        /// Add an external force to a node (kept until [`Self::clear_forces`]).
        #[inline]
        pub fn add_force(&mut self, node: usize, f: $V) {
            self.nodal.f_ext[node] += f;
        }
        /// Add an external moment to a node.
        #[inline]
        pub fn add_moment(&mut self, node: usize, m: $W) {
            self.nodal.m_ext[node] += m;
        }
        /// Internal nodal forces of the last element pass.
        pub fn internal_forces(&self) -> &[$V] {
            &self.nodal.f_int
        }
        /// Fix DOFs of a node: a mask of [`crate::dof`] bits in 3D, of [`crate::dof2`] bits in 2D.
        pub fn fix(&mut self, node: usize, mask: u8) {
            self.nodal.fix(node, mask)
        }
        /// Prescribe the velocity of DOF d of a node: translations, then rotations (3D:
        /// 0-2 x, y, z, 3-5 rotations about them; 2D: 0 x, 1 z, 2 rotation).
        pub fn prescribe_velocity(&mut self, node: usize, d: usize, value: f64) -> Result<(), $crate::FeError> {
            self.nodal.prescribe_velocity(node, d, value)
        }
        /// Prescribe the velocity of DOF d of a node (numbered as in
        /// [`Self::prescribe_velocity`]) along a history: each step sets v(n+1/2) to its
        /// value at t(n) + dt/2 ([`crate::motion`]).
        pub fn prescribe_history(
            &mut self,
            node: usize,
            d: usize,
            h: &$crate::VelocityHistory,
        ) -> Result<(), $crate::FeError> {
            self.nodal.prescribe_history(node, d, h)
        }
        /// Freeze node i (every DOF held at rest from the next step, its own fixed DOFs
        /// kept for when it thaws) or thaw it: the far field outside a translating window.
        pub fn freeze(&mut self, node: usize, frozen: bool) {
            self.nodal.freeze(node, frozen)
        }
        /// Remove all prescribed velocities of a node (constant or along a history).
        pub fn release_prescribed(&mut self, node: usize) {
            self.nodal.release_prescribed(node)
        }
        /// Set the (initial) velocity of a node.
        pub fn set_velocity(&mut self, node: usize, v: $V) {
            self.nodal.set_velocity(node, v)
        }
        /// Set the (initial) angular velocity of a node.
        pub fn set_angular_velocity(&mut self, node: usize, w: $W) {
            self.nodal.set_angular_velocity(node, w)
        }
        /// Uniform acceleration of gravity (m/s^2), e.g. -9.81 along z (the last
        /// component): a body force m g on every node and rigid body, counted in the
        /// external work.
        pub fn set_gravity(&mut self, g: $V) {
            self.nodal.gravity = g;
        }
        /// Mass-proportional damping coefficient alpha (1/s): force -alpha m v (dynamic relaxation).
        pub fn set_damping(&mut self, alpha: f64) {
            self.nodal.clock.damping = alpha;
        }
        /// A stable step below `floor` makes [`Self::step`] fail with
        /// [`crate::FeError::TimeStepBelowFloor`].
        pub fn set_dt_floor(&mut self, floor: f64) {
            self.nodal.clock.dt_floor = floor;
        }
        /// Smallest element stable step of the current configuration (no safety factor).
        pub fn stable_dt(&self) -> f64 {
            self.nodal.clock.dt_stable
        }
        /// Element controlling [`Self::stable_dt`].
        pub fn stable_dt_element(&self) -> usize {
            self.nodal.clock.dt_element
        }
        /// One explicit step of size `dt`: internal forces at x(n) (stress updated with the
        /// velocities of the previous step), then central differences
        /// `v(n+1/2) = v(n-1/2) + dt a(n)`, `x(n+1) = x(n) + dt v(n+1/2)`
        /// (Belytschko, Liu & Moran 2000, *Nonlinear Finite Elements*, Box 6.1), with
        /// fixed and prescribed DOFs applied to v(n+1/2). Mass-proportional damping, when
        /// set, is applied at the midpoint: `(1 + a dt/2) v+ = (1 - a dt/2) v- + dt F/m`.
        pub fn step(&mut self, dt: f64) -> Result<(), $crate::FeError> {
            $crate::integrator::step(self, dt)
        }
        /// Run `n` steps of `safety * stable_dt()` with constant external loads.
        pub fn run_steps(&mut self, n: usize, safety: f64) -> Result<(), $crate::FeError> {
            for _ in 0..n {
                let dt = safety * self.stable_dt();
                self.step(dt)?;
            }
            Ok(())
        }
        /// Number of rigid bodies.
        pub fn n_rigid_bodies(&self) -> usize {
            self.nodal.rigid.len()
        }
        /// Nodes of rigid body b.
        pub fn rigid_body_nodes(&self, b: usize) -> Vec<usize> {
            self.nodal.rigid[b].nodes.iter().map(|&n| n as usize).collect()
        }
        /// Mass of rigid body b.
        pub fn rigid_body_mass(&self, b: usize) -> f64 {
            self.nodal.rigid[b].mass
        }
        /// Centre of mass of rigid body b, x(n+1).
        pub fn rigid_body_centre(&self, b: usize) -> $V {
            self.nodal.rigid[b].centre
        }
        /// Velocity of the centre of rigid body b (half step).
        pub fn rigid_body_velocity(&self, b: usize) -> $V {
            self.nodal.rigid[b].v
        }
        /// Angular velocity of rigid body b (rad/s, half step).
        pub fn rigid_body_angular_velocity(&self, b: usize) -> $W {
            self.nodal.rigid[b].w
        }
        /// Force and moment about the centre on rigid body b in the last step: the sum of
        /// the external nodal forces and moments (contact, loads) and of the element forces
        /// of attached elements; gravity and constraint reactions excluded.
        pub fn rigid_body_force(&self, b: usize) -> ($V, $W) {
            self.nodal.rigid[b].force
        }
        /// Fix DOFs of rigid body b (a [`Self::fix`] mask: translations of the centre, rotations).
        pub fn fix_rigid_body(&mut self, b: usize, mask: u8) {
            self.nodal.rigid[b].fixed |= mask;
        }
        /// Prescribe the velocity of DOF d of rigid body b (numbered as in
        /// [`Self::prescribe_velocity`]: velocity of the centre, then angular velocity), from
        /// the next step on. Panics if there is no DOF d.
        pub fn prescribe_rigid_velocity(&mut self, b: usize, d: usize, value: f64) {
            self.nodal.prescribe_rigid_velocity(b, d, value)
        }
        /// Initial velocity of the centre and angular velocity of rigid body b (sets its
        /// nodes too).
        pub fn set_rigid_velocity(&mut self, b: usize, v: $V, w: $W) {
            self.nodal.set_rigid_velocity(b, v, w)
        }
        /// The fixed or prescribed DOFs of each node (implicit solves).
        pub(crate) fn constrained_masks(&self) -> Vec<u8> {
            self.nodal.fixed.iter().zip(&self.nodal.pres).map(|(a, b)| a | b).collect()
        }
        /// External forces and moments currently applied.
        pub(crate) fn external_loads(&self) -> (&[$V], &[$W]) {
            (&self.nodal.f_ext, &self.nodal.m_ext)
        }
    };
}
pub(crate) use nodal_methods;

#[cfg(test)]
mod tests {
    use crate::mesh::PlateMesh;
    use crate::{Model, dof};
    use ditch_math::DVec3;

    /// A frozen node stays where it is under load, its own supports kept; thawed, it moves
    /// again; the energy balance holds through both (freezing is a constraint like any).
    #[test]
    fn a_frozen_node_holds_and_thaws() {
        let mesh = PlateMesh { nx: 4, ny: 4, lx: 0.2, ly: 0.2, ..Default::default() };
        let mut m: Model = mesh.builder(0.002, 3, "al2024_t3_elastic").unwrap().build().unwrap();
        mesh.edge_nodes().into_iter().for_each(|n| m.fix(n, dof::ALL));
        let (c, e) = (mesh.node(2, 2), mesh.node(1, 2));
        m.fix(c, dof::X);
        let run = |m: &mut Model, n: usize| {
            for _ in 0..n {
                m.clear_forces();
                m.add_force(c, DVec3::new(10.0, 0.0, -50.0));
                let dt = 0.5 * m.stable_dt();
                m.step(dt).unwrap();
            }
        };
        run(&mut m, 10);
        m.freeze(c, true);
        run(&mut m, 1);
        let x = m.position(c);
        run(&mut m, 50);
        assert_eq!(m.position(c), x, "frozen");
        assert!(m.displacement(e).z.abs() > 0.0, "its neighbours move");
        m.freeze(c, false);
        run(&mut m, 20);
        let u = m.position(c) - x;
        assert!(u.z < 0.0 && u.x == 0.0, "thawed, it moves, still held in x: {u:?}");
        let en = m.energies();
        assert!(en.balance().abs() < 1e-3 * en.external_work.abs(), "{en:?}");
    }
}
