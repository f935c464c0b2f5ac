//! The explicit time integration shared by [`crate::Model`] (3D) and [`crate::Frame2d`]
//! (2D): the step preamble, the velocity update of a node or rigid body with damping and
//! constraints, rigid bodies and the energy bookkeeping.
//!
//! Central differences with a variable step (Belytschko, Liu & Moran 2000, *Nonlinear
//! Finite Elements*, Box 6.1, eqs. 6.2.2-6.2.4) with mass-proportional damping at the
//! midpoint: the velocity is kicked over the span between the half steps,
//! `h = t(n+1/2) - t(n-1/2) = (dt(n-1/2) + dt(n+1/2)) / 2` (half the first step at the
//! start, where `dt(-1/2) = 0`), `(1 + a h/2) v(n+1/2) = (1 - a h/2) v(n-1/2) + h M^-1 F(n)`,
//! `x(n+1) = x(n) + dt v(n+1/2)`. It is the SPH fluid's leap-frog rule
//! ([`ditch_math::kick`]), so a force the contact puts on both sides changes their
//! momenta by the same amount whatever the step does. Fixed and prescribed DOFs overwrite
//! v(n+1/2); the force that does so, `M (v - v_free) (1 + a h/2) / h`, is the constraint
//! reaction, counted with the applied forces in the external work. Work and kinetic energy
//! are taken at the integer time n: `W += h(n)/2 F(n).(v(n-1/2) + v(n+1/2))` (each half
//! booked when its velocity is known) and `KE(n) = v(n-1/2).M v(n+1/2) / 2`, so that
//! without damping and constraints `KE(n+1) - KE(n)` is the work booked between, exactly.
//!
//! Rigid bodies (node sets moving as one body) use the same update on the body's
//! translation and rotation: the body takes the sum of the nodal forces and their
//! moments about its centre, Newton-Euler in global axes `I w' = M - w x I w`,
//! `I = R I0 R^T`, the orientation advanced by the exponential map of `dt w(n+1/2)`
//! (Rodrigues); in 2D the rotation is an angle and `I` a scalar. Nodal velocities are
//! `(x_i(n+1) - x_i(n)) / dt`.

use std::ops::{Add, AddAssign, Div, Mul, Sub};

use ditch_math::{DMat3, DVec2, DVec3};

use crate::discrete::exp_so3;
use crate::error::FeError;
use crate::model::Energies;
use crate::nodal::Nodal;

/// No rigid body (marker in `rigid_of`).
pub(crate) const NONE: u32 = u32::MAX;

/// The velocity of one group of DOFs (translations or rotations): `f64` (a 2D
/// rotation), `DVec2` or `DVec3`.
pub(crate) trait Dof:
    Copy + Add<Output = Self> + AddAssign + Sub<Output = Self> + Mul<f64, Output = Self> + Div<f64, Output = Self>
{
    /// Zero.
    const ZERO: Self;
    /// Number of components.
    const N: usize;
    /// Dot product.
    fn dot(self, o: Self) -> f64;
    /// Set component d.
    fn set(&mut self, d: usize, value: f64);
}

impl Dof for f64 {
    const ZERO: Self = 0.0;
    const N: usize = 1;
    #[inline]
    fn dot(self, o: Self) -> f64 {
        self * o
    }
    #[inline]
    fn set(&mut self, _: usize, value: f64) {
        *self = value;
    }
}

impl Dof for DVec2 {
    const ZERO: Self = DVec2::ZERO;
    const N: usize = 2;
    #[inline]
    fn dot(self, o: Self) -> f64 {
        DVec2::dot(self, o)
    }
    #[inline]
    fn set(&mut self, d: usize, value: f64) {
        self[d] = value;
    }
}

impl Dof for DVec3 {
    const ZERO: Self = DVec3::ZERO;
    const N: usize = 3;
    #[inline]
    fn dot(self, o: Self) -> f64 {
        DVec3::dot(self, o)
    }
    #[inline]
    fn set(&mut self, d: usize, value: f64) {
        self[d] = value;
    }
}

/// The mass of a DOF group: a scalar (lumped nodal mass, 2D body inertia) or a body's
/// inertia tensor.
pub(crate) trait Inertia<R> {
    /// `dt M^-1 f`.
    fn accel_dt(&self, f: R, dt: f64) -> R;
    /// `M dv / h` (the force that changes the velocity by dv over h).
    fn force_of(&self, dv: R, h: f64) -> R;
    /// `a . M b`.
    fn product(&self, a: R, b: R) -> f64;
}

