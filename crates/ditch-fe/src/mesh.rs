//! Structured mesh generators: shell plates, hex boxes, rigid boxes (3D) and rigid
//! rectangles (2D) whose surfaces are contact facets.

use std::collections::HashMap;

use ditch_math::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

use crate::discrete::RigidBodySpec;
use crate::error::FeError;
use crate::frame2d::Frame2dBuilder;
use crate::hex::FACES;
use crate::model::{ModelBuilder, ShellSection};
use crate::shell::Hourglass;

/// A flat rectangular plate of `nx` x `ny` quads in the x-y plane (normal +z),
/// corner at `origin`. Node (i, j) has id `j (nx + 1) + i`; element (i, j) has id
/// `j nx + i`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlateMesh {
    /// Elements along x.
    pub nx: usize,
    /// Elements along y.
    pub ny: usize,
    /// Side along x (m).
    pub lx: f64,
    /// Side along y (m).
    pub ly: f64,
    /// Corner (m).
    #[serde(default)]
    pub origin: [f64; 3],
}

impl Default for PlateMesh {
    fn default() -> Self {
        Self { nx: 8, ny: 8, lx: 1.0, ly: 1.0, origin: [0.0; 3] }
    }
}

impl PlateMesh {
    /// Id of node (i, j).
    pub fn node(&self, i: usize, j: usize) -> usize {
        j * (self.nx + 1) + i
    }
    /// Position of node (i, j).
    pub fn position(&self, i: usize, j: usize) -> DVec3 {
        DVec3::from_array(self.origin)
            + DVec3::new(self.lx * i as f64 / self.nx as f64, self.ly * j as f64 / self.ny as f64, 0.0)
    }
    /// Node count.
    pub fn n_nodes(&self) -> usize {
        (self.nx + 1) * (self.ny + 1)
    }
    /// Nodes on the boundary.
    pub fn edge_nodes(&self) -> Vec<usize> {
        let mut v = Vec::new();
        for j in 0..=self.ny {
            for i in 0..=self.nx {
                if i == 0 || j == 0 || i == self.nx || j == self.ny {
                    v.push(self.node(i, j));
                }
            }
        }
        v
    }
    /// Nodes on the edges x = const (i = 0 or nx).
    pub fn x_edge_nodes(&self) -> Vec<usize> {
        (0..=self.ny).flat_map(|j| [self.node(0, j), self.node(self.nx, j)]).collect()
    }
    /// Nodes on the edges y = const (j = 0 or ny).
    pub fn y_edge_nodes(&self) -> Vec<usize> {
        (0..=self.nx).flat_map(|i| [self.node(i, 0), self.node(i, self.ny)]).collect()
    }
    /// Add the nodes and shells to `b` with the given section; returns the first node id.
    pub fn add_to(&self, b: &mut ModelBuilder, section: usize) -> Result<usize, FeError> {
        self.add_placed(b, section, false, |_, _, p| p)
    }
    /// Add the plate to `b` with node (i, j) at `place(i, j, position(i, j))` (a tilted,
    /// curved or perturbed plate) and, if `triangles`, two 3-node shells per cell
    /// (`[(i, j), (i+1, j), (i+1, j+1)]`, `[(i, j), (i+1, j+1), (i, j+1)]`) instead of one
    /// quad; returns the first node id. Node and element ids as in [`PlateMesh::add_to`]
    /// (triangles: cell (i, j) holds shells `2 (j nx + i)` and the next).
    pub fn add_placed(
        &self,
        b: &mut ModelBuilder,
        section: usize,
        triangles: bool,
        place: impl Fn(usize, usize, DVec3) -> DVec3,
    ) -> Result<usize, FeError> {
        if self.nx == 0 || self.ny == 0 || !(self.lx > 0.0 && self.ly > 0.0) {
            return Err(FeError::Mesh(format!("plate mesh {}x{} of {} x {} m", self.nx, self.ny, self.lx, self.ly)));
        }
        let first = b.n_nodes();
        for j in 0..=self.ny {
            for i in 0..=self.nx {
                b.add_node(place(i, j, self.position(i, j)));
            }
        }
        for j in 0..self.ny {
            for i in 0..self.nx {
                let n = |i, j| first + self.node(i, j);
                if triangles {
                    b.add_triangle([n(i, j), n(i + 1, j), n(i + 1, j + 1)], section);
                    b.add_triangle([n(i, j), n(i + 1, j + 1), n(i, j + 1)], section);
                } else {
                    b.add_shell([n(i, j), n(i + 1, j), n(i + 1, j + 1), n(i, j + 1)], section);
                }
            }
        }
        Ok(first)
    }
    /// A builder holding this plate with one section (default hourglass control).
    pub fn builder(&self, thickness: f64, integration_points: usize, material: &str) -> Result<ModelBuilder, FeError> {
        self.builder_with(ShellSection {
            thickness,
            integration_points,
            material: material.into(),
            hourglass: Hourglass::default(),
        })
    }
    /// A builder holding this plate with the given section.
    pub fn builder_with(&self, section: ShellSection) -> Result<ModelBuilder, FeError> {
        let mut b = ModelBuilder::new();
        let s = b.add_shell_section(section);
        self.add_to(&mut b, s)?;
        Ok(b)
    }
}

