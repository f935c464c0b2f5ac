//! The 3D model: nodes with 6 DOF, shells (and solids), constraints, the explicit step.

use ditch_math::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

use crate::beam3d::{self, Beam3Const, BeamSection3d};
use crate::discrete::{LinkSpec, RigidBodySpec, SpringSpec};
use crate::elements::{Beams, Hexes, Link, Shells, Springs, links_pass};
use crate::error::FeError;
use crate::hex::{self, HexConst};
use crate::integrator::{self, Explicit, NONE, Pass, RigidBody, Space3, StepCoef, Sums};
use crate::material::Material;
use crate::nodal::{Nodal, nodal_methods};
use crate::shell::{self, Hourglass, MAX_IP, ShellConst, ShellStateMut};

/// DOF bit masks for [`Model::fix`] (global axes).
pub mod dof {
    /// Translation along x.
    pub const X: u8 = 1;
    /// Translation along y.
    pub const Y: u8 = 2;
    /// Translation along z.
    pub const Z: u8 = 4;
    /// Rotation about x.
    pub const RX: u8 = 8;
    /// Rotation about y.
    pub const RY: u8 = 16;
    /// Rotation about z.
    pub const RZ: u8 = 32;
    /// All three translations.
    pub const TRANS: u8 = 7;
    /// All three rotations.
    pub const ROT: u8 = 56;
    /// Everything (clamped).
    pub const ALL: u8 = 63;
}

/// A shell section: thickness, through-thickness points, material, hourglass control.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShellSection {
    /// Thickness (m), > 0.
    pub thickness: f64,
    /// Gauss points through the thickness, 1..=5 (3-5 for plasticity).
    pub integration_points: usize,
    /// Material name (a material added to the builder, or a preset).
    pub material: String,
    /// Hourglass control.
    #[serde(default)]
    pub hourglass: Hourglass,
}

/// Energies of a model (J), 2D or 3D. Balance:
/// `kinetic + internal + hourglass + damping - external_work = initial_kinetic`.
///
/// `internal` is the work of the stresses (elastic strain energy plus plastic
/// dissipation); `plastic` is the dissipated part of it, so the stored elastic energy
/// is [`Energies::elastic`] `= internal - plastic`. The work of a contact on the
/// structure therefore goes into `kinetic + elastic + plastic + hourglass + damping`
/// (with no other loads, gravity or constraints): do not add `plastic` to `internal`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Energies {
    /// Kinetic energy (translational and rotational) at the last step's time.
    pub kinetic: f64,
    /// Internal energy: work of the stresses, plastic dissipation included, hourglass excluded.
    pub internal: f64,
    /// Plastic dissipation, the part of `internal` that the plastic flow dissipated
    /// (per point: stress work of the increment minus the change of the elastic
    /// energy `sigma . C^-1 sigma / 2`, on increments that yield).
    pub plastic: f64,
    /// Hourglass energy.
    pub hourglass: f64,
    /// Work of the external forces, pressures and constraint reactions.
    pub external_work: f64,
    /// Energy removed by mass-proportional damping.
    pub damping: f64,
    /// Kinetic energy of the initial velocities.
    pub initial_kinetic: f64,
}

impl Energies {
    /// `kinetic + internal + hourglass + damping - external_work - initial_kinetic`
    /// (zero to round-off and the O(dt^2) of the integration).
    pub fn balance(&self) -> f64 {
        self.kinetic + self.internal + self.hourglass + self.damping - self.external_work - self.initial_kinetic
    }
    /// Stored elastic strain energy, `internal - plastic`.
    pub fn elastic(&self) -> f64 {
        self.internal - self.plastic
    }
}

/// Builds a [`Model`]: nodes, materials, sections, elements; `build` checks them.
#[derive(Clone, Debug, Default)]
pub struct ModelBuilder {
    nodes: Vec<DVec3>,
    materials: Vec<Material>,
    sections: Vec<ShellSection>,
    shells: Vec<([usize; 4], usize)>,
    solid_materials: Vec<(String, Hourglass)>,
    hexes: Vec<([usize; 8], usize)>,
    point_masses: Vec<(usize, f64, f64)>,
    springs: Vec<SpringSpec>,
    links: Vec<LinkSpec>,
    rigids: Vec<RigidBodySpec>,
    rigid_faces: Vec<(usize, [usize; 4])>,
    mass_scaling: Option<f64>,
    beam_sections: Vec<BeamSection3d>,
    beams: Vec<([usize; 2], usize, DVec3)>,
}

