//! What [`crate::ModelBuilder`] and [`crate::Frame2dBuilder`] share: the nodes,
//! materials, point masses and rigid bodies as given ([`Parts`], whose public methods
//! [`builder_methods`] writes once for both), and the build steps on them: the
//! material of a name, the element checks, the lumped nodal masses ([`Lumped`]), the
//! rigid bodies and their contact facets, and the node state they end in.

use crate::error::FeError;
use crate::integrator::{Dof, NONE, RigidBody, Space};
use crate::material::Material;
use crate::nodal::Nodal;
use crate::shell::MAX_IP;

/// The parts of a structure that both builders hold (`V` positions, `R` rigid bodies).
#[derive(Clone, Debug)]
pub(crate) struct Parts<V, R> {
    /// Node positions.
    pub nodes: Vec<V>,
    /// Materials defined (names shadow presets and earlier ones).
    pub materials: Vec<Material>,
    /// Point masses: node, mass, rotary inertia.
    pub point_masses: Vec<(usize, f64, f64)>,
    /// Rigid bodies.
    pub rigids: Vec<R>,
}

impl<V, R> Default for Parts<V, R> {
    fn default() -> Self {
        Self { nodes: Vec::new(), materials: Vec::new(), point_masses: Vec::new(), rigids: Vec::new() }
    }
}

impl<V, R> Parts<V, R> {
    /// The material called `name`: the last one defined so, else the preset.
    pub fn material(&self, name: &str) -> Result<Material, FeError> {
        match self.materials.iter().rev().find(|m| m.name == name) {
            Some(m) => Ok(m.clone()),
            None => Material::preset(name),
        }
    }

    /// Add the point masses to the lumped masses; a node with a positive one is used.
    pub fn add_point_masses(&self, lump: &mut Lumped) -> Result<(), FeError> {
        for &(n, m, j) in &self.point_masses {
            if n >= lump.mass.len() {
                return Err(FeError::BadNode { node: n, why: "point mass on a node that does not exist".into() });
            }
            if !(m >= 0.0 && j >= 0.0) {
                return Err(FeError::BadNode { node: n, why: "negative point mass or inertia".into() });
            }
            lump.mass[n] += m;
            lump.inertia[n] += j;
            lump.used[n] |= m > 0.0;
        }
        Ok(())
    }
}

/// Append `x` to a builder list; returns its index.
pub(crate) fn push<T>(list: &mut Vec<T>, x: T) -> usize {
    list.push(x);
    list.len() - 1
}

/// The nodes and section of each element, as the structures store them.
pub(crate) fn connectivity<const K: usize>(elements: &[([usize; K], usize)]) -> (Vec<[u32; K]>, Vec<u16>) {
    elements.iter().map(|(nd, s)| (nd.map(|n| n as u32), *s as u16)).unzip()
}

/// Index of `m` among `materials`, added if new.
pub(crate) fn material_index(materials: &mut Vec<Material>, m: Material) -> usize {
    match materials.iter().position(|x| *x == m) {
        Some(i) => i,
        None => push(materials, m),
    }
}

/// Element `element` uses section `s` of `n` (`what`: the kind of section).
pub(crate) fn check_section(element: usize, s: usize, n: usize, what: &str) -> Result<(), FeError> {
    if s >= n {
        return Err(FeError::BadSection { element, why: format!("{what} {s} does not exist") });
    }
    Ok(())
}

/// The nodes of element `element` exist among `n_nodes`.
pub(crate) fn check_nodes(element: usize, nodes: &[usize], n_nodes: usize) -> Result<(), FeError> {
    match nodes.iter().find(|&&n| n >= n_nodes) {
        Some(&node) => Err(FeError::NoSuchNode { element, node, n_nodes }),
        None => Ok(()),
    }
}

/// A section dimension `what` of the section of element `element` is > 0.
pub(crate) fn check_positive(element: usize, what: &str, value: f64) -> Result<(), FeError> {
    if !(value > 0.0 && value.is_finite()) {
        return Err(FeError::BadSection { element, why: format!("{what} {value} must be > 0") });
    }
    Ok(())
}

/// The section of element `element` has 1..=[`MAX_IP`] points through its thickness.
pub(crate) fn check_points(element: usize, n: usize) -> Result<(), FeError> {
    if !(1..=MAX_IP).contains(&n) {
        return Err(FeError::BadSection { element, why: format!("{n} integration points (1..={MAX_IP})") });
    }
    Ok(())
}