/// A box of `nx` x `ny` x `nz` hexahedra, corner at `origin`. Node (i, j, k) has id
/// `(k (ny + 1) + j) (nx + 1) + i`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxMesh {
    /// Elements along x.
    pub nx: usize,
    /// Elements along y.
    pub ny: usize,
    /// Elements along z.
    pub nz: usize,
    /// Sides (m).
    pub size: [f64; 3],
    /// Corner (m).
    #[serde(default)]
    pub origin: [f64; 3],
}

impl BoxMesh {
    /// Id of node (i, j, k).
    pub fn node(&self, i: usize, j: usize, k: usize) -> usize {
        (k * (self.ny + 1) + j) * (self.nx + 1) + i
    }
    /// Add nodes and hexes with the given solid section; returns the first node id.
    pub fn add_to(&self, b: &mut ModelBuilder, section: usize) -> Result<usize, FeError> {
        self.add_placed(b, section, |_, p| p)
    }
    /// [`BoxMesh::add_to`] with node (i, j, k) at `place([i, j, k], p)` instead of its
    /// lattice position p (a distorted box).
    pub fn add_placed(
        &self,
        b: &mut ModelBuilder,
        section: usize,
        place: impl Fn([usize; 3], DVec3) -> DVec3,
    ) -> Result<usize, FeError> {
        if self.nx == 0 || self.ny == 0 || self.nz == 0 || self.size.iter().any(|s| !(*s > 0.0)) {
            return Err(FeError::Mesh(format!("box mesh {}x{}x{} of {:?} m", self.nx, self.ny, self.nz, self.size)));
        }
        let first = b.n_nodes();
        let o = DVec3::from_array(self.origin);
        for k in 0..=self.nz {
            for j in 0..=self.ny {
                for i in 0..=self.nx {
                    let f = DVec3::new(i as f64 / self.nx as f64, j as f64 / self.ny as f64, k as f64 / self.nz as f64);
                    b.add_node(place([i, j, k], o + f * DVec3::from_array(self.size)));
                }
            }
        }
        for k in 0..self.nz {
            for j in 0..self.ny {
                for i in 0..self.nx {
                    let n = |a, bb, c| first + self.node(i + a, j + bb, k + c);
                    b.add_hex(
                        [
                            n(0, 0, 0),
                            n(1, 0, 0),
                            n(1, 1, 0),
                            n(0, 1, 0),
                            n(0, 0, 1),
                            n(1, 0, 1),
                            n(1, 1, 1),
                            n(0, 1, 1),
                        ],
                        section,
                    );
                }
            }
        }
        Ok(first)
    }
}