impl ModelBuilder {
    /// Add an axial spring-damper; returns its index among springs (element id:
    /// shells + hexes + index).
    pub fn add_spring(&mut self, s: SpringSpec) -> usize {
        self.springs.push(s);
        self.springs.len() - 1
    }
    /// Add a 6-DOF point link; returns its index among links (element id: shells +
    /// hexes + springs + index).
    pub fn add_link(&mut self, l: LinkSpec) -> usize {
        self.links.push(l);
        self.links.len() - 1
    }
    /// Mass scaling (off by default): shells and hexes whose stable step is below
    /// `target_dt` get their density raised by `(target_dt / dt)^2`; the added mass is
    /// reported by [`Model::added_mass`]. Changes the dynamics: use it for quasi-static
    /// runs or after measuring its effect.
    pub fn set_mass_scaling(&mut self, target_dt: Option<f64>) {
        self.mass_scaling = target_dt;
    }
    /// Add a 3D beam section; returns its id.
    pub fn add_beam_section(&mut self, s: BeamSection3d) -> usize {
        self.beam_sections.push(s);
        self.beam_sections.len() - 1
    }
    /// Add a 3D beam; `orientation` is any vector in the local e1-e2 plane (not along
    /// the beam). Returns its index among beams (element id: shells + hexes + springs +
    /// links + index).
    pub fn add_beam(&mut self, nodes: [usize; 2], section: usize, orientation: DVec3) -> usize {
        self.beams.push((nodes, section, orientation));
        self.beams.len() - 1
    }
    /// Add a rigid body; returns its index.
    pub fn add_rigid_body(&mut self, r: RigidBodySpec) -> usize {
        self.rigids.push(r);
        self.rigids.len() - 1
    }
    /// Add a contact facet to rigid body `body`: a quad of its nodes (a triangle
    /// repeats its last node), counter-clockwise seen from outside, so that its normal
    /// `(x3 - x1) x (x4 - x2)` points out of the body (as hex faces). It is no element:
    /// [`Model::outer_faces`] lists it after the shells and hex faces, with half
    /// thickness 0 (a one-sided outer face). Returns its index among rigid facets.
    pub fn add_rigid_face(&mut self, body: usize, nodes: [usize; 4]) -> usize {
        self.rigid_faces.push((body, nodes));
        self.rigid_faces.len() - 1
    }
    /// An empty builder.
    pub fn new() -> Self {
        Self::default()
    }
    /// Add a node; returns its id.
    pub fn add_node(&mut self, p: DVec3) -> usize {
        self.nodes.push(p);
        self.nodes.len() - 1
    }
    /// Number of nodes so far.
    pub fn n_nodes(&self) -> usize {
        self.nodes.len()
    }
    /// Node position.
    pub fn node(&self, i: usize) -> DVec3 {
        self.nodes[i]
    }
    /// Define a material (names shadow presets).
    pub fn add_material(&mut self, m: Material) {
        self.materials.push(m);
    }
    /// Add a shell section; returns its id.
    pub fn add_shell_section(&mut self, s: ShellSection) -> usize {
        self.sections.push(s);
        self.sections.len() - 1
    }
    /// Add a 4-node shell (nodes counter-clockwise about the normal); returns its id.
    pub fn add_shell(&mut self, nodes: [usize; 4], section: usize) -> usize {
        self.shells.push((nodes, section));
        self.shells.len() - 1
    }
    /// Add a 3-node shell (counter-clockwise); stored as a Belytschko-Tsay quad with
    /// its last node repeated (see [`crate::shell`]); returns its shell id.
    pub fn add_triangle(&mut self, nodes: [usize; 3], section: usize) -> usize {
        self.add_shell([nodes[0], nodes[1], nodes[2], nodes[2]], section)
    }
    /// Add a solid section (material name, hourglass); returns its id.
    pub fn add_solid_section(&mut self, material: &str, hourglass: Hourglass) -> usize {
        self.solid_materials.push((material.into(), hourglass));
        self.solid_materials.len() - 1
    }
    /// Add an 8-node hexahedron (nodes 0-3 bottom counter-clockwise seen from the top,
    /// 4-7 above them); returns its id among hexes.
    pub fn add_hex(&mut self, nodes: [usize; 8], section: usize) -> usize {
        self.hexes.push((nodes, section));
        self.hexes.len() - 1
    }
    /// Add a concentrated mass and rotary inertia at a node.
    pub fn add_point_mass(&mut self, node: usize, mass: f64, inertia: f64) {
        self.point_masses.push((node, mass, inertia));
    }

    fn material(&self, name: &str) -> Result<Material, FeError> {
        if let Some(m) = self.materials.iter().rev().find(|m| m.name == name) {
            return Ok(m.clone());
        }
        Material::preset(name)
    }

