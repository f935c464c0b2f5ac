//! Deformable (or rigid) FE parts in the scene: a [`Structure`] whose outer faces are
//! contact masters, synchronised with it every step. A part meets the water through
//! sliding penalty contact ([`Interface::Contact`]) or, for elastic-fluid solids that
//! carry on the water beyond the particles, through a tied interface ([`Interface::Tied`]).

use std::any::Any;

use ditch_contact::{Contact, MasterSurface, Slaves, TiedContact, TiedParams};
use ditch_fe::{CellNodes, FeError, FieldFrame, Structure};
use ditch_math::Vector;
use serde::Deserialize;

use crate::part::{Coupling, Limit, Part, PartError, StepChoice, Water};
use crate::probe::{Row, Units};

/// A structure on the scene's clock. Its facets become contact faces (a 3D quad as two
/// triangles), its nodes are the surface's nodes one to one, and the contact's nodal
/// reactions become its external forces.
pub struct FePart<V: Vector> {
    /// Name, used in history headers.
    pub name: String,
    /// The finite-element model.
    pub structure: Box<dyn Structure<V = V> + Send + Sync>,
    /// Its facets as a contact master surface (nodes = the structure's nodes).
    pub surface: MasterSurface<V>,
    /// Contact force of the fluid on the part at the last step [N] (per unit width in 2D).
    pub force: V,
    /// Impulse of the contact on the part since the start [N s].
    pub impulse: V,
    /// Work of the contact forces on the part since the start [J].
    pub work: f64,
    /// Safety factor on the structure's stable step.
    pub safety: f64,
    /// Recorded points.
    pub probes: Vec<FeProbe>,
    /// How the part meets the water (set before [`crate::Scene::add_part`]).
    pub interface: Interface,
    /// Subcycling (sliding contact only): within each scene step the structure takes as
    /// many steps of its own stable size as fit, the contact evaluated at each of them
    /// with the particles moved on at their velocities, instead of setting the scene's
    /// step ([`FePart::subcycle_step`]). A tied part must not be subcycled: its step
    /// panics (the case check refuses it with the field named).
    pub subcycle: bool,
    loaded: Vec<u32>,
    // the tied contact of an `Interface::Tied` part, made by the scene, and the lumped
    // mass of each node for its stable step
    tied: Option<Tied<V>>,
}

/// How an FE part meets the water (as a case file states it, too).
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
pub enum Interface {
    /// Sliding penalty contact of the scene ([`ditch_contact::Contact`]): the water pushes
    /// on the faces and leaves them freely.
    #[default]
    Contact,
    /// Tied contact ([`ditch_contact::TiedContact`]): the particles within `distance` [m] of
    /// the faces at the first step are held to them in tension and compression, so the
    /// part's elastic-fluid elements carry on the water below the particles (Groenenboom
    /// & Siemann 2015, section 2.2). A tie thickness of 0 becomes the scene's contact
    /// thickness. Faces must stay where the water is contiguous: a tied part has no
    /// sliding contact.
    Tied {
        /// Tie numerics (default: those of [`TiedParams::default`]).
        #[serde(default)]
        params: TiedParams,
        /// Reach of the ties at the first step [m].
        distance: f64,
    },
}

struct Tied<V> {
    contact: TiedContact<V>,
    distance: f64,
    node_mass: Vec<f64>,
    started: bool,
}

/// A recorded point of a part: its nearest node (displacement) and the nearest element
/// (gauge strains at the outer and inner surfaces, solid pressure), chosen in the
/// initial configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct FeProbe {
    /// Name, used in history headers.
    pub name: String,
    /// Node id.
    pub node: usize,
    /// Element id (a cell of `Structure::fields`).
    pub element: usize,
}