/// A rigid closed box in 3D: the surface of `nx` x `ny` x `nz` quads per side
/// direction (no elements), one rigid body of total mass `mass`, its faces contact
/// facets with outward normals ([`ModelBuilder::add_rigid_face`]). Corner at
/// `origin`; centre and inertia of a uniform solid box unless `inertia` is given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidBoxMesh {
    /// Quads along x.
    pub nx: usize,
    /// Quads along y.
    pub ny: usize,
    /// Quads along z.
    pub nz: usize,
    /// Sides (m).
    pub size: [f64; 3],
    /// Corner (m).
    #[serde(default)]
    pub origin: [f64; 3],
    /// Total mass (kg).
    pub mass: f64,
    /// Inertia tensor about the centre (kg m^2, row-major); default: uniform solid box.
    #[serde(default)]
    pub inertia: Option<[[f64; 3]; 3]>,
}

impl Default for RigidBoxMesh {
    fn default() -> Self {
        Self { nx: 4, ny: 4, nz: 4, size: [1.0; 3], origin: [0.0; 3], mass: 1.0, inertia: None }
    }
}

impl RigidBoxMesh {
    /// Add the surface nodes, the rigid body and its faces to `b`; returns the body
    /// index and the node ids.
    pub fn add_to(&self, b: &mut ModelBuilder) -> Result<(usize, Vec<usize>), FeError> {
        let n = [self.nx, self.ny, self.nz];
        if n.contains(&0) || self.size.iter().any(|s| !(*s > 0.0)) || !(self.mass > 0.0) {
            return Err(FeError::Mesh(format!("rigid box {n:?} of {:?} m, mass {} kg", self.size, self.mass)));
        }
        let (o, l) = (DVec3::from_array(self.origin), DVec3::from_array(self.size));
        // lattice points on the surface, in lattice order
        let mut id: HashMap<[usize; 3], usize> = HashMap::new();
        let mut nodes = Vec::new();
        for k in 0..=n[2] {
            for j in 0..=n[1] {
                for i in 0..=n[0] {
                    let p = [i, j, k];
                    if (0..3).any(|d| p[d] == 0 || p[d] == n[d]) {
                        let f = DVec3::new(i as f64 / n[0] as f64, j as f64 / n[1] as f64, k as f64 / n[2] as f64);
                        let node = b.add_node(o + f * l);
                        id.insert(p, node);
                        nodes.push(node);
                    }
                }
            }
        }
        let i0 = self.inertia.unwrap_or_else(|| {
            let s = l * l * (self.mass / 12.0);
            [[s.y + s.z, 0.0, 0.0], [0.0, s.x + s.z, 0.0], [0.0, 0.0, s.x + s.y]]
        });
        let body = b.add_rigid_body(RigidBodySpec {
            nodes: nodes.clone(),
            mass: Some(self.mass),
            centre: Some((o + 0.5 * l).to_array()),
            inertia: Some(i0),
        });
        // the boundary faces of the lattice's cells, as hex faces (outward normals);
        // face f of a cell lies on the side (axis, low or high) of SIDES[f]
        const SIDES: [(usize, bool); 6] = [(2, false), (2, true), (1, false), (0, true), (1, true), (0, false)];
        let corner = |c: usize| [(c & 1) ^ ((c >> 1) & 1), (c >> 1) & 1, c >> 2];
        for k in 0..n[2] {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let cell = [i, j, k];
                    for (f, &(axis, high)) in FACES.iter().zip(&SIDES) {
                        if cell[axis] != if high { n[axis] - 1 } else { 0 } {
                            continue;
                        }
                        let q = f.map(|c| {
                            let d = corner(c);
                            id[&[i + d[0], j + d[1], k + d[2]]]
                        });
                        b.add_rigid_face(body, q);
                    }
                }
            }
        }
        Ok((body, nodes))
    }
}