    /// Check everything and build the model: unknown materials, bad sections,
    /// missing nodes, degenerate/inverted elements and unused nodes are errors.
    pub fn build(self) -> Result<Model, FeError> {
        let nn = self.nodes.len();
        let mut materials: Vec<Material> = Vec::new();
        let mut mat_index = |m: Material| -> usize {
            if let Some(i) = materials.iter().position(|x| *x == m) {
                i
            } else {
                materials.push(m);
                materials.len() - 1
            }
        };
        // shell sections
        let mut sec_const = Vec::new();
        let mut sec_mat = Vec::new();
        for (si, s) in self.sections.iter().enumerate() {
            let first = self.shells.iter().position(|e| e.1 == si).unwrap_or(usize::MAX);
            let m = self.material(&s.material)?;
            m.validate()?;
            if matches!(m.model, crate::material::MaterialModel::ElasticFluid { .. }) {
                return Err(FeError::BadSection {
                    element: first,
                    why: format!("material `{}` is a fluid; shells need a solid", m.name),
                });
            }
            if !(s.thickness > 0.0 && s.thickness.is_finite()) {
                return Err(FeError::BadSection {
                    element: first,
                    why: format!("thickness {} must be > 0", s.thickness),
                });
            }
            if !(1..=MAX_IP).contains(&s.integration_points) {
                return Err(FeError::BadSection {
                    element: first,
                    why: format!("{} integration points (1..={MAX_IP})", s.integration_points),
                });
            }
            sec_const.push(ShellConst::new(s.thickness, s.integration_points, &m, s.hourglass));
            sec_mat.push(mat_index(m));
        }
        let mut hex_const = Vec::new();
        for (hi, (name, hg)) in self.solid_materials.iter().enumerate() {
            let first = self.hexes.iter().position(|e| e.1 == hi).unwrap_or(usize::MAX);
            let m = self.material(name).map_err(|e| match e {
                FeError::UnknownMaterial { name, known } => {
                    FeError::UnknownMaterial { name: format!("{name} (hex {first})"), known }
                }
                e => e,
            })?;
            m.validate()?;
            hex_const.push(HexConst::new(&m, *hg));
            mat_index(m);
        }
        let mut used = vec![false; nn];
        let mut added_mass = 0.0;
        let mut shell_dt_scale = Vec::with_capacity(self.shells.len());
        let mut hex_dt_scale = Vec::with_capacity(self.hexes.len());
        let mut mass = vec![0.0; nn];
        let mut inertia = vec![0.0; nn];
        let ns = self.shells.len();
        let mut shell_nodes = Vec::with_capacity(ns);
        let mut shell_sec = Vec::with_capacity(ns);
        for (e, (nd, s)) in self.shells.iter().enumerate() {
            if *s >= sec_const.len() {
                return Err(FeError::BadSection { element: e, why: format!("section {s} does not exist") });
            }
            for &n in nd {
                if n >= nn {
                    return Err(FeError::NoSuchNode { element: e, node: n, n_nodes: nn });
                }
            }
            let x = [self.nodes[nd[0]], self.nodes[nd[1]], self.nodes[nd[2]], self.nodes[nd[3]]];
            let g = shell::quad_geom(&x).ok_or_else(|| FeError::BadElement {
                element: e,
                why: "shell with zero area, a repeated node, non-convex or bow-tie corners".into(),
            })?;
            let sc = &sec_const[*s];
            let tri = nd[2] == nd[3];
            if tri != g.tri || (tri && (nd[0] == nd[1] || nd[1] == nd[2] || nd[0] == nd[2])) {
                return Err(FeError::BadElement {
                    element: e,
                    why: "repeated nodes (a triangle repeats only its last node)".into(),
                });
            }
            let nodes_distinct: &[usize] = if tri { &nd[..3] } else { &nd[..] };
            let mut mn = sc.rho * sc.t * g.area / nodes_distinct.len() as f64;
            // mass scaling: raise the element's density so that its step reaches the target
            let lmax = (0..4).map(|i| (x[(i + 1) % 4] - x[i]).length()).fold(0.0, f64::max);
            let dte = if tri { 2.0 } else { 1.0 } * g.area / lmax / sc.c_wave;
            let mut scale = 1.0;
            if let Some(target) = self.mass_scaling {
                if dte < target {
                    scale = (target / dte).powi(2);
                    added_mass += (scale - 1.0) * mn * nodes_distinct.len() as f64;
                    mn *= scale;
                }
            }
            shell_dt_scale.push(scale.sqrt());
            for &n in nodes_distinct {
                used[n] = true;
                mass[n] += mn;
                // scaled rotary inertia (BL&T 1984 Sec. 5: rotary inertia scaled so that
                // the translational modes govern the stable step)
                inertia[n] += mn * (sc.t * sc.t / 12.0 + g.area / 8.0);
            }
            shell_nodes.push([nd[0] as u32, nd[1] as u32, nd[2] as u32, nd[3] as u32]);
            shell_sec.push(*s as u16);
        }
        let nh = self.hexes.len();
        let mut hex_nodes = Vec::with_capacity(nh);
        let mut hex_sec = Vec::with_capacity(nh);
        for (e, (nd, s)) in self.hexes.iter().enumerate() {
            let id = ns + e;
            if *s >= hex_const.len() {
                return Err(FeError::BadSection { element: id, why: format!("solid section {s} does not exist") });
            }
            for &n in nd {
                if n >= nn {
                    return Err(FeError::NoSuchNode { element: id, node: n, n_nodes: nn });
                }
            }
            let x: [DVec3; 8] = std::array::from_fn(|i| self.nodes[nd[i]]);
            let vol = hex::check_initial(&x).map_err(|why| FeError::BadElement { element: id, why: why.into() })?;
            let mut mn = hex_const[*s].rho * vol / 8.0;
            let mut amax: f64 = 0.0;
            for fc in hex::FACES {
                amax = amax.max(0.5 * (x[fc[2]] - x[fc[0]]).cross(x[fc[3]] - x[fc[1]]).length());
            }
            let dte = vol / amax / hex_const[*s].c_wave;
            let mut scale = 1.0;
            if let Some(target) = self.mass_scaling {
                if dte < target {
                    scale = (target / dte).powi(2);
                    added_mass += (scale - 1.0) * mn * 8.0;
                    mn *= scale;
                }
            }
            hex_dt_scale.push(scale.sqrt());
            for &n in nd {
                used[n] = true;
                mass[n] += mn;
            }
            hex_nodes.push(std::array::from_fn(|i| nd[i] as u32));
            hex_sec.push(*s as u16);
        }
        for &(n, m, j) in &self.point_masses {
            if n >= nn {
                return Err(FeError::BadNode { node: n, why: "point mass on a node that does not exist".into() });
            }
            if !(m >= 0.0 && j >= 0.0) {
                return Err(FeError::BadNode { node: n, why: "negative point mass or inertia".into() });
            }
            mass[n] += m;
            inertia[n] += j;
            if m > 0.0 {
                used[n] = true;
            }
        }
        // rigid bodies
        let mut rigid_of = vec![NONE; nn];
        let mut rigid = Vec::new();
        for (bi, r) in self.rigids.iter().enumerate() {
            if r.nodes.is_empty() {
                return Err(FeError::BadNode { node: usize::MAX, why: format!("rigid body {bi} has no nodes") });
            }
            for &n in &r.nodes {
                if n >= nn {
                    return Err(FeError::BadNode { node: n, why: format!("rigid body {bi}: no such node") });
                }
                if rigid_of[n] != NONE {
                    return Err(FeError::BadNode { node: n, why: format!("in rigid bodies {} and {bi}", rigid_of[n]) });
                }
                rigid_of[n] = bi as u32;
                used[n] = true;
            }
            let mtot: f64 = r.mass.unwrap_or_else(|| r.nodes.iter().map(|&n| mass[n]).sum());
            if !(mtot > 0.0) {
                return Err(FeError::BadNode { node: r.nodes[0], why: format!("rigid body {bi} has no mass") });
            }
            let centre = match r.centre {
                Some(c) => DVec3::from_array(c),
                None => {
                    let ms: f64 = r.nodes.iter().map(|&n| mass[n]).sum();
                    if ms > 0.0 {
                        r.nodes.iter().map(|&n| self.nodes[n] * mass[n]).fold(DVec3::ZERO, |a, b| a + b) / ms
                    } else {
                        r.nodes.iter().map(|&n| self.nodes[n]).fold(DVec3::ZERO, |a, b| a + b) / r.nodes.len() as f64
                    }
                }
            };
            let inertia0 = match r.inertia {
                Some(t) => DMat3::from_cols_array_2d(&t).transpose(),
                None => {
                    let mut t = DMat3::ZERO;
                    for &n in &r.nodes {
                        let d = self.nodes[n] - centre;
                        t += (DMat3::IDENTITY * d.length_squared() - DMat3::from_cols(d * d.x, d * d.y, d * d.z))
                            * mass[n]
                            + DMat3::IDENTITY * inertia[n];
                    }
                    t
                }
            };
            if !(inertia0.determinant() > 0.0) {
                return Err(FeError::BadNode {
                    node: r.nodes[0],
                    why: format!("rigid body {bi}: singular inertia tensor (give `inertia`)"),
                });
            }
            let nodes = r.nodes.iter().map(|&n| n as u32).collect();
            rigid.push(RigidBody::<Space3>::new(nodes, mtot, centre, inertia0, DMat3::IDENTITY, &self.nodes));
        }
        let mut rigid_faces = Vec::with_capacity(self.rigid_faces.len());
        for &(bi, f) in &self.rigid_faces {
            integrator::check_rigid_facet(bi, &f, &rigid_of, rigid.len())?;
            if f[0] == f[1] || f[1] == f[2] || f[0] == f[2] || f[3] == f[0] || (f[3] == f[1] && f[3] != f[2]) {
                return Err(FeError::BadNode { node: f[0], why: format!("rigid face {f:?}: repeated nodes") });
            }
            rigid_faces.push(f.map(|n| n as u32));
        }
        // discrete elements
        let n_el0 = ns + nh;
        let mut spring_nodes = Vec::new();
        let mut spring_kc = Vec::new();
        let mut spring_l0 = Vec::new();
        for (i, sp) in self.springs.iter().enumerate() {
            for &n in &sp.nodes {
                if n >= nn {
                    return Err(FeError::NoSuchNode { element: n_el0 + i, node: n, n_nodes: nn });
                }
            }
            if !(sp.stiffness >= 0.0 && sp.damping >= 0.0) || sp.nodes[0] == sp.nodes[1] {
                return Err(FeError::BadElement {
                    element: n_el0 + i,
                    why: "spring needs two nodes, k >= 0, c >= 0".into(),
                });
            }
            let l0 = (self.nodes[sp.nodes[1]] - self.nodes[sp.nodes[0]]).length();
            if !(l0 > 0.0) {
                return Err(FeError::BadElement {
                    element: n_el0 + i,
                    why: "spring of zero length (use a link)".into(),
                });
            }
            spring_nodes.push([sp.nodes[0] as u32, sp.nodes[1] as u32]);
            spring_kc.push([sp.stiffness, sp.damping]);
            spring_l0.push(l0);
        }
        let mut links = Vec::new();
        for (i, l) in self.links.iter().enumerate() {
            let id = n_el0 + self.springs.len() + i;
            for &n in &l.nodes {
                if n >= nn {
                    return Err(FeError::NoSuchNode { element: id, node: n, n_nodes: nn });
                }
            }
            let all = [l.stiffness, l.rotational_stiffness, l.damping, l.rotational_damping];
            if all.iter().flatten().any(|v| !(*v >= 0.0)) || l.nodes[0] == l.nodes[1] {
                return Err(FeError::BadElement {
                    element: id,
                    why: "link needs two nodes and non-negative constants".into(),
                });
            }
            links.push(Link {
                nodes: [l.nodes[0] as u32, l.nodes[1] as u32],
                k: DVec3::from_array(l.stiffness),
                kr: DVec3::from_array(l.rotational_stiffness),
                c: DVec3::from_array(l.damping),
                cr: DVec3::from_array(l.rotational_damping),
                f: DVec3::ZERO,
                m: DVec3::ZERO,
            });
        }
        let mut beam_const = Vec::new();
        for (si, bs) in self.beam_sections.iter().enumerate() {
            let first = self
                .beams
                .iter()
                .position(|b| b.1 == si)
                .map(|i| n_el0 + self.springs.len() + self.links.len() + i)
                .unwrap_or(usize::MAX);
            let m = self.material(&bs.material)?;
            m.validate()?;
            if m.model != crate::material::MaterialModel::Elastic {
                return Err(FeError::BadSection {
                    element: first,
                    why: format!("3D beams are elastic; material `{}` is not", m.name),
                });
            }
            if [bs.area, bs.i2, bs.i3, bs.j, bs.shear_factor].iter().any(|v| !(*v > 0.0)) {
                return Err(FeError::BadSection {
                    element: first,
                    why: "beam area, i2, i3, j and shear_factor must be > 0".into(),
                });
            }
            beam_const.push(Beam3Const {
                ea: m.young * bs.area,
                gas: bs.shear_factor * m.shear_modulus() * bs.area,
                gj: m.shear_modulus() * bs.j,
                ei2: m.young * bs.i2,
                ei3: m.young * bs.i3,
                rho_a: m.density * bs.area,
                rho_i: m.density * (bs.i2 + bs.i3),
                c: m.bar_wave_speed(),
            });
        }
        let mut beam_nodes = Vec::new();
        let mut beam_sec = Vec::new();
        let mut beam_e2 = Vec::new();
        for (i, (nd, si, o)) in self.beams.iter().enumerate() {
            let id = n_el0 + self.springs.len() + self.links.len() + i;
            for &n in nd {
                if n >= nn {
                    return Err(FeError::NoSuchNode { element: id, node: n, n_nodes: nn });
                }
            }
            if *si >= beam_const.len() {
                return Err(FeError::BadSection { element: id, why: format!("beam section {si} does not exist") });
            }
            let d = self.nodes[nd[1]] - self.nodes[nd[0]];
            let l = d.length();
            if !(l > 0.0) {
                return Err(FeError::BadElement { element: id, why: "beam of zero length".into() });
            }
            let e1 = d / l;
            let p = *o - e1 * o.dot(e1);
            if !(p.length() > 1e-6 * o.length()) {
                return Err(FeError::BadElement { element: id, why: "beam orientation vector along the beam".into() });
            }
            let bc = &beam_const[*si];
            for &n in nd {
                used[n] = true;
                mass[n] += 0.5 * bc.rho_a * l;
                inertia[n] += 0.5 * l * (bc.rho_i.max(bc.rho_a * l * l / 8.0));
            }
            beam_nodes.push([nd[0] as u32, nd[1] as u32]);
            beam_sec.push(*si as u16);
            beam_e2.push(p.normalize());
        }
        for body in &rigid {
            integrator::rigid_shares(&body.nodes, body.mass, &mut mass);
        }
        if let Some(n) = (0..nn).find(|&n| !used[n] || (rigid_of[n] == NONE && !(mass[n] > 0.0))) {
            return Err(FeError::UnusedNode { node: n });
        }
        // nodes with only solids carry no rotary inertia: fix their rotations
        let mut fixed = vec![0u8; nn];
        for n in 0..nn {
            if inertia[n] == 0.0 {
                fixed[n] |= dof::ROT;
                inertia[n] = 1.0;
            }
        }
        let mut model = Model {
            nodal: Nodal::new(self.nodes, (mass, inertia, fixed), rigid, rigid_of),
            f_load: vec![DVec3::ZERO; nn],
            materials,
            shells: Shells::new((sec_const, sec_mat), shell_nodes, shell_sec, shell_dt_scale),
            hexes: Hexes::new(hex_const, hex_nodes, hex_sec, hex_dt_scale),
            springs: Springs { e: vec![0.0; spring_nodes.len()], nodes: spring_nodes, kc: spring_kc, l0: spring_l0 },
            links,
            beams: Beams {
                res: vec![[0.0; 6]; beam_nodes.len()],
                consts: beam_const,
                nodes: beam_nodes,
                sec: beam_sec,
                e2: beam_e2,
            },
            added_mass,
            mass_scaling: self.mass_scaling,
            rigid_faces,
        };
        model.element_pass()?;
        Ok(model)
    }
}

