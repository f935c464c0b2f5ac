//! The scene: fluid, bodies, contact and gauges on one clock.

use ditch_contact::{Contact, ContactParams, Slaves};
use ditch_domain::Domain;
use ditch_kernels::{Kernel, Tait};
use ditch_math::Vector;
use ditch_sph::{Fluid, FluidError};

use crate::body::RigidBody;
use crate::part::FePart;

/// Why a run stopped early.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SceneError {
    /// The fluid went wrong (which particle, where, what).
    #[error(transparent)]
    Fluid(#[from] FluidError),
    /// A structure went wrong (an element inverted, its step fell below its floor).
    #[error("part `{part}` at step {step}, t = {t:.6} s: {error}")]
    Structure {
        /// Part name.
        part: String,
        /// Step number.
        step: u64,
        /// Time.
        t: f64,
        /// The structure's diagnosis.
        error: ditch_fe::FeError,
    },
    /// The stable step fell below the floor.
    #[error("time step {dt:.3e} s fell below the floor {floor:.3e} s at step {step}, t = {t:.6} s (limited by {by})")]
    TimeStep {
        /// The step.
        dt: f64,
        /// The floor.
        floor: f64,
        /// Step number.
        step: u64,
        /// Time.
        t: f64,
        /// What limited it.
        by: &'static str,
    },
}

/// A pressure gauge at a point, fixed or riding on a body. It interpolates the
/// fluid pressure (Shepard) at its point; a body gauge with a `window` > 0 reads
/// instead the contact pressure on the body's surface over that face size (see
/// [`RigidBody::contact_pressure`]).
#[derive(Clone, Debug)]
pub struct Gauge<V> {
    /// Name, used in history headers.
    pub name: String,
    /// Position [m].
    pub point: V,
    /// Body the gauge rides on.
    pub body: Option<usize>,
    /// Or the FE part and node it rides on (it moves with the node).
    pub part: Option<(usize, usize)>,
    /// Face size of a contact-pressure body gauge [m] (diameter in 3D); 0 interpolates.
    pub window: f64,
}

/// A reference whose displacement the translating periodic faces follow.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Follow {
    /// A rigid body.
    Body(usize),
    /// A node of an FE part.
    Node {
        /// Part index.
        part: usize,
        /// Node id.
        node: usize,
    },
}

/// Sees the scene after every step (output, histories, validation probes).
pub trait Observer<V: Vector, K: Kernel> {
    /// Called after each completed step; an error stops the run.
    fn after_step(&mut self, scene: &Scene<V, K>) -> Result<(), String>;
}

/// What can set a step's size, in the order of [`Scene::dt_limits`].
pub const DT_LIMITS: [&str; 5] = ["fluid CFL/force", "tied contact", "structure", "contact", "dt_max"];

/// The limit that set a step, named by [`DT_LIMITS`] in this order.
#[derive(Clone, Copy)]
enum Limit {
    Fluid,
    Tied,
    Structure,
    Contact,
    DtMax,
}

/// Fluid, rigid bodies and their contact.
pub struct Scene<V: Vector, K: Kernel> {
    /// The water.
    pub fluid: Fluid<V, K, Tait>,
    /// Walls and bodies made of faces.
    pub bodies: Vec<RigidBody<V>>,
    /// Finite-element parts, in contact with the fluid through their outer faces.
    pub parts: Vec<FePart<V>>,
    /// Pressure gauges.
    pub gauges: Vec<Gauge<V>>,
    /// Periodic axes and damping zones of the fluid domain.
    pub domain: Option<Domain<V>>,
    /// What the translating periodic faces follow.
    pub follow: Option<Follow>,
    /// Time [s].
    pub t: f64,
    /// Steps taken.
    pub step: u64,
    /// The last step size [s].
    pub dt: f64,
    /// Largest step allowed [s].
    pub dt_max: f64,
    /// A stable step below this stops the run [s].
    pub dt_floor: f64,
    contact: Contact<V>,
    slave_force: Vec<V>,
    // the contact force of each FE part on the fluid (for its work and impulse)
    part_force: Vec<Vec<V>>,
    // steps whose size each of DT_LIMITS set
    dt_by: [u64; DT_LIMITS.len()],
    // scratch of subcycled parts: predicted particle positions and one step's contact forces
    sub_pos: Vec<V>,
    sub_force: Vec<V>,
}