impl<R: Dof> Inertia<R> for f64 {
    #[inline]
    fn accel_dt(&self, f: R, dt: f64) -> R {
        f * (dt / self)
    }
    #[inline]
    fn force_of(&self, dv: R, h: f64) -> R {
        dv * (self / h)
    }
    #[inline]
    fn product(&self, a: R, b: R) -> f64 {
        self * a.dot(b)
    }
}

/// A body's inertia tensor in global axes and its inverse.
pub(crate) struct Tensor {
    i: DMat3,
    inv: DMat3,
}

impl Inertia<DVec3> for Tensor {
    #[inline]
    fn accel_dt(&self, f: DVec3, dt: f64) -> DVec3 {
        self.inv * f * dt
    }
    #[inline]
    fn force_of(&self, dv: DVec3, h: f64) -> DVec3 {
        self.i * dv * (1.0 / h)
    }
    #[inline]
    fn product(&self, a: DVec3, b: DVec3) -> f64 {
        a.dot(self.i * b)
    }
}

/// Constants of one step.
pub(crate) struct StepCoef {
    /// This step.
    pub dt: f64,
    /// The velocity's kick, `(dt_prev + dt) / 2` (see the module docs).
    h: f64,
    /// Damping coefficient (1/s).
    a: f64,
    /// `1 - a h/2`.
    c1: f64,
    /// `1 / (1 + a h/2)`.
    c2: f64,
}

impl StepCoef {
    /// The constants of step `dt` after a step `dt_prev` (0 before the first), damping `a`.
    fn new(dt: f64, dt_prev: f64, a: f64) -> Self {
        let h = ditch_math::kick(dt_prev, dt);
        Self { dt, h, a, c1: 1.0 - 0.5 * a * h, c2: 1.0 / (1.0 + 0.5 * a * h) }
    }
}

/// Energy terms of one DOF group in one step (see the module docs).
#[derive(Clone, Copy)]
pub(crate) struct Terms {
    w_old: f64,
    w_new: f64,
    ke: f64,
    damp: f64,
}

/// Energy sums of a step's velocity updates.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Sums {
    ke: f64,
    w_old: f64,
    w_new: f64,
    damp: f64,
}

impl Sums {
    /// Add a node's or body's translation and rotation terms.
    #[inline]
    fn add(&mut self, c: &StepCoef, t: Terms, r: Terms) {
        self.w_old += 0.5 * c.h * (t.w_old + r.w_old);
        self.w_new += 0.5 * c.h * (t.w_new + r.w_new);
        self.ke += 0.5 * (t.ke + r.ke);
        if c.a != 0.0 {
            self.damp += c.a * c.h * (t.damp + r.damp);
        }
    }
}

/// Velocity update of one DOF group: `vo` = v(n-1/2), `applied` = the external forces
/// (loads, gravity), `net` = everything that accelerates it (applied - internal, for a
/// rotating body also the gyroscopic term). Bit d of `fixed` / `pres` constrains
/// component d (fixed first), `vpres[d]` its prescribed value. Returns v(n+1/2).
#[inline]
#[allow(clippy::too_many_arguments)]
fn update<R: Dof, I: Inertia<R>>(
    c: &StepCoef,
    m: &I,
    vo: R,
    applied: R,
    net: R,
    fixed: u8,
    pres: u8,
    vpres: &[f64],
) -> (R, Terms) {
    let vf = (vo * c.c1 + m.accel_dt(net, c.h)) * c.c2;
    let mut vn = vf;
    constrain(&mut vn, fixed, pres, vpres);
    // reaction of the constraints: (vn - vf) m (1 + a h / 2) / h
    let ff = applied + m.force_of(vn - vf, c.h * c.c2);
    let damp = if c.a != 0.0 {
        let va = (vo + vn) * 0.5;
        m.product(va, va)
    } else {
        0.0
    };
    (vn, Terms { w_old: ff.dot(vo), w_new: ff.dot(vn), ke: m.product(vo, vn), damp })
}

/// Bit d of `fixed` zeroes component d of `v`, else bit d of `pres` sets it to `vpres[d]`.
#[inline]
pub(crate) fn constrain<R: Dof>(v: &mut R, fixed: u8, pres: u8, vpres: &[f64]) {
    if fixed | pres != 0 {
        for d in 0..R::N {
            if fixed & (1 << d) != 0 {
                v.set(d, 0.0);
            } else if pres & (1 << d) != 0 {
                v.set(d, vpres[d]);
            }
        }
    }
}