/// An explicit FE model in 3D: nodes with 3 translations and 3 rotations.
///
/// The time loop (central differences, the same clock as a leap-frog fluid):
///
/// ```text
/// model.clear_forces();              // external nodal forces of the step
/// model.add_force(node, f);          // e.g. contact, for every loaded node
/// let dt = safety * model.stable_dt();
/// model.step(dt)?;                   // internal forces at x(n), v(n+1/2), x(n+1)
/// ```
///
/// Velocities returned by [`Model::velocity`] are the half-step values
/// v(n+1/2) of the last step; positions are x(n+1).
#[derive(Clone, Debug)]
pub struct Model {
    nodal: Nodal<Space3>,
    /// Pressure loads of the last element pass, by node.
    f_load: Vec<DVec3>,
    materials: Vec<Material>,
    shells: Shells,
    hexes: Hexes,
    springs: Springs,
    links: Vec<Link>,
    beams: Beams,
    added_mass: f64,
    mass_scaling: Option<f64>,
    rigid_faces: Vec<[u32; 4]>,
}

impl Model {
    nodal_methods!(DVec3, DVec3);
    /// Number of shells.
    pub fn n_shells(&self) -> usize {
        self.shells.nodes.len()
    }
    /// Number of hexahedra (their element ids follow the shells').
    pub fn n_hexes(&self) -> usize {
        self.hexes.nodes.len()
    }
    /// Symmetry plane through a node, normal to global axis `axis` (0 x, 1 y, 2 z):
    /// fixes the normal translation and the two in-plane rotations.
    pub fn fix_symmetry(&mut self, node: usize, axis: usize) {
        let mask = match axis {
            0 => dof::X | dof::RY | dof::RZ,
            1 => dof::Y | dof::RX | dof::RZ,
            _ => dof::Z | dof::RX | dof::RY,
        };
        self.fix(node, mask);
    }
    /// Uniform pressure on a shell (positive pushes against its normal `r31 x r42`).
    pub fn set_pressure(&mut self, shell: usize, p: f64) {
        self.shells.pressure[shell] = p;
    }
    /// Same pressure on all shells.
    pub fn set_pressure_all(&mut self, p: f64) {
        self.shells.pressure.iter_mut().for_each(|x| *x = p);
    }
    /// Mass added by mass scaling (kg; 0 when off).
    pub fn added_mass(&self) -> f64 {
        self.added_mass
    }
    /// The mass-scaling target step, if on.
    pub fn mass_scaling(&self) -> Option<f64> {
        self.mass_scaling
    }
    /// Number of 3D beams.
    pub fn n_beams(&self) -> usize {
        self.beams.nodes.len()
    }
    /// Section forces of 3D beam b, local frame: [N, V2, V3, T, M2, M3] (N, N m): what a
    /// load cell modelled as a beam measures.
    pub fn beam_forces(&self, b: usize) -> [f64; 6] {
        self.beams.res[b]
    }
    /// Nodes of 3D beam b.
    pub fn beam_nodes_of(&self, b: usize) -> [usize; 2] {
        self.beams.nodes[b].map(|n| n as usize)
    }
    /// Local frame [e1, e2, e3] of 3D beam b at the current configuration.
    pub fn beam_frame(&self, b: usize) -> [DVec3; 3] {
        let [a, c] = self.beams.nodes[b].map(|n| n as usize);
        let e1 = (self.nodal.x[c] - self.nodal.x[a]).normalize();
        let e2 = self.beams.e2[b];
        [e1, e2, e1.cross(e2)]
    }
    /// Centre, rotation (body to global), velocity and angular velocity of rigid body b.
    pub fn rigid_body_state(&self, b: usize) -> (DVec3, DMat3, DVec3, DVec3) {
        let r = &self.nodal.rigid[b];
        (r.centre, r.rot, r.v, r.w)
    }
    /// Nodes of shell e.
    pub fn shell_nodes(&self, e: usize) -> [usize; 4] {
        self.shells.nodes[e].map(|n| n as usize)
    }
    /// Nodes of hex h (0-based among hexes).
    pub fn hex_nodes(&self, h: usize) -> [usize; 8] {
        self.hexes.nodes[h].map(|n| n as usize)
    }
    /// Through-thickness points of shell e.
    pub fn shell_integration_points(&self, e: usize) -> usize {
        self.shells.consts[self.shells.sec[e] as usize].nip
    }
    /// Stress [s_xx, s_yy, s_xy] (local frame) at thickness point k of shell e.
    pub fn shell_stress(&self, e: usize, k: usize) -> [f64; 3] {
        self.shells.sig[e * MAX_IP + k]
    }
    /// Co-rotational frame [e1, e2, e3] of shell e at the current configuration
    /// (the frame its stresses are stored in); `None` if degenerate.
    pub fn shell_frame(&self, e: usize) -> Option<[DVec3; 3]> {
        let x = self.shell_nodes(e).map(|n| self.nodal.x[n]);
        shell::quad_geom(&x).map(|g| g.e)
    }
    /// Strain [e_xx, e_yy, g_xy] (engineering shear, element frame) at depth z of shell
    /// e: what a strain gauge bonded at z reads (z = +-t/2: the outer and inner
    /// surfaces). Accumulated co-rotational increments (logarithmic-like strain).
    pub fn shell_strain(&self, e: usize, z: f64) -> [f64; 3] {
        let s = self.shells.strain[e];
        [s[0] + z * s[3], s[1] + z * s[4], s[2] + z * s[5]]
    }
    /// Thickness of shell e.
    pub fn shell_thickness(&self, e: usize) -> f64 {
        self.shells.consts[self.shells.sec[e] as usize].t
    }
    /// Hourglass generalised stresses of shell e.
    pub fn shell_hourglass(&self, e: usize) -> [f64; 5] {
        self.shells.hg[e]
    }
    /// Transverse shear stresses [t_xz, t_yz] of shell e.
    pub fn shell_transverse_shear(&self, e: usize) -> [f64; 2] {
        self.shells.tau[e]
    }
    /// Equivalent plastic strain at thickness point k of shell e.
    pub fn shell_plastic_strain(&self, e: usize, k: usize) -> f64 {
        self.shells.ep[e * MAX_IP + k]
    }
    /// Thickness coordinate (m, from the mid-surface) of point k of shell e.
    pub fn shell_point_z(&self, e: usize, k: usize) -> f64 {
        self.shells.consts[self.shells.sec[e] as usize].z[k]
    }
    /// Cauchy stress [xx, yy, zz, xy, yz, zx] of hex h.
    pub fn hex_stress(&self, h: usize) -> [f64; 6] {
        self.hexes.sig[h]
    }
    /// Before the first step, set every hex to the hydrostatic pressure rho g (level - z)
    /// at its centre, rho its material's density, gravity g [m/s^2] along -z and a free
    /// surface at z = `level` [m]: an elastic-fluid block of far-field water under gravity
    /// then starts in equilibrium instead of settling (the initial strain energy is not
    /// counted in the energies). The internal forces of that stress are evaluated at
    /// once, since the first step takes them as they stand (zero for an unstressed model).
    pub fn set_hydrostatic_stress(&mut self, level: f64, g: f64) -> Result<(), FeError> {
        assert!(!self.nodal.clock.started, "an initial stress is set before the first step");
        for h in 0..self.n_hexes() {
            let zc = self.hexes.nodes[h].iter().map(|&i| self.nodal.x[i as usize].z).sum::<f64>() / 8.0;
            let p = self.hexes.consts[self.hexes.sec[h] as usize].rho * g * (level - zc);
            self.hexes.sig[h] = [-p, -p, -p, 0.0, 0.0, 0.0];
        }
        // dt_prev is 0 before the first step: no strain increment, forces only
        self.element_pass()
    }
    /// Outer faces for contact: every shell (its 4 nodes, normal `r31 x r42`; a
    /// mid-surface), every hex face not shared by two hexes and every rigid-body face
    /// ([`ModelBuilder::add_rigid_face`]), the last two with nodes ordered so that the
    /// normal points out of the solid; in this order. Half thicknesses:
    /// [`Model::outer_faces_half_thickness`].
    pub fn outer_faces(&self) -> Vec<[usize; 4]> {
        let mut out: Vec<[usize; 4]> = (0..self.n_shells()).map(|e| self.shell_nodes(e)).collect();
        out.extend(hex::boundary_faces(&self.hexes.nodes));
        out.extend(self.rigid_faces.iter().map(|f| f.map(|n| n as usize)));
        out
    }
    /// Half thickness of each face of [`Model::outer_faces`], same order: half the
    /// shell thickness for shells, 0 for hex and rigid-body faces.
    pub fn outer_faces_half_thickness(&self) -> Vec<f64> {
        let mut out: Vec<f64> = (0..self.n_shells()).map(|e| 0.5 * self.shell_thickness(e)).collect();
        out.resize(self.outer_faces().len(), 0.0);
        out
    }
    /// Materials in use.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// Only the element pass: stress update with the stored velocities over `dt` and
    /// internal forces at the current positions (no time integration). For
    /// benchmarks and for drivers that need the forces without advancing; calling it
    /// between steps counts the increment twice in the stress and energies.
    pub fn update_internal_forces(&mut self, dt: f64) -> Result<(), FeError> {
        self.nodal.clock.dt_prev = dt;
        self.element_pass()
    }