/// A rigid rectangle in 2D (x-z plane): a closed clockwise outline of `nx` segments
/// along x and `nz` along z per side, one rigid body of total mass `mass`, its
/// segments contact facets with outward normals
/// ([`Frame2dBuilder::add_rigid_polyline`]). Corner at `origin`; centre and inertia of
/// a uniform solid rectangle unless `inertia` is given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidRectangleMesh {
    /// Segments along x.
    pub nx: usize,
    /// Segments along z.
    pub nz: usize,
    /// Sides (x, z) (m).
    pub size: [f64; 2],
    /// Lower-left corner (x, z) (m).
    #[serde(default)]
    pub origin: [f64; 2],
    /// Total mass (kg, per unit width in a plate-strip scene).
    pub mass: f64,
    /// Rotational inertia about the centre (kg m^2); default: uniform solid rectangle.
    #[serde(default)]
    pub inertia: Option<f64>,
}

impl Default for RigidRectangleMesh {
    fn default() -> Self {
        Self { nx: 4, nz: 4, size: [1.0; 2], origin: [0.0; 2], mass: 1.0, inertia: None }
    }
}

impl RigidRectangleMesh {
    /// Add the outline nodes, the rigid body and its segments to `b`; returns the body
    /// index and the node ids (clockwise from the upper-left corner).
    pub fn add_to(&self, b: &mut Frame2dBuilder) -> Result<(usize, Vec<usize>), FeError> {
        if self.nx == 0 || self.nz == 0 || self.size.iter().any(|s| !(*s > 0.0)) {
            return Err(FeError::Mesh(format!("rigid rectangle {}x{} of {:?} m", self.nx, self.nz, self.size)));
        }
        let (o, l) = (DVec2::from_array(self.origin), DVec2::from_array(self.size));
        let corners = [o + DVec2::new(0.0, l.y), o + l, o + DVec2::new(l.x, 0.0), o];
        let counts = [self.nx, self.nz, self.nx, self.nz];
        let mut points = Vec::with_capacity(2 * (self.nx + self.nz));
        for s in 0..4 {
            let (a, c) = (corners[s], corners[(s + 1) % 4]);
            points.extend((0..counts[s]).map(|i| a + (c - a) * (i as f64 / counts[s] as f64)));
        }
        b.add_rigid_polyline(&points, true, self.mass, self.inertia)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts() {
        let p = PlateMesh { nx: 3, ny: 2, ..Default::default() };
        assert_eq!(p.n_nodes(), 12);
        assert_eq!(p.edge_nodes().len(), 10);
        let m = p.builder(0.01, 3, "steel").unwrap().build().unwrap();
        assert_eq!(m.n_shells(), 6);
        assert!((m.total_mass() - 7850.0 * 0.01).abs() < 1e-9);
    }

    /// A column of elastic-fluid hexes on rollers, pinned at its foot, under gravity: started
    /// at its hydrostatic stress it stays at rest; started unstressed it sags.
    #[test]
    fn a_hydrostatic_block_starts_in_equilibrium() {
        let sag = |prestress: bool| {
            let mesh = BoxMesh { nx: 1, ny: 1, nz: 10, size: [0.1, 0.1, 0.3], origin: [0.0; 3] };
            let mut b = ModelBuilder::new();
            let s = b.add_solid_section("water", crate::Hourglass::default());
            mesh.add_to(&mut b, s).unwrap();
            let mut m = b.build().unwrap();
            for i in 0..m.n_nodes() {
                m.fix(i, if m.position(i).z < 1e-9 { crate::dof::TRANS } else { crate::dof::X | crate::dof::Y });
            }
            m.set_gravity(DVec3::new(0.0, 0.0, -9.81));
            if prestress {
                m.set_hydrostatic_stress(0.3, 9.81).unwrap();
            }
            m.run_steps(200, 0.9).unwrap();
            (0..m.n_nodes()).map(|i| m.velocity(i).length()).fold(0.0, f64::max)
        };
        let (at_rest, sagging) = (sag(true), sag(false));
        // unstressed, the column's foot wave runs up at about g dz / c = 2e-4 m/s
        assert!(sagging > 5e-5, "{sagging}");
        assert!(at_rest < 1e-9 * sagging, "{at_rest}");
    }
}
