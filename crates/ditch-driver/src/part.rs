//! Deformable (or rigid) FE parts in the scene: a [`Structure`] whose outer faces are
//! contact masters, synchronised with it every step.

use ditch_contact::MasterSurface;
use ditch_fe::{FeError, Structure};
use ditch_math::Vector;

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
    /// Impulse of the same contact on the fluid since the start [N s].
    pub fluid_impulse: V,
    /// Work of the contact forces on the part since the start [J].
    pub work: f64,
    /// Work of the same contact on the fluid since the start [J]; `-(work + fluid_work)`
    /// is the energy the penalty layer stored or dissipated.
    pub fluid_work: f64,
    /// Safety factor on the structure's stable step.
    pub safety: f64,
    /// Recorded points.
    pub probes: Vec<Probe>,
    loaded: Vec<u32>,
}

/// A recorded point of a part: its nearest node (displacement) and the nearest element
/// (gauge strains at the outer and inner surfaces), chosen in the initial configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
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
            fluid_impulse: V::ZERO,
            work: 0.0,
            fluid_work: 0.0,
            safety: 0.9,
            probes: Vec::new(),
            loaded,
        };
        part.sync();
        part
    }

    /// Record the point nearest `x`: its node and element.
    pub fn add_probe(&mut self, name: &str, x: V) {
        let node = self.nearest_node(x);
        let s = &self.structure;
        let d2 = |p: V| (p - x).norm2();
        let fr = s.fields();
        let centre = |c: &ditch_fe::CellNodes| {
            let ids: &[usize] = match c {
                ditch_fe::CellNodes::Line(n) => n,
                ditch_fe::CellNodes::Quad(n) => n,
                ditch_fe::CellNodes::Hex(n) => n,
            };
            ids.iter().fold(V::ZERO, |a, &i| a + s.node_position(i)) / ids.len() as f64
        };
        let element =
            (0..fr.cells.len()).min_by(|&a, &b| d2(centre(&fr.cells[a])).total_cmp(&d2(centre(&fr.cells[b]))));
        self.probes.push(Probe { name: name.into(), node, element: element.unwrap_or(0) });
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