    /// Element force evaluation for reference solves: (linear) element stiffness
    /// columns by probing the kernel with unit velocities over a unit step from the
    /// current state, at the current geometry. Returns the 24x24 matrix of shell e
    /// (DOF order: node-major, [ux, uy, uz, rx, ry, rz]).
    pub(crate) fn shell_stiffness(&self, e: usize) -> [[f64; 24]; 24] {
        let nd = self.shells.nodes[e];
        let s = self.shells.sec[e] as usize;
        let sc = &self.shells.consts[s];
        let mat = &self.materials[self.shells.mats[s]];
        let x = nd.map(|n| self.nodal.x[n as usize]);
        let mut k = [[0.0; 24]; 24];
        // probe with a tiny rate over a unit step on the fixed current geometry: the
        // response is then exactly linear in the rate (elastic range)
        let g = shell::quad_geom(&x).expect("valid element");
        let eps = 1e-10;
        for j in 0..24 {
            let mut v = [DVec3::ZERO; 4];
            let mut w = [DVec3::ZERO; 4];
            let (node, d) = (j / 6, j % 6);
            if d < 3 {
                v[node][d] = eps;
            } else {
                w[node][d - 3] = eps;
            }
            let mut sig = [[0.0; 3]; MAX_IP];
            let mut ep = [0.0; MAX_IP];
            let mut tau = [0.0; 2];
            let mut hg = [0.0; 5];
            let st = ShellStateMut {
                sig: &mut sig,
                ep: &mut ep,
                tau: &mut tau,
                hg: &mut hg,
                strain: &mut [0.0; 6],
                dg: &mut [0.0; MAX_IP],
            };
            let mut sc1 = sc.clone();
            if let Hourglass::Viscous(_) = sc1.hg {
                sc1.hg = Hourglass::Stiffness(0.0);
            }
            let out = shell::bt_core(&x, &g, Some(&g), &v, &w, 1.0, &sc1, mat, st);
            for i in 0..4 {
                for c in 0..3 {
                    k[6 * i + c][j] = out.f[i][c] / eps;
                    k[6 * i + 3 + c][j] = out.m[i][c] / eps;
                }
            }
        }
        k
    }