impl<V: Vector, K: Kernel> Scene<V, K> {
    /// A scene; a contact thickness of 0 becomes half the particle spacing `dx`.
    pub fn new(fluid: Fluid<V, K, Tait>, bodies: Vec<RigidBody<V>>, mut contact: ContactParams, dx: f64) -> Self {
        if contact.thickness <= 0.0 {
            contact.thickness = 0.5 * dx;
        }
        let c0 = fluid.eos.c0;
        Self {
            fluid,
            bodies,
            parts: Vec::new(),
            gauges: Vec::new(),
            domain: None,
            follow: None,
            t: 0.0,
            step: 0,
            dt: 0.0,
            dt_max: f64::INFINITY,
            dt_floor: 0.0,
            contact: Contact::new(contact, c0),
            slave_force: Vec::new(),
            part_force: Vec::new(),
            dt_by: [0; DT_LIMITS.len()],
            sub_pos: Vec::new(),
            sub_force: Vec::new(),
        }
    }

    /// Add an FE part; it feels the scene's gravity from now on. A tied part
    /// ([`crate::Interface::Tied`]) ties the particles within reach at the next step.
    pub fn add_part(&mut self, mut part: FePart<V>) {
        part.structure.set_gravity(self.fluid.gravity);
        part.make_ties(self.fluid.eos.c0, self.contact.params.thickness);
        self.parts.push(part);
    }

    /// The contact numerics in use.
    pub fn contact_params(&self) -> ContactParams {
        self.contact.params
    }

