//! The fluid domain's conditions: periodic axes whose faces may translate with a
//! structure, and damping zones that bring particles back to their undisturbed state
//! (Groenenboom & Siemann 2015, section 3.4).
//!
//! With a translating periodic axis the particle domain follows a travelling structure
//! (a ditching plate), so the particle count depends on the structure's size, not on the
//! length of its run: water leaving the rear face re-enters at the front, and a damping
//! zone at the front returns it to the undisturbed hydrostatic state it started in.
//!
//! [`Domain::apply`] acts on a [`Particles`] store after each step: it wraps the fluid
//! particles into the (shifted) periodic box and relaxes those in damping zones. The
//! neighbour search and the rates must see the same box (minimum-image pairs across the
//! faces): [`Domain::periodic_box`] gives it as a `ditch_neighbours::Periodic`.
//!
//! Not for: open inflow/outflow boundaries, wave making.
//!
//! ```
//! use ditch_domain::{DampingZone, Domain, PeriodicAxis, Restore};
//! use ditch_math::DVec2;
//! use ditch_particles::Particles;
//! let mut p = Particles::<DVec2>::default();
//! p.push(DVec2::new(0.05, 0.1), DVec2::ZERO, 1000.0, 1.0, 0.01);
//! p.push(DVec2::new(0.95, 0.1), DVec2::ZERO, 1000.0, 1.0, 0.01);
//! let x = PeriodicAxis { axis: 0, lo: 0.0, hi: 1.0, translating: true };
//! // damping over the front 0.2 m, complete at the face
//! let front = DampingZone { axis: 0, start: 0.8, end: 1.0, relaxation_time: 1e-3, restore: Restore::All };
//! let mut d = Domain::new(vec![x], vec![front], &p);
//! d.translate(0.1);                     // the structure moved 0.1 m forward
//! p.vel[0] = DVec2::new(0.0, 3.0);       // disturbed in the wake
//! d.apply(&mut p, 1e-2);
//! assert!((p.pos[0].x - 1.05).abs() < 1e-12); // left at the rear, re-entered at the front,
//! assert!(p.vel[0].y.abs() < 1e-3);      // where it is damped back to rest
//! assert_eq!(p.vel[1], DVec2::ZERO);
//! ```

mod damping;
mod periodic;

pub use damping::{DampingZone, Restore};
pub use periodic::PeriodicAxis;

use ditch_math::Vector;
use ditch_neighbours::Periodic;
use ditch_particles::Particles;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering::Relaxed};

/// Periodic axes and damping zones over a particle store, with the initial state of
/// every particle (by id) to relax toward.
#[derive(Debug)]
pub struct Domain<V> {
    /// Periodic axes.
    pub periodic: Vec<PeriodicAxis>,
    /// Damping zones.
    pub zones: Vec<DampingZone>,
    shift: f64,
    surface: f64,
    // by particle id: came in through a periodic face and not yet out of the zones
    entered: Vec<AtomicBool>,
    // by particle id: held by something else (tied to a far field), not moved by a zone
    held: Vec<bool>,
    x0: Vec<V>,
    v0: Vec<V>,
    rho0: Vec<f64>,
    wrapped: u64,
}

impl<V: Vector> Domain<V> {
    /// A domain over `parts`, whose current fluid state is the undisturbed one.
    pub fn new(periodic: Vec<PeriodicAxis>, zones: Vec<DampingZone>, parts: &Particles<V>) -> Self {
        let n = parts.n_fluid;
        let (mut x0, mut v0, mut rho0) = (vec![V::ZERO; n], vec![V::ZERO; n], vec![0.0; n]);
        for i in 0..n {
            let id = parts.id[i] as usize;
            (x0[id], v0[id], rho0[id]) = (parts.pos[i], parts.vel[i], parts.rho[i]);
        }
        let surface = x0.iter().map(|x| x.vertical()).fold(f64::NEG_INFINITY, f64::max);
        let entered = (0..n).map(|_| AtomicBool::new(false)).collect();
        Self { periodic, zones, shift: 0.0, surface, entered, held: Vec::new(), x0, v0, rho0, wrapped: 0 }
    }