    /// 3D beam 12x12 stiffness (node-major [u, theta]) at the current geometry, probed
    /// with tiny rates over a unit step from zero resultants.
    pub(crate) fn beam_stiffness(&self, b: usize) -> [[f64; 12]; 12] {
        let [a, c] = self.beams.nodes[b].map(|n| n as usize);
        let bc = &self.beams.consts[self.beams.sec[b] as usize];
        let x = [self.nodal.x[a], self.nodal.x[c]];
        let mut k = [[0.0; 12]; 12];
        let eps = 1e-13;
        for j in 0..12 {
            let mut v = [DVec3::ZERO; 2];
            let mut w = [DVec3::ZERO; 2];
            let (node, d) = (j / 6, j % 6);
            if d < 3 {
                v[node][d] = eps;
            } else {
                w[node][d - 3] = eps;
            }
            let xs = [x[0] + v[0] * 0.5, x[1] + v[1] * 0.5];
            let mut e2 = self.beams.e2[b];
            let mut res = [0.0; 6];
            let out = beam3d::beam3d(xs, v, w, 1.0, &mut e2, bc, &mut res).expect("valid beam");
            for i in 0..2 {
                for cc in 0..3 {
                    k[6 * i + cc][j] = out.f[i][cc] / eps;
                    k[6 * i + 3 + cc][j] = out.m[i][cc] / eps;
                }
            }
        }
        k
    }