/// Contact faces of a structure's facets: a 2D segment `[a, b]` as `[a, b, a]`, a 3D
/// quad `[a, b, c, d]` as triangles `[a, b, c]`, `[a, c, d]` (one if `c == d`), each
/// with the facet's half thickness.
fn faces_of<V: Vector>(facets: &[Vec<usize>], half: &[f64]) -> (Vec<[u32; 3]>, Vec<f64>) {
    let (mut faces, mut ht) = (Vec::new(), Vec::new());
    for (f, &h) in facets.iter().zip(half) {
        let n: Vec<u32> = f.iter().map(|&i| i as u32).collect();
        if V::DIM == 2 {
            faces.push([n[0], n[1], n[0]]);
            ht.push(h);
        } else {
            faces.push([n[0], n[1], n[2]]);
            ht.push(h);
            if n.len() == 4 && n[3] != n[2] {
                faces.push([n[0], n[2], n[3]]);
                ht.push(h);
            }
        }
    }
    (faces, ht)
}

/// Node ids of an output cell.
fn cell_ids(c: &CellNodes) -> &[usize] {
    match c {
        CellNodes::Line(n) => n,
        CellNodes::Quad(n) => n,
        CellNodes::Hex(n) => n,
    }
}

impl<V: Vector> FePart<V> {
    /// A part from a built structure.
    pub fn new(name: &str, structure: Box<dyn Structure<V = V> + Send + Sync>) -> Self {
        let facets = structure.surface();
        let (faces, half) = faces_of::<V>(&facets, &structure.surface_half_thickness());
        let nodes = (0..structure.n_nodes()).map(|i| structure.node_position(i)).collect();
        let mut loaded: Vec<u32> = faces.iter().flatten().copied().collect();
        loaded.sort_unstable();
        loaded.dedup();
        let mut part = Self {
            name: name.into(),
            structure,
            surface: MasterSurface::new(nodes, faces).with_half_thickness(half),
            force: V::ZERO,
            impulse: V::ZERO,
            work: 0.0,
            safety: 0.9,
            probes: Vec::new(),
            interface: Interface::Contact,
            subcycle: false,
            loaded,
            tied: None,
        };
        part.sync();
        part
    }

    /// Record the point nearest `x`: its node and element.
    pub fn add_probe(&mut self, name: &str, x: V) {
        let node = FePart::nearest_node(self, x);
        let s = &self.structure;
        let d2 = |p: V| (p - x).norm2();
        let fr = s.fields();
        let centre = |c: &CellNodes| {
            let ids = cell_ids(c);
            ids.iter().fold(V::ZERO, |a, &i| a + s.node_position(i)) / ids.len() as f64
        };
        let element =
            (0..fr.cells.len()).min_by(|&a, &b| d2(centre(&fr.cells[a])).total_cmp(&d2(centre(&fr.cells[b]))));
        self.probes.push(FeProbe { name: name.into(), node, element: element.unwrap_or(0) });
    }

    /// The node nearest `x` now.
    pub fn nearest_node(&self, x: V) -> usize {
        let s = &self.structure;
        let d2 = |i: &usize| (s.node_position(*i) - x).norm2();
        (0..s.n_nodes()).min_by(|a, b| d2(a).total_cmp(&d2(b))).unwrap_or(0)
    }

    /// Copy the structure's positions and velocities into the contact surface.
    pub fn sync(&mut self) {
        for &i in &self.loaded {
            let i = i as usize;
            self.surface.nodes[i] = self.structure.node_position(i);
            self.surface.node_vel[i] = self.structure.node_velocity(i);
        }
    }

    /// Make the tied contact of an [`Interface::Tied`] part, with sound speed `c_ref` and
    /// `thickness` for a tie thickness left at 0 (the scene does this when it adds the part).
    pub(crate) fn make_ties(&mut self, c_ref: f64, thickness: f64) {
        let Interface::Tied { mut params, distance } = self.interface else {
            self.tied = None;
            return;
        };
        if params.thickness <= 0.0 {
            params.thickness = thickness;
        }
        let node_mass = (0..self.structure.n_nodes()).map(|i| self.structure.node_mass(i)).collect();
        self.tied = Some(Tied { contact: TiedContact::new(params, c_ref), distance, node_mass, started: false });
    }