/// Lumped nodal masses and rotary inertias, and the nodes an element, a positive point
/// mass or a rigid body uses.
#[derive(Clone, Debug)]
pub(crate) struct Lumped {
    /// Mass of each node.
    pub mass: Vec<f64>,
    /// Rotary inertia of each node.
    pub inertia: Vec<f64>,
    /// Whether each node is used.
    pub used: Vec<bool>,
}

impl Lumped {
    /// `n` nodes, massless and unused.
    pub fn new(n: usize) -> Self {
        Self { mass: vec![0.0; n], inertia: vec![0.0; n], used: vec![false; n] }
    }

    /// An element's share `m` of mass and `j` of rotary inertia at node n.
    #[inline]
    pub fn add(&mut self, n: usize, m: f64, j: f64) {
        self.used[n] = true;
        self.mass[n] += m;
        self.inertia[n] += j;
    }

    /// The node state at `x`: the nodes of each rigid body get their shares of its mass,
    /// a node used by nothing (or outside bodies and massless) is an error, a node with
    /// no rotary inertia gets its rotations fixed (and a unit inertia).
    pub fn into_nodal<S: Space>(
        mut self,
        x: Vec<S::V>,
        rigid: Vec<RigidBody<S>>,
        rigid_of: Vec<u32>,
    ) -> Result<Nodal<S>, FeError> {
        for body in &rigid {
            rigid_shares(&body.nodes, body.mass, &mut self.mass);
        }
        let nn = x.len();
        if let Some(n) = (0..nn).find(|&n| !self.used[n] || (rigid_of[n] == NONE && !(self.mass[n] > 0.0))) {
            return Err(FeError::UnusedNode { node: n });
        }
        let rotations = ((1u8 << S::W::N) - 1) << S::V::N;
        let mut fixed = vec![0u8; nn];
        for n in 0..nn {
            if self.inertia[n] == 0.0 {
                fixed[n] |= rotations;
                self.inertia[n] = 1.0;
            }
        }
        Ok(Nodal::new(x, (self.mass, self.inertia, fixed), rigid, rigid_of))
    }
}

/// Node masses of a rigid body's nodes become their shares of the body mass `m`: in
/// proportion to their lumped masses if every node has one, else equal shares (what
/// `node_mass` reports, e.g. for a contact's penalty scaling; the motion uses the body's).
fn rigid_shares(nodes: &[u32], m: f64, mass: &mut [f64]) {
    let sum: f64 = nodes.iter().map(|&n| mass[n as usize]).sum();
    let all = nodes.iter().all(|&n| mass[n as usize] > 0.0);
    for &n in nodes {
        let n = n as usize;
        mass[n] = if all { m * (mass[n] / sum) } else { m / nodes.len() as f64 };
    }
}

/// A rigid body as given: its nodes, and its mass, centre and inertia about the centre
/// (reference orientation) where given.
pub(crate) type BodyGiven<'a, S> = (&'a [usize], Option<f64>, Option<<S as Space>::V>, Option<<S as Space>::I0>);

/// The rigid bodies of nodes at `x`, at rest in their reference orientation, and the
/// body of each node; omitted masses, centres and inertias come from the lumped values.
pub(crate) fn rigid_bodies<'a, S: Space>(
    given: impl Iterator<Item = BodyGiven<'a, S>>,
    x: &[S::V],
    lump: &mut Lumped,
) -> Result<(Vec<RigidBody<S>>, Vec<u32>), FeError> {
    let mut rigid_of = vec![NONE; x.len()];
    let mut bodies = Vec::new();
    for (bi, (nodes, mass, centre, inertia)) in given.enumerate() {
        let bad = |node: usize, why: &str| FeError::BadNode { node, why: format!("rigid body {bi}: {why}") };
        if nodes.is_empty() {
            return Err(bad(usize::MAX, "no nodes"));
        }
        for &n in nodes {
            if n >= x.len() {
                return Err(bad(n, "no such node"));
            }
            if rigid_of[n] != NONE {
                return Err(bad(n, &format!("node also in rigid body {}", rigid_of[n])));
            }
            rigid_of[n] = bi as u32;
            lump.used[n] = true;
        }
        let m = &lump.mass;
        let ms: f64 = nodes.iter().map(|&n| m[n]).sum();
        let mtot = mass.unwrap_or(ms);
        if !(mtot > 0.0 && mtot.is_finite()) {
            return Err(bad(nodes[0], "no mass"));
        }
        let centre = centre.unwrap_or_else(|| {
            if ms > 0.0 {
                nodes.iter().fold(S::V::ZERO, |c, &n| c + x[n] * m[n]) / ms
            } else {
                nodes.iter().fold(S::V::ZERO, |c, &n| c + x[n]) / nodes.len() as f64
            }
        });
        let i0 = inertia.unwrap_or_else(|| S::lumped_inertia(x, nodes, centre, m, &lump.inertia));
        if let Some(why) = S::bad_inertia(i0) {
            return Err(bad(nodes[0], &why));
        }
        let nodes = nodes.iter().map(|&n| n as u32).collect();
        bodies.push(RigidBody::new(nodes, mtot, centre, i0, S::UNTURNED, x));
    }
    Ok((bodies, rigid_of))
}