    /// Springs and links as (node a, node b, 6x6 block K acting on [u, theta] of b - a).
    pub(crate) fn discrete_stiffness(&self) -> Vec<(usize, usize, [[f64; 6]; 6])> {
        let mut out = Vec::new();
        for e in 0..self.springs.nodes.len() {
            let [a, b] = self.springs.nodes[e].map(|n| n as usize);
            let d = (self.nodal.x[b] - self.nodal.x[a]).normalize();
            let k = self.springs.kc[e][0];
            let mut m = [[0.0; 6]; 6];
            for i in 0..3 {
                for j in 0..3 {
                    m[i][j] = k * d[i] * d[j];
                }
            }
            out.push((a, b, m));
        }
        for l in &self.links {
            let [a, b] = l.nodes.map(|n| n as usize);
            let mut m = [[0.0; 6]; 6];
            for i in 0..3 {
                m[i][i] = l.k[i];
                m[i + 3][i + 3] = l.kr[i];
            }
            out.push((a, b, m));
        }
        out
    }

    /// Hex 24x24 stiffness (translations only), probed like [`Model::shell_stiffness`].
    pub(crate) fn hex_stiffness(&self, h: usize) -> [[f64; 24]; 24] {
        let nd = self.hexes.nodes[h];
        let hc = &self.hexes.consts[self.hexes.sec[h] as usize];
        let x = nd.map(|n| self.nodal.x[n as usize]);
        let mut k = [[0.0; 24]; 24];
        // a tiny rate: the geometry change (x + eps/2 at the mid-step) is then below
        // round-off relative to the element size, the response exactly linear
        let eps = 1e-13;
        let mut hc1 = hc.clone();
        if let Hourglass::Viscous(_) = hc1.hg {
            hc1.hg = Hourglass::Stiffness(0.0);
        }
        for j in 0..24 {
            let mut v = [DVec3::ZERO; 8];
            v[j / 3][j % 3] = eps;
            let xs: [DVec3; 8] = std::array::from_fn(|i| x[i] + v[i]);
            let mut sig = [0.0; 6];
            let mut hg = [0.0; 12];
            let out = hex::hex8(&xs, &v, 1.0, &hc1, &mut sig, &mut hg).expect("valid element");
            for i in 0..8 {
                for c in 0..3 {
                    k[3 * i + c][j] = out.f[i][c] / eps;
                }
            }
        }
        k
    }