    /// One explicit step; returns its size.
    pub fn step(&mut self) -> Result<f64, SceneError> {
        let f = &mut self.fluid;
        f.predict();
        f.refresh_neighbours(false);
        f.filter(self.t, self.step);
        f.compute_rates();
        let mut dt = f.stable_dt();
        let mut by = Limit::Fluid;
        let coupled = !self.bodies.is_empty() || !self.parts.is_empty();
        let n = f.parts.n_fluid;
        if coupled {
            self.slave_force.clear();
            self.slave_force.resize(n, V::ZERO);
            self.part_force.resize_with(self.parts.len(), Vec::new);
            let p = &f.parts;
            let slaves = Slaves { pos: &p.pos[..n], vel: &p.vel_n[..n], mass: &p.mass[..n] };
            for b in &mut self.bodies {
                self.contact.apply(slaves, &mut b.surface, &mut self.slave_force);
                b.force = b.surface.total_force();
            }
            for (part, pf) in self.parts.iter_mut().zip(&mut self.part_force) {
                pf.clear();
                pf.resize(n, V::ZERO);
                if part.subcycle {
                    continue; // its contact is evaluated within its own steps, below
                }
                match part.apply_ties(slaves, &p.id[..n], pf) {
                    Some(dt_tie) if dt_tie < dt => (dt, by) = (dt_tie, Limit::Tied),
                    Some(_) => {}
                    None => self.contact.apply(slaves, &mut part.surface, pf),
                }
                part.load();
                let dp = part.stable_dt();
                if dp < dt {
                    (dt, by) = (dp, Limit::Structure);
                }
            }
            let dc = self.contact.stable_dt();
            if dc < dt {
                (dt, by) = (dc, Limit::Contact);
            }
        }
        if self.dt_max < dt {
            (dt, by) = (self.dt_max, Limit::DtMax);
        }
        // NaN fails both tests: a non-finite step stops the run too.
        if dt.is_nan() || dt < self.dt_floor || dt <= 0.0 {
            return Err(SceneError::TimeStep {
                dt,
                floor: self.dt_floor,
                step: self.step,
                t: self.t,
                by: DT_LIMITS[by as usize],
            });
        }
        let (step, t) = (self.step, self.t);
        if coupled {
            let p = &f.parts;
            let slaves = Slaves { pos: &p.pos[..n], vel: &p.vel_n[..n], mass: &p.mass[..n] };
            for (part, pf) in self.parts.iter_mut().zip(&mut self.part_force) {
                if part.subcycle {
                    part.subcycle_step(&mut self.contact, slaves, dt, pf, &mut self.sub_pos, &mut self.sub_force)
                        .map_err(|error| SceneError::Structure { part: part.name.clone(), step, t, error })?;
                }
                for (s, &fi) in self.slave_force.iter_mut().zip(pf.iter()) {
                    *s += fi;
                }
            }
            let p = &mut f.parts;
            for i in 0..n {
                p.acc[i] += self.slave_force[i] / p.mass[i];
            }
        }
        // the contact's work on the fluid, central differences as on the structures
        let power = |pf: &[V], vel: &[V]| pf.iter().zip(vel).fold(0.0, |w, (fi, vi)| w + fi.dot(*vi));
        for (part, pf) in self.parts.iter_mut().zip(&self.part_force) {
            part.fluid_work += 0.5 * dt * power(pf, &f.parts.vel);
        }
        f.advance(dt);
        for b in &mut self.bodies {
            b.advance(dt);
        }
        for (part, pf) in self.parts.iter_mut().zip(&self.part_force) {
            if !part.subcycle {
                part.advance(dt).map_err(|error| SceneError::Structure { part: part.name.clone(), step, t, error })?;
            }
            part.fluid_work += 0.5 * dt * power(pf, &f.parts.vel);
            part.fluid_impulse += pf.iter().fold(V::ZERO, |a, &fi| a + fi) * dt;
        }
        if let Some(d) = &mut self.domain {
            if let Some(follow) = self.follow {
                let axis = d.periodic.iter().find(|a| a.translating).map_or(0, |a| a.axis);
                let u = match follow {
                    Follow::Body(b) => self.bodies[b].displacement,
                    Follow::Node { part, node } => self.parts[part].structure.node_displacement(node),
                };
                d.translate(u[axis] - d.shift());
            }
            d.apply(&mut f.parts, dt);
        }
        // last: it may re-sort the particles, which the contact bookkeeping above indexes
        f.regularize(self.step + 1);
        self.t += dt;
        self.step += 1;
        self.dt = dt;
        self.dt_by[by as usize] += 1;
        self.fluid.check(self.step)?;
        Ok(dt)
    }

    /// Steps whose size each of [`DT_LIMITS`] set, in that order: what to refine or
    /// stiffen to make the run cheaper.
    pub fn dt_limits(&self) -> [(&'static str, u64); DT_LIMITS.len()] {
        std::array::from_fn(|k| (DT_LIMITS[k], self.dt_by[k]))
    }

    /// Step until `t_end`, calling the observer after each step.
    pub fn run(&mut self, t_end: f64, obs: &mut impl Observer<V, K>) -> Result<(), RunError> {
        while self.t < t_end {
            self.step()?;
            obs.after_step(self).map_err(RunError::Observer)?;
        }
        Ok(())
    }

    /// Current position of gauge `k`.
    pub fn gauge_point(&self, k: usize) -> V {
        let g = &self.gauges[k];
        match (g.body, g.part) {
            (Some(b), _) => g.point + self.bodies[b].displacement,
            (None, Some((p, n))) => g.point + self.parts[p].structure.node_displacement(n),
            (None, None) => g.point,
        }
    }

    /// Pressure at gauge `k`: the Shepard-interpolated fluid pressure at its point
    /// (0 where dry), or the contact pressure on its body when it has a window.
    pub fn gauge_pressure(&self, k: usize) -> f64 {
        let g = &self.gauges[k];
        match g.body {
            Some(b) if g.window > 0.0 => self.bodies[b].contact_pressure(self.gauge_point(k), g.window),
            _ => self.fluid.sample(self.gauge_point(k), 0.1).map_or(0.0, |s| s.p),
        }
    }
}

/// A run stopped by the physics or by its observer.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The scene went wrong.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The observer (output) failed.
    #[error("output: {0}")]
    Observer(String),
}