/// The time state of a model: clock, step sizes, damping, energies.
#[derive(Clone, Debug)]
pub(crate) struct Clock {
    /// Mass-proportional damping (1/s).
    pub damping: f64,
    /// Floor of the stable step.
    pub dt_floor: f64,
    /// The last step (the stress update of the next element pass uses it).
    pub dt_prev: f64,
    /// Simulated time.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Whether a step has been taken (constraints then act at the next update).
    pub started: bool,
    /// Smallest element stable step of the last element pass.
    pub dt_stable: f64,
    /// Element controlling it.
    pub dt_element: usize,
    /// Energies.
    pub energy: Energies,
    pend_ext: f64,
    pend_damp: f64,
}

impl Default for Clock {
    fn default() -> Self {
        Self {
            damping: 0.0,
            dt_floor: 0.0,
            dt_prev: 0.0,
            time: 0.0,
            steps: 0,
            started: false,
            dt_stable: f64::INFINITY,
            dt_element: 0,
            energy: Energies::default(),
            pend_ext: 0.0,
            pend_damp: 0.0,
        }
    }
}

impl Clock {
    /// The error of element `element` inverting in the coming step.
    pub fn inverted(&self, element: usize) -> FeError {
        FeError::ElementInverted { element, step: self.steps, time: self.time }
    }
    /// Book an element pass: its energy increments and its stable step.
    pub fn book(&mut self, p: Pass) {
        self.energy.internal += p.internal;
        self.energy.plastic += p.plastic;
        self.energy.hourglass += p.hourglass;
        (self.dt_stable, self.dt_element) = p.stable();
    }
}

/// What an element pass sums up over the elements, in their order.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Pass {
    /// Work of the stresses.
    pub internal: f64,
    /// Plastic dissipation (part of `internal`).
    pub plastic: f64,
    /// Hourglass work.
    pub hourglass: f64,
    /// Smallest stable step of the continuum elements so far, and its element.
    dt: f64,
    element: usize,
    /// Smallest stable step of the discrete elements (springs, links), and its element.
    discrete: f64,
    discrete_element: usize,
}

impl Default for Pass {
    fn default() -> Self {
        let inf = f64::INFINITY;
        Self { internal: 0.0, plastic: 0.0, hourglass: 0.0, dt: inf, element: 0, discrete: inf, discrete_element: 0 }
    }
}

impl Pass {
    /// Element `element` is stable up to `dt`.
    #[inline]
    pub fn limit(&mut self, dt: f64, element: usize) {
        if dt < self.dt {
            self.dt = dt;
            self.element = element;
        }
    }

    /// Discrete element `element` alone is stable up to `dt`.
    #[inline]
    pub fn limit_discrete(&mut self, dt: f64, element: usize) {
        if dt < self.discrete {
            self.discrete = dt;
            self.discrete_element = element;
        }
    }

    /// The stable step and the element that sets it. A node shared by a discrete and a
    /// continuum element carries both stiffnesses, so it rings at up to
    /// sqrt(omega_e^2 + omega_d^2) (Gershgorin's bound on the sum of the two at the node),
    /// above either element's own estimate: a stiff link on a thin shell's light edge
    /// node is unstable at the smaller of the two steps. The step is therefore
    /// 1 / sqrt(1 / dt_e^2 + 1 / dt_d^2) of the smallest continuum and discrete steps,
    /// conservative for every node and at most 1/sqrt(2) below the smaller.
    pub fn stable(&self) -> (f64, usize) {
        if !self.discrete.is_finite() {
            return (self.dt, self.element);
        }
        let dt = (self.dt.powi(-2) + self.discrete.powi(-2)).sqrt().recip();
        (dt, if self.discrete < self.dt { self.discrete_element } else { self.element })
    }
}

/// What the shared step needs of a model.
pub(crate) trait Explicit {
    /// Its dimension.
    type S: Space;
    /// Its nodes, with the time state.
    fn nodal(&mut self) -> &mut Nodal<Self::S>;
    /// Internal forces at the current positions (stress update over `dt_prev`).
    fn element_pass(&mut self) -> Result<(), FeError>;
    /// Velocity and position updates of every node and body; returns the energy sums.
    fn advance(&mut self, c: &StepCoef) -> Sums;
}