    /// Shell pressures.
    pub(crate) fn pressures(&self) -> &[f64] {
        &self.shells.pressure
    }
}

impl Explicit for Model {
    type S = Space3;
    fn nodal(&mut self) -> &mut Nodal<Space3> {
        &mut self.nodal
    }
    /// Internal forces of every element at the current configuration; updates the
    /// element state with the strain increments of the last step (`dt_prev`).
    fn element_pass(&mut self) -> Result<(), FeError> {
        let dt = self.nodal.clock.dt_prev;
        self.nodal.clear_internal();
        self.f_load.fill(DVec3::ZERO);
        let mut p = Pass::default();
        let nodal = &mut self.nodal;
        self.shells.pass(nodal, &mut self.f_load, &self.materials, dt, &mut p)?;
        let mut first = self.shells.nodes.len();
        self.hexes.pass(nodal, dt, first, &mut p)?;
        first += self.hexes.nodes.len();
        self.springs.pass(nodal, dt, first, &mut p);
        first += self.springs.nodes.len();
        links_pass(&mut self.links, nodal, dt, first, &mut p);
        self.beams.pass(nodal, dt, first + self.links.len(), &mut p)?;
        nodal.clock.book(p);
        Ok(())
    }
    fn advance(&mut self, c: &StepCoef) -> Sums {
        let f_load = &self.f_load;
        self.nodal.advance(c, |f_ext, i| f_ext[i] + f_load[i])
    }
}