    /// The tied contact's forces on the particles into `force` and on the faces into the
    /// surface (tying the particles within reach at the first call); returns its stable
    /// step, or `None` for a part in sliding contact.
    fn apply_ties(&mut self, slaves: Slaves<'_, V>, ids: &[u32], force: &mut [V]) -> Option<f64> {
        let t = self.tied.as_mut()?;
        if !t.started {
            t.contact.tie(slaves, ids, &self.surface, t.distance);
            t.started = true;
        }
        t.contact.apply(slaves, ids, &mut self.surface, force);
        Some(t.contact.stable_dt().min(t.contact.stable_dt_nodes(&t.node_mass)))
    }

    /// One scene step `dt` of a subcycled part: `m` structure steps h = dt / m of at most
    /// its stable step. Before each, the contact is evaluated on the water's slaves moved on to
    /// x + v tau (tau = k h, the fluid's velocities held over the scene step) and the faces
    /// where the structure is; the structure steps under it, and `force` receives the
    /// forces on the particles averaged over the scene step, so the impulse the water
    /// gets is exactly minus the structure's. `pos` and `step_force` are scratch.
    pub fn subcycle_step(
        &mut self,
        contact: &mut Contact<V>,
        water: Water<'_, V>,
        dt: f64,
        force: &mut [V],
        pos: &mut Vec<V>,
        step_force: &mut Vec<V>,
    ) -> Result<(), FeError> {
        assert!(self.tied.is_none(), "part {}: subcycling needs sliding contact", self.name);
        let Water { slaves, ids } = water;
        let m = (dt / self.stable_dt()).ceil().max(1.0);
        let h = dt / m;
        let n = slaves.pos.len();
        step_force.resize(n, V::ZERO);
        let mut total = V::ZERO;
        for k in 0..m as u64 {
            let moved = if k == 0 {
                slaves
            } else {
                let tau = k as f64 * h;
                pos.clear();
                pos.extend(slaves.pos.iter().zip(slaves.vel).map(|(&x, &v)| x + v * tau));
                Slaves { pos, ..slaves }
            };
            step_force.fill(V::ZERO);
            contact.apply(moved, ids, &mut self.surface, step_force);
            for (f, &fk) in force.iter_mut().zip(step_force.iter()) {
                *f += fk * (h / dt);
            }
            self.load();
            total += self.force;
            self.advance(h)?;
        }
        // `advance` booked each step's impulse; `force` is the scene step's mean
        self.force = total / m;
        Ok(())
    }

    /// Number of particles tied to the part (0 in sliding contact).
    pub fn n_tied(&self) -> usize {
        self.tied.as_ref().map_or(0, |t| t.contact.n_tied())
    }

    /// Hand the contact's nodal reactions to the structure as its external forces.
    pub fn load(&mut self) {
        self.structure.clear_forces();
        let mut total = V::ZERO;
        for &i in &self.loaded {
            let f = self.surface.node_force[i as usize];
            total += f;
            self.structure.add_node_force(i as usize, f);
        }
        self.force = total;
    }

    /// Linear momentum of the structure, sum of m v over its nodes [N s].
    pub fn momentum(&self) -> V {
        let s = &self.structure;
        (0..s.n_nodes()).fold(V::ZERO, |p, i| p + s.node_velocity(i) * s.node_mass(i))
    }

    /// The stable step of the structure with the safety factor.
    pub fn stable_dt(&self) -> f64 {
        self.safety * self.structure.stable_dt()
    }