/// One explicit step of size `dt` of any model (see the module docs): element pass
/// at x(n) (not before the first step: the builder made it), the dt-floor check, the
/// updates, the energies.
pub(crate) fn step<M: Explicit>(m: &mut M, dt: f64) -> Result<(), FeError> {
    if m.nodal().clock.started {
        if let Err(e) = m.element_pass() {
            // back to the last configuration in which every element was valid
            // (the other elements of its set and of the sets before it hold one more increment)
            m.nodal().restore_positions();
            return Err(e);
        }
    }
    let ck = &mut m.nodal().clock;
    if ck.dt_stable < ck.dt_floor {
        return Err(FeError::TimeStepBelowFloor {
            element: ck.dt_element,
            dt: ck.dt_stable,
            floor: ck.dt_floor,
            step: ck.steps,
            time: ck.time,
        });
    }
    let c = StepCoef::new(dt, ck.dt_prev, ck.damping);
    m.nodal().start();
    let s = m.advance(&c);
    let ck = &mut m.nodal().clock;
    ck.energy.kinetic = s.ke;
    ck.energy.external_work += ck.pend_ext + s.w_old;
    ck.pend_ext = s.w_new;
    ck.energy.damping += ck.pend_damp + 0.5 * s.damp;
    ck.pend_damp = 0.5 * s.damp;
    ck.dt_prev = dt;
    ck.time += dt;
    ck.steps += 1;
    Ok(())
}

/// The geometry of rotations in a dimension: 2D (angle) or 3D (rotation matrix).
pub(crate) trait Space {
    /// Positions, velocities, forces.
    type V: Dof + std::fmt::Debug;
    /// Angular velocities and moments.
    type W: Dof + std::fmt::Debug;
    /// Orientation of a body.
    type Rot: Copy + std::fmt::Debug;
    /// Inertia of a body about its centre in its reference orientation.
    type I0: Copy + std::fmt::Debug;
    /// Inertia of a body in global axes.
    type I: Inertia<Self::W>;
    /// Moment of force `f` at arm `r`: `r x f`.
    fn moment(r: Self::V, f: Self::V) -> Self::W;
    /// `R r`.
    fn rotate(rot: Self::Rot, r: Self::V) -> Self::V;
    /// The orientation turned by `dt w`.
    fn turn(rot: Self::Rot, w: Self::W, dt: f64) -> Self::Rot;
    /// Inertia in global axes.
    fn inertia(rot: Self::Rot, i0: Self::I0) -> Self::I;
    /// Gyroscopic moment `w x I w`.
    fn gyroscopic(w: Self::W, i: &Self::I) -> Self::W;
    /// Velocity `w x r` of a point at arm `r` turning at `w`.
    fn spin(w: Self::W, r: Self::V) -> Self::V;
    /// The reference orientation.
    const UNTURNED: Self::Rot;
    /// Inertia about `centre` of the nodes `nodes` at `x` with masses `mass` and rotary
    /// inertias `inertia` (the inertia of a rigid body from its lumped values).
    fn lumped_inertia(x: &[Self::V], nodes: &[usize], centre: Self::V, mass: &[f64], inertia: &[f64]) -> Self::I0;
    /// Why `i0` cannot be the inertia of a body, if it cannot.
    fn bad_inertia(i0: Self::I0) -> Option<String>;
}

/// The x-z plane: rotation angle from +x towards +z.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plane;

impl Space for Plane {
    type V = DVec2;
    type W = f64;
    type Rot = f64;
    type I0 = f64;
    type I = f64;
    #[inline]
    fn moment(r: DVec2, f: DVec2) -> f64 {
        r.perp_dot(f)
    }
    #[inline]
    fn rotate(rot: f64, r: DVec2) -> DVec2 {
        DVec2::from_angle(rot).rotate(r)
    }
    #[inline]
    fn turn(rot: f64, w: f64, dt: f64) -> f64 {
        rot + w * dt
    }
    #[inline]
    fn inertia(_: f64, i0: f64) -> f64 {
        i0
    }
    #[inline]
    fn gyroscopic(_: f64, _: &f64) -> f64 {
        0.0
    }
    #[inline]
    fn spin(w: f64, r: DVec2) -> DVec2 {
        r.perp() * w
    }
    const UNTURNED: f64 = 0.0;
    fn lumped_inertia(x: &[DVec2], nodes: &[usize], centre: DVec2, mass: &[f64], inertia: &[f64]) -> f64 {
        nodes.iter().map(|&n| mass[n] * (x[n] - centre).length_squared() + inertia[n]).sum()
    }
    fn bad_inertia(j: f64) -> Option<String> {
        (!(j > 0.0 && j.is_finite())).then(|| format!("rotational inertia {j} (give `inertia`)"))
    }
}