    /// Move the translating faces (and zones on that axis) by `d` [m].
    pub fn translate(&mut self, d: f64) {
        self.shift += d;
    }

    /// Distance the translating faces have moved [m].
    pub fn shift(&self) -> f64 {
        self.shift
    }

    /// The periodic box as it is now (translated faces moved), for the neighbour search
    /// and the pair separations; `None` without periodic axes.
    pub fn periodic_box(&self) -> Option<Periodic<V>> {
        if self.periodic.is_empty() {
            return None;
        }
        let (mut lo, mut hi, mut axes) = (V::ZERO, V::ZERO, [false; 3]);
        for p in &self.periodic {
            (lo[p.axis], hi[p.axis], axes[p.axis]) = (p.lo + self.shift_of(p.axis), p.hi + self.shift_of(p.axis), true);
        }
        Some(Periodic::new(lo, hi, axes))
    }

    /// The particles (by id) something else holds in place, as ties to an elastic-fluid
    /// far field do: the zones restore their velocity and density but not their position,
    /// which would pull them against their ties (the ties' springs then ring). Replaces
    /// the previous set.
    pub fn hold(&mut self, ids: &[u32]) {
        if ids.is_empty() && self.held.is_empty() {
            return;
        }
        self.held.clear();
        self.held.resize(self.x0.len(), false);
        ids.iter().for_each(|&i| self.held[i as usize] = true);
    }

    /// Particles wrapped across a periodic face so far.
    pub fn n_wrapped(&self) -> u64 {
        self.wrapped
    }

    fn shift_of(&self, axis: usize) -> f64 {
        if self.periodic.iter().any(|p| p.axis == axis && p.translating) { self.shift } else { 0.0 }
    }

    /// After a step of `dt`: wrap the fluid particles into the periodic box and relax
    /// those in damping zones toward their initial state (see [`DampingZone`]).
    pub fn apply(&mut self, parts: &mut Particles<V>, dt: f64) {
        let n = parts.n_fluid;
        let boxed = self.periodic_box();
        let (periodic, zones) = (&self.periodic, &self.zones);
        let shifts: [f64; 3] = std::array::from_fn(|a| self.shift_of(a));
        let (x0, v0, rho0, surface, entered) = (&self.x0, &self.v0, &self.rho0, self.surface, &self.entered);
        let held = |id: usize| self.held.get(id).copied().unwrap_or(false);
        let p = parts;
        let wrapped: u64 = (&mut p.pos[..n], &mut p.vel[..n], &mut p.vel_n[..n])
            .into_par_iter()
            .zip((&mut p.rho[..n], &mut p.rho_n[..n]).into_par_iter())
            .zip(&p.id[..n])
            .map(|(((x, v, vn), (rho, rho_n)), &id)| {
                let mut moved = 0;
                if let Some(b) = &boxed {
                    let w = b.wrap(*x);
                    moved = (w != *x) as u64;
                    *x = w;
                }
                let id = id as usize;
                let mut damped = false;
                if moved == 1 {
                    entered[id].store(true, Relaxed);
                }
                for z in zones {
                    let b = z.blend(z.strength(x[z.axis], shifts[z.axis]), dt);
                    if b > 0.0 {
                        damped = true;
                        *v += (v0[id] - *v) * b;
                        *vn += (v0[id] - *vn) * b;
                        // spray that reached the zone from inside (thrown ahead of the
                        // structure) keeps its place: it has no row to rejoin here
                        let ahead = x.vertical() > surface && !entered[id].load(Relaxed);
                        if z.restore == Restore::Velocity || ahead {
                            continue;
                        }
                        if !held(id) {
                            for c in 0..V::DIM {
                                if !periodic.iter().any(|a| a.axis == c) {
                                    x[c] += b * (x0[id][c] - x[c]);
                                }
                            }
                        }
                        *rho += b * (rho0[id] - *rho);
                        *rho_n += b * (rho0[id] - *rho_n);
                    }
                }
                if !damped {
                    entered[id].store(false, Relaxed);
                }
                moved
            })
            .sum();
        self.wrapped += wrapped;
    }
}

/// The README's examples, compiled and run as doc-tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
