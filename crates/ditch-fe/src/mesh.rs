//! Structured mesh generators.

use ditch_math::DVec3;
use serde::{Deserialize, Serialize};

use crate::error::FeError;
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
        if self.nx == 0 || self.ny == 0 || !(self.lx > 0.0 && self.ly > 0.0) {
            return Err(FeError::Mesh(format!("plate mesh {}x{} of {} x {} m", self.nx, self.ny, self.lx, self.ly)));
        }
        let first = b.n_nodes();
        for j in 0..=self.ny {
            for i in 0..=self.nx {
                b.add_node(self.position(i, j));
            }
        }
        for j in 0..self.ny {
            for i in 0..self.nx {
                let n = |i, j| first + self.node(i, j);
                b.add_shell([n(i, j), n(i + 1, j), n(i + 1, j + 1), n(i, j + 1)], section);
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
        if self.nx == 0 || self.ny == 0 || self.nz == 0 || self.size.iter().any(|s| !(*s > 0.0)) {
            return Err(FeError::Mesh(format!("box mesh {}x{}x{} of {:?} m", self.nx, self.ny, self.nz, self.size)));
        }
        let first = b.n_nodes();
        let o = DVec3::from_array(self.origin);
        for k in 0..=self.nz {
            for j in 0..=self.ny {
                for i in 0..=self.nx {
                    let f = DVec3::new(i as f64 / self.nx as f64, j as f64 / self.ny as f64, k as f64 / self.nz as f64);
                    b.add_node(o + f * DVec3::from_array(self.size));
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
}