/// Space: rotation matrices, inertia tensors.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Space3;

impl Space for Space3 {
    type V = DVec3;
    type W = DVec3;
    type Rot = DMat3;
    type I0 = DMat3;
    type I = Tensor;
    #[inline]
    fn moment(r: DVec3, f: DVec3) -> DVec3 {
        r.cross(f)
    }
    #[inline]
    fn rotate(rot: DMat3, r: DVec3) -> DVec3 {
        rot * r
    }
    #[inline]
    fn turn(rot: DMat3, w: DVec3, dt: f64) -> DMat3 {
        exp_so3(w * dt) * rot
    }
    #[inline]
    fn inertia(rot: DMat3, i0: DMat3) -> Tensor {
        let i = rot * i0 * rot.transpose();
        Tensor { i, inv: i.inverse() }
    }
    #[inline]
    fn gyroscopic(w: DVec3, i: &Tensor) -> DVec3 {
        w.cross(i.i * w)
    }
    #[inline]
    fn spin(w: DVec3, r: DVec3) -> DVec3 {
        w.cross(r)
    }
    const UNTURNED: DMat3 = DMat3::IDENTITY;
    fn lumped_inertia(x: &[DVec3], nodes: &[usize], centre: DVec3, mass: &[f64], inertia: &[f64]) -> DMat3 {
        let mut t = DMat3::ZERO;
        for &n in nodes {
            let d = x[n] - centre;
            t += (DMat3::IDENTITY * d.length_squared() - DMat3::from_cols(d * d.x, d * d.y, d * d.z)) * mass[n]
                + DMat3::IDENTITY * inertia[n];
        }
        t
    }
    fn bad_inertia(t: DMat3) -> Option<String> {
        (!(t.determinant() > 0.0)).then(|| "singular inertia tensor (give `inertia`)".into())
    }
}

/// State of a rigid body.
#[derive(Clone, Debug)]
pub(crate) struct RigidBody<S: Space> {
    /// Its nodes.
    pub nodes: Vec<u32>,
    /// Mass.
    pub mass: f64,
    /// Centre of mass.
    pub centre: S::V,
    /// Inertia about the centre, reference orientation.
    pub inertia0: S::I0,
    /// Orientation (reference to current).
    pub rot: S::Rot,
    /// Node positions relative to the centre, reference orientation.
    pub offsets: Vec<S::V>,
    /// Velocity of the centre (half step).
    pub v: S::V,
    /// Angular velocity (half step).
    pub w: S::W,
    /// Fixed DOFs: translation bits first, then rotation bits.
    pub fixed: u8,
    /// Prescribed DOFs, same bits.
    pub pres: u8,
    /// Prescribed values, same order.
    pub vpres: [f64; 6],
    /// Resultant of the nodal external and element forces of the last step (gravity
    /// and constraint reactions excluded) and its moment about the centre.
    pub force: (S::V, S::W),
}

impl<S: Space> RigidBody<S> {
    /// A body at rest in its reference orientation.
    pub fn new(nodes: Vec<u32>, mass: f64, centre: S::V, inertia0: S::I0, rot: S::Rot, x: &[S::V]) -> Self {
        let offsets = nodes.iter().map(|&n| x[n as usize] - centre).collect();
        Self {
            nodes,
            mass,
            centre,
            inertia0,
            rot,
            offsets,
            v: S::V::ZERO,
            w: S::W::ZERO,
            fixed: 0,
            pres: 0,
            vpres: [0.0; 6],
            force: (S::V::ZERO, S::W::ZERO),
        }
    }
    /// Kinetic energy.
    pub fn kinetic(&self) -> f64 {
        0.5 * (self.mass * self.v.dot(self.v) + S::inertia(self.rot, self.inertia0).product(self.w, self.w))
    }
}

/// Node arrays of a model, as the updates need them.
pub(crate) struct Nodes<'a, S: Space> {
    /// Positions x(n), replaced by x(n+1).
    pub x: &'a mut [S::V],
    /// Receives x(n).
    pub x_prev: &'a mut [S::V],
    /// Velocities.
    pub v: &'a mut [S::V],
    /// Angular velocities.
    pub w: &'a mut [S::W],
}

/// Forces on the nodes of a model.
pub(crate) struct Loads<'a, S: Space, F: Fn(usize) -> S::V> {
    /// External force of node i (contact, loads; gravity excluded).
    pub ext: F,
    /// External moments.
    pub m_ext: &'a [S::W],
    /// Internal forces.
    pub f_int: &'a [S::V],
    /// Internal moments.
    pub m_int: &'a [S::W],
    /// Gravity.
    pub gravity: S::V,
}