/// The contact facets (body, nodes) of rigid bodies: each body must exist, the nodes
/// must be its own and `degenerate` (why a facet is degenerate, if it is) say nothing.
pub(crate) fn rigid_facets<const K: usize>(
    facets: &[(usize, [usize; K])],
    rigid_of: &[u32],
    n_bodies: usize,
    degenerate: impl Fn(&[usize; K]) -> Option<String>,
) -> Result<Vec<[u32; K]>, FeError> {
    let mut out = Vec::with_capacity(facets.len());
    for (body, nodes) in facets {
        if *body >= n_bodies {
            return Err(FeError::BadNode {
                node: nodes[0],
                why: format!("facet {nodes:?} of rigid body {body}, which does not exist ({n_bodies} bodies)"),
            });
        }
        if let Some(&n) = nodes.iter().find(|&&n| rigid_of.get(n).is_none_or(|&b| b as usize != *body)) {
            return Err(FeError::BadNode { node: n, why: format!("facet {nodes:?}: not a node of rigid body {body}") });
        }
        if let Some(why) = degenerate(nodes) {
            return Err(FeError::BadNode { node: nodes[0], why });
        }
        out.push(nodes.map(|n| n as u32));
    }
    Ok(out)
}

/// The public methods of a builder's [`Parts`], written once for [`crate::ModelBuilder`]
/// and [`crate::Frame2dBuilder`] (`$V` positions, `$R` rigid bodies; the builder keeps
/// its parts in a field `parts`).
macro_rules! builder_methods {
    ($V:ty, $R:ty) => {
        /// An empty builder.
        pub fn new() -> Self {
            Self::default()
        }
        /// Add a node; returns its id.
        pub fn add_node(&mut self, p: $V) -> usize {
            $crate::assembly::push(&mut self.parts.nodes, p)
        }
        /// Number of nodes so far.
        pub fn n_nodes(&self) -> usize {
            self.parts.nodes.len()
        }
        /// Node position.
        pub fn node(&self, i: usize) -> $V {
            self.parts.nodes[i]
        }
        /// Move every node by `f` (a mesh placed by a rigid transform before it is
        /// built; rigid bodies keep the centres they were given).
        pub fn map_nodes(&mut self, f: impl Fn($V) -> $V) {
            self.map_nodes_from(0, f);
        }
        /// Move the nodes from id `first` on by `f` (the last mesh added, placed on its own).
        pub fn map_nodes_from(&mut self, first: usize, f: impl Fn($V) -> $V) {
            self.parts.nodes.iter_mut().skip(first).for_each(|x| *x = f(*x));
        }
        /// Define a material (its name shadows presets and earlier materials of that name).
        pub fn add_material(&mut self, m: $crate::Material) {
            self.parts.materials.push(m);
        }
        /// Add a concentrated mass and rotary inertia at a node.
        pub fn add_point_mass(&mut self, node: usize, mass: f64, inertia: f64) {
            self.parts.point_masses.push((node, mass, inertia));
        }
        /// Add a rigid body; returns its index.
        pub fn add_rigid_body(&mut self, r: $R) -> usize {
            $crate::assembly::push(&mut self.parts.rigids, r)
        }
    };
}
pub(crate) use builder_methods;