    /// Advance the structure by `dt` and book the contact's work on it, central
    /// differences: W += F(n) . (v(n-1/2) + v(n+1/2)) / 2 dt (the surface still holds v(n-1/2)).
    pub fn advance(&mut self, dt: f64) -> Result<(), FeError> {
        self.structure.step(dt)?;
        for &i in &self.loaded {
            let i = i as usize;
            let v = (self.surface.node_vel[i] + self.structure.node_velocity(i)) * 0.5;
            self.work += self.surface.node_force[i].dot(v) * dt;
        }
        self.impulse += self.force * dt;
        self.sync();
        Ok(())
    }
}

impl<V: Vector> Part<V> for FePart<V> {
    fn name(&self) -> &str {
        &self.name
    }

    fn surface(&self) -> &MasterSurface<V> {
        &self.surface
    }

    fn couple(&mut self, c: &mut Coupling<'_, V>, choice: &mut StepChoice) {
        if self.subcycle {
            return; // its contact is evaluated within its own steps
        }
        match self.apply_ties(c.water.slaves, c.water.ids, c.force) {
            Some(dt_tie) => choice.offer(dt_tie, Limit::Tied),
            None => c.contact.apply(c.water.slaves, c.water.ids, &mut self.surface, c.force),
        }
        self.load();
        choice.offer(self.stable_dt(), Limit::Structure);
    }

    fn step(&mut self, dt: f64, c: &mut Coupling<'_, V>) -> Result<(), PartError> {
        if self.subcycle {
            let s = &mut *c.scratch;
            self.subcycle_step(c.contact, c.water, dt, c.force, &mut s.pos, &mut s.force)?;
        } else {
            self.advance(dt)?;
        }
        Ok(())
    }

    fn node_displacement(&self, node: usize) -> V {
        self.structure.node_displacement(node)
    }

    fn nearest_node(&self, x: V) -> usize {
        FePart::nearest_node(self, x)
    }

    /// `{name}_F{axis}`, `_impulse_{axis}` and `_momentum_{axis}`, the energies
    /// (`_contact_work`, `_kinetic`, `_internal`, `_plastic`, `_hourglass`,
    /// `_external_work`), and per probe `{probe}_u{axis}`, `_strain_outer`,
    /// `_strain_inner`, `_pressure`.
    fn record(&self, row: &mut Row) {
        let (u, n) = (Units::of::<V>(), &self.name);
        u.put_vector(row, format_args!("{n}_F"), u.force, self.force);
        let momentum = self.momentum();
        for (a, axis) in u.axes.iter().enumerate() {
            row.put(format_args!("{n}_impulse_{axis}"), u.impulse, self.impulse[a]);
            row.put(format_args!("{n}_momentum_{axis}"), u.impulse, momentum[a]);
        }
        let e = self.structure.energies();
        // before the first step the kinetic energy is that of the initial velocities
        let kinetic = if self.structure.time() == 0.0 { e.initial_kinetic } else { e.kinetic };
        row.put(format_args!("{n}_contact_work"), u.energy, self.work);
        for (name, v) in [
            ("kinetic", kinetic),
            ("internal", e.internal),
            ("plastic", e.plastic),
            ("hourglass", e.hourglass),
            ("external_work", e.external_work),
        ] {
            row.put(format_args!("{n}_{name}"), u.energy, v);
        }
        for pr in &self.probes {
            let p = &pr.name;
            u.put_vector(row, format_args!("{p}_u"), "m", self.structure.node_displacement(pr.node));
            let [outer, inner] = self.structure.gauge_strains(pr.element);
            row.put(format_args!("{p}_strain_outer"), "-", outer);
            row.put(format_args!("{p}_strain_inner"), "-", inner);
            row.put(format_args!("{p}_pressure"), "Pa", self.structure.cell_pressure(pr.element));
        }
    }

    /// The structure's fields and the nodal `contact_force`.
    fn frame(&self) -> FieldFrame {
        let mut fr = self.structure.fields();
        fr.point_fields.push(("contact_force", self.surface.node_force.iter().map(|f| f.to_xyz()).collect()));
        fr
    }

    fn as_any(&self) -> &dyn Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