/// Velocity and position update of the rigid bodies; their nodes follow them.
pub(crate) fn advance_bodies<S: Space, F: Fn(usize) -> S::V>(
    c: &StepCoef,
    bodies: &mut [RigidBody<S>],
    nd: &mut Nodes<'_, S>,
    ld: &Loads<'_, S, F>,
    sums: &mut Sums,
) {
    let nv = S::V::N;
    let low = (1u8 << nv) - 1;
    for body in bodies.iter_mut() {
        let (mut fe, mut fi, mut me, mut mi) = (S::V::ZERO, S::V::ZERO, S::W::ZERO, S::W::ZERO);
        for &n in &body.nodes {
            let n = n as usize;
            let r = nd.x[n] - body.centre;
            let f_e = (ld.ext)(n);
            fe += f_e;
            fi += ld.f_int[n];
            me += S::moment(r, f_e) + ld.m_ext[n];
            mi += S::moment(r, ld.f_int[n]) + ld.m_int[n];
        }
        body.force = (fe - fi, me - mi);
        let fe = fe + ld.gravity * body.mass;
        let ig = S::inertia(body.rot, body.inertia0);
        let gyro = S::gyroscopic(body.w, &ig);
        let (fx, pr) = (body.fixed, body.pres);
        let (vn, tt) = update(c, &body.mass, body.v, fe, fe - fi, fx & low, pr & low, &body.vpres[..nv]);
        let (wn, tr) = update(c, &ig, body.w, me, me - mi - gyro, fx >> nv, pr >> nv, &body.vpres[nv..]);
        sums.add(c, tt, tr);
        body.v = vn;
        body.w = wn;
        body.centre += vn * c.dt;
        body.rot = S::turn(body.rot, wn, c.dt);
        for (k, &n) in body.nodes.iter().enumerate() {
            let n = n as usize;
            let xn = body.centre + S::rotate(body.rot, body.offsets[k]);
            nd.v[n] = (xn - nd.x[n]) / c.dt;
            nd.w[n] = wn;
            nd.x_prev[n] = nd.x[n];
            nd.x[n] = xn;
        }
    }
}

/// Velocity and position update of the nodes that belong to no rigid body
/// (`rigid_of[i] == NONE`). Masks as [`advance_bodies`]; `vpres[i]` holds the
/// prescribed values, translations first.
#[allow(clippy::too_many_arguments)]
pub(crate) fn advance_nodes<S: Space, F: Fn(usize) -> S::V>(
    c: &StepCoef,
    nd: &mut Nodes<'_, S>,
    ld: &Loads<'_, S, F>,
    mass: &[f64],
    inertia: &[f64],
    (fixed, pres, vpres): (&[u8], &[u8], &[[f64; 6]]),
    rigid_of: &[u32],
    sums: &mut Sums,
) {
    let nv = S::V::N;
    let low = (1u8 << nv) - 1;
    for i in 0..nd.x.len() {
        if rigid_of[i] != NONE {
            continue;
        }
        let m = mass[i];
        let fe = (ld.ext)(i) + ld.gravity * m;
        let me = ld.m_ext[i];
        let (fx, pr) = (fixed[i], pres[i]);
        let (vn, tt) = update(c, &m, nd.v[i], fe, fe - ld.f_int[i], fx & low, pr & low, &vpres[i][..nv]);
        let (wn, tr) = update(c, &inertia[i], nd.w[i], me, me - ld.m_int[i], fx >> nv, pr >> nv, &vpres[i][nv..]);
        sums.add(c, tt, tr);
        nd.v[i] = vn;
        nd.w[i] = wn;
        nd.x_prev[i] = nd.x[i];
        nd.x[i] += vn * c.dt;
    }
}

/// Kinetic energy of nodes (outside rigid bodies) and bodies.
pub(crate) fn kinetic<S: Space>(
    mass: &[f64],
    inertia: &[f64],
    v: &[S::V],
    w: &[S::W],
    rigid_of: &[u32],
    bodies: &[RigidBody<S>],
) -> f64 {
    let nodes: f64 = (0..v.len())
        .filter(|&i| rigid_of[i] == NONE)
        .map(|i| 0.5 * (mass[i] * v[i].dot(v[i]) + inertia[i] * w[i].dot(w[i])))
        .sum();
    nodes + bodies.iter().map(RigidBody::kinetic).sum::<f64>()
}
