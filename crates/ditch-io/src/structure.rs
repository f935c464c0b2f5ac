//! Finite-element parts in a case file: the schema and the builder of `ditch_fe`
//! structures (2D plate strips and beams, 3D shell plates and Gmsh meshes), with
//! supports selected by a box, initial velocity and probes, and how each part meets the
//! water (sliding contact or a tied interface).

use std::path::Path;

use ditch_driver::{FePart, Interface};
use ditch_fe::RigidBodySpec;
use ditch_fe::mesh::BoxMesh;
use ditch_fe::{
    BeamKind, BeamSection2d, Frame2d, Frame2dBuilder, Hourglass, Material, Model, ModelBuilder, ShellSection, dof,
    dof2, gmsh::GmshMesh, mesh::PlateMesh,
};
use ditch_math::{DVec2, DVec3, Vector};
use serde::Deserialize;

use crate::build::{ALL_SIDES, box_faces, outline, subdivided};
use crate::case::Shape;

/// An FE part.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StructureSpec {
    /// Name used in histories and frames.
    pub name: String,
    /// Mesh and sections.
    pub model: ModelSpec,
    /// Materials beyond the presets (`al2024_t3`, `al2024_t3_elastic`, `steel`, `water`).
    #[serde(default)]
    pub materials: Vec<Material>,
    /// Supports: the DOFs fixed at the nodes inside a box.
    #[serde(default)]
    pub supports: Vec<Support>,
    /// Initial velocity of every node [m/s] (default at rest).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// Concentrated masses, each at the node nearest its point.
    #[serde(default)]
    pub masses: Vec<PointMass>,
    /// Points whose displacement and gauge strains are recorded.
    #[serde(default)]
    pub probes: Vec<ProbeSpec>,
    /// Safety factor on the elements' stable step (default 0.9).
    #[serde(default = "default_safety")]
    pub safety: f64,
    /// How the part meets the water: `Contact` (default, sliding penalty contact with the
    /// case's `contact` numerics) or `Tied(params, distance)`.
    #[serde(default)]
    pub interface: Interface,
    /// Subcycle the structure (sliding contact only): within each scene step it takes its
    /// own stable steps, the contact evaluated at each, instead of setting the scene's
    /// step (default false).
    #[serde(default)]
    pub subcycle: bool,
}

fn default_safety() -> f64 {
    0.9
}
fn default_ip() -> usize {
    5
}
fn one() -> f64 {
    1.0
}

/// Mesh of an FE part.
#[derive(Clone, Debug, Deserialize)]
pub enum ModelSpec {
    /// A rigid body of the given shape (a 2D `Box`, `Plate`, `Wedge` or `Polyline`; a 3D
    /// `Box` or `Plate`), its surface in contact faces of about dx / 2, free to move as
    /// one body under the water's forces and gravity.
    Rigid {
        /// Shape, as for rigid bodies.
        shape: Shape,
        /// Mass [kg] (per unit width in 2D).
        mass: f64,
        /// Rotational inertia about the centre [kg m^2] (2D; default from the mass spread
        /// uniformly over the outline's area, or along an open line).
        #[serde(default)]
        inertia: Option<f64>,
        /// Guided: the body keeps its initial velocity and does not rotate, whatever the
        /// water does (its contact force is still measured).
        #[serde(default)]
        guided: bool,
    },
    /// 2D: a plate strip (per unit width, plane strain across) or a beam along a
    /// polyline in the x-z plane, `elements` per segment.
    Strip {
        /// Polyline [[x, z], ...] [m]; the water side is either (the strip is two-sided).
        points: Vec<Vec<f64>>,
        /// Elements per segment.
        elements: usize,
        /// Thickness [m].
        thickness: f64,
        /// Width [m] (default 1: per unit width).
        #[serde(default = "one")]
        width: f64,
        /// Fibres through the thickness (default 5).
        #[serde(default = "default_ip")]
        integration_points: usize,
        /// Material name.
        material: String,
        /// A beam (uniaxial stress) instead of a plate strip (plane strain across).
        #[serde(default)]
        beam: bool,
    },
    /// 3D: a structured rectangle of Belytschko-Tsay shells in the x-y plane from `origin`.
    Plate {
        /// Elements along x.
        nx: usize,
        /// Elements along y.
        ny: usize,
        /// Side along x [m].
        lx: f64,
        /// Side along y [m].
        ly: f64,
        /// Corner [m].
        origin: [f64; 3],
        /// Shell section.
        section: ShellSection,
    },
    /// 3D: a structured box of 8-node hexahedra of one material (an elastic-fluid block
    /// of far-field water, or a solid).
    Solid {
        /// The box and its divisions.
        mesh: BoxMesh,
        /// Material name.
        material: String,
        /// Start every element at the hydrostatic pressure rho g (level - z) of its centre,
        /// with rho the material's density and a free surface at z = `level` [m], so that a
        /// far-field block under the case's gravity starts in equilibrium (default unstressed).
        #[serde(default)]
        hydrostatic: Option<f64>,
    },
    /// 3D: a Gmsh 4 ASCII mesh (path relative to the case file); quads and triangles
    /// of the named physical groups become shells, hexes become solids.
    Gmsh {
        /// Mesh file.
        file: String,
        /// Shell section of each physical group.
        #[serde(default)]
        shells: Vec<(String, ShellSection)>,
        /// Solid material of each physical group.
        #[serde(default)]
        solids: Vec<(String, String)>,
    },
}

/// DOFs fixed at the nodes inside a box.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Support {
    /// Lower corner of the box [m].
    pub min: Vec<f64>,
    /// Upper corner [m].
    pub max: Vec<f64>,
    /// Which DOFs.
    pub fix: Fix,
    /// Velocity imposed on the fixed translations [m/s] (default 0: held in place); a
    /// support moving at constant speed carries the structure (a guided panel).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
}

/// A concentrated mass (kg; kg/m in 2D) at the node nearest `point`, with no rotary inertia.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointMass {
    /// Point [m].
    pub point: Vec<f64>,
    /// Mass [kg] (per unit width in 2D).
    pub mass: f64,
}

/// A set of DOFs.
#[derive(Clone, Debug, Deserialize)]
pub enum Fix {
    /// Every translation and rotation.
    Clamped,
    /// Every translation, rotations free.
    Pinned,
    /// Listed DOFs: `X`, `Y`, `Z`, `RX`, `RY`, `RZ` (in 2D: `X`, `Z` and `RY`, the rotation in
    /// the x-z plane).
    Dofs(Vec<Dof>),
}

/// One DOF.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[allow(clippy::upper_case_acronyms)]
pub enum Dof {
    /// Translation x.
    X,
    /// Translation y (3D).
    Y,
    /// Translation z.
    Z,
    /// Rotation about x (3D).
    RX,
    /// Rotation about y (the 2D rotation).
    RY,
    /// Rotation about z (3D).
    RZ,
}

/// A recorded point: the nearest node's displacement and the nearest element's gauge
/// strains.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Name used in history headers.
    pub name: String,
    /// Point [m].
    pub point: Vec<f64>,
}

/// What a dimension needs to build FE parts.
pub trait StructureGeometry: Vector {
    /// Build the part `spec`; `dir` is the case file's folder, `face` the contact face
    /// size of rigid outlines [m], `g` the acceleration of gravity [m/s^2] (for initial stress).
    fn fe_part(spec: &StructureSpec, dir: &Path, face: f64, g: f64) -> Result<FePart<Self>, String>;
}

fn in_box<V: Vector>(x: V, s: &Support) -> bool {
    (0..V::DIM).all(|a| x[a] >= s.min[a] - 1e-9 && x[a] <= s.max[a] + 1e-9)
}

fn mask_2d(f: &Fix, name: &str) -> Result<u8, String> {
    Ok(match f {
        Fix::Clamped => dof2::ALL,
        Fix::Pinned => dof2::X | dof2::Z,
        Fix::Dofs(d) => d.iter().try_fold(0, |m, d| {
            Ok::<u8, String>(
                m | match d {
                    Dof::X => dof2::X,
                    Dof::Z => dof2::Z,
                    Dof::RY => dof2::R,
                    other => return Err(format!("structure `{name}`: {other:?} is not a 2D DOF (X, Z, RY)")),
                },
            )
        })?,
    })
}

fn mask_3d(f: &Fix) -> u8 {
    match f {
        Fix::Clamped => dof::ALL,
        Fix::Pinned => dof::TRANS,
        Fix::Dofs(d) => d.iter().fold(0, |m, d| {
            m | match d {
                Dof::X => dof::X,
                Dof::Y => dof::Y,
                Dof::Z => dof::Z,
                Dof::RX => dof::RX,
                Dof::RY => dof::RY,
                Dof::RZ => dof::RZ,
            }
        }),
    }
}

/// Every support must hold at least one node: a box that misses the mesh is a mistake.
fn check_supports<V: Vector>(spec: &StructureSpec, nodes: &[V]) -> Result<(), String> {
    for (k, s) in spec.supports.iter().enumerate() {
        if !nodes.iter().any(|&x| in_box(x, s)) {
            return Err(format!("structure `{}`: support {k} (box {:?}..{:?}) holds no node", spec.name, s.min, s.max));
        }
    }
    Ok(())
}

impl StructureGeometry for DVec2 {
    fn fe_part(spec: &StructureSpec, _dir: &Path, face: f64, _g: f64) -> Result<FePart<Self>, String> {
        let name = &spec.name;
        if let ModelSpec::Rigid { shape, mass, inertia, guided } = &spec.model {
            let corners = outline(name, shape)?;
            let closed = corners.len() > 2 && corners.first() == corners.last();
            let mut pts = subdivided(&corners, face);
            if closed {
                pts.pop();
            }
            let mut b = Frame2dBuilder::new();
            let (body, _) =
                b.add_rigid_polyline(&pts, closed, *mass, *inertia).map_err(|e| format!("structure `{name}`: {e}"))?;
            let mut f = b.build().map_err(|e| format!("structure `{name}`: {e}"))?;
            let v = spec.velocity.as_deref().map_or(DVec2::ZERO, DVec2::from_slice);
            f.set_rigid_velocity(body, v, 0.0);
            if *guided {
                (0..3).for_each(|d| f.prescribe_rigid_velocity(body, d, if d < 2 { v[d] } else { 0.0 }));
            }
            return Ok(finish(spec, FePart::new(name, Box::new(f))));
        }
        let ModelSpec::Strip { points, elements, thickness, width, integration_points, material, beam } = &spec.model
        else {
            return Err(format!("structure `{name}`: a 2D case takes Strip models"));
        };
        let mut b = Frame2dBuilder::new();
        for m in &spec.materials {
            b.add_material(m.clone());
        }
        let sec = b.add_section(BeamSection2d {
            thickness: *thickness,
            width: *width,
            integration_points: *integration_points,
            material: material.clone(),
            kind: if *beam { BeamKind::Beam } else { BeamKind::PlateStrip },
        });
        let corners: Vec<DVec2> = points.iter().map(|p| DVec2::from_slice(p)).collect();
        let mut nodes = vec![corners[0]];
        for w in corners.windows(2) {
            nodes.extend((1..=*elements).map(|k| w[0] + (w[1] - w[0]) * (k as f64 / *elements as f64)));
        }
        for &x in &nodes {
            b.add_node(x);
        }
        for e in 0..nodes.len() - 1 {
            b.add_beam([e, e + 1], sec);
        }
        for m in &spec.masses {
            b.add_point_mass(nearest(&nodes, DVec2::from_slice(&m.point)), m.mass, 0.0);
        }
        let mut f: Frame2d = b.build().map_err(|e| format!("structure `{name}`: {e}"))?;
        check_supports(spec, &nodes)?;
        if let Some(v) = &spec.velocity {
            (0..f.n_nodes()).for_each(|i| f.set_velocity(i, DVec2::from_slice(v)));
        }
        for s in &spec.supports {
            let m = mask_2d(&s.fix, name)?;
            for (i, &x) in nodes.iter().enumerate() {
                if in_box(x, s) {
                    // moving supports: the translations are prescribed, not held
                    let Some(v) = &s.velocity else {
                        f.fix(i, m);
                        continue;
                    };
                    f.fix(i, m & !(dof2::X | dof2::Z));
                    for (a, bit) in [(0, dof2::X), (1, dof2::Z)] {
                        if m & bit != 0 {
                            f.prescribe_velocity(i, a, v[a]).map_err(|e| format!("structure `{name}`: {e}"))?;
                        }
                    }
                }
            }
        }
        Ok(finish(spec, FePart::new(name, Box::new(f))))
    }
}

impl StructureGeometry for DVec3 {
    fn fe_part(spec: &StructureSpec, dir: &Path, face: f64, g: f64) -> Result<FePart<Self>, String> {
        let name = &spec.name;
        let mut b = ModelBuilder::new();
        for m in &spec.materials {
            b.add_material(m.clone());
        }
        let fe = |e: ditch_fe::FeError| format!("structure `{name}`: {e}");
        let mut rigid = None;
        match &spec.model {
            ModelSpec::Plate { nx, ny, lx, ly, origin, section } => {
                let mesh = PlateMesh { nx: *nx, ny: *ny, lx: *lx, ly: *ly, origin: *origin };
                let s = b.add_shell_section(section.clone());
                mesh.add_to(&mut b, s).map_err(fe)?;
            }
            ModelSpec::Gmsh { file, shells, solids } => {
                let path = dir.join(file);
                let mesh = GmshMesh::read(&path).map_err(|e| format!("structure `{name}`: {}: {e}", path.display()))?;
                let group = |g: &str| {
                    mesh.physical(g).ok_or_else(|| format!("structure `{name}`: no physical group `{g}` in {file}"))
                };
                let mut shell_of = Vec::new();
                for (g, sec) in shells {
                    shell_of.push((group(g)?, b.add_shell_section(sec.clone())));
                }
                let mut solid_of = Vec::new();
                for (g, mat) in solids {
                    solid_of.push((group(g)?, b.add_solid_section(mat, Hourglass::default())));
                }
                let find = |v: &[(i32, usize)], p: i32| v.iter().find(|(g, _)| *g == p).map(|(_, s)| *s);
                mesh.add_to(&mut b, |p| find(&shell_of, p), |p| find(&solid_of, p));
            }
            ModelSpec::Solid { mesh, material, .. } => {
                let s = b.add_solid_section(material, Hourglass::default());
                mesh.add_to(&mut b, s).map_err(fe)?;
            }
            ModelSpec::Rigid { shape, mass, guided, .. } => {
                let (lo, hi) = match shape {
                    Shape::Box { min, max } => (DVec3::from_slice(min), DVec3::from_slice(max)),
                    Shape::Plate { centre, width, thickness, depth } => {
                        let c = DVec3::from_slice(centre);
                        let half = DVec3::new(0.5 * width, 0.5 * depth, 0.0);
                        (c - half, c + half + DVec3::Z * *thickness)
                    }
                    _ => return Err(format!("structure `{name}`: a 3D rigid part is a Box or a Plate")),
                };
                let (nodes, tris) = box_faces(lo, hi, face, true, ALL_SIDES);
                let ids: Vec<usize> = nodes.iter().map(|&x| b.add_node(x)).collect();
                let d = hi - lo;
                let i = |a: f64, c: f64| mass * (a * a + c * c) / 12.0;
                let body = b.add_rigid_body(RigidBodySpec {
                    nodes: ids.clone(),
                    mass: Some(*mass),
                    centre: Some((0.5 * (lo + hi)).to_array()),
                    inertia: Some([[i(d.y, d.z), 0.0, 0.0], [0.0, i(d.x, d.z), 0.0], [0.0, 0.0, i(d.x, d.y)]]),
                });
                for t in tris {
                    let [a, bb, c] = t.map(|k| ids[k as usize]);
                    b.add_rigid_face(body, [a, bb, c, c]);
                }
                rigid = Some((body, *guided));
            }
            ModelSpec::Strip { .. } => return Err(format!("structure `{name}`: Strip models are 2D")),
        }
        let nodes: Vec<DVec3> = (0..b.n_nodes()).map(|i| b.node(i)).collect();
        for pm in &spec.masses {
            b.add_point_mass(nearest(&nodes, DVec3::from_slice(&pm.point)), pm.mass, 0.0);
        }
        let mut m: Model = b.build().map_err(fe)?;
        if let ModelSpec::Solid { hydrostatic: Some(level), .. } = &spec.model {
            m.set_hydrostatic_stress(*level, g).map_err(fe)?;
        }
        if let Some((body, guided)) = rigid {
            let v = spec.velocity.as_deref().map_or(DVec3::ZERO, DVec3::from_slice);
            m.set_rigid_velocity(body, v, DVec3::ZERO);
            if guided {
                (0..6).for_each(|d| m.prescribe_rigid_velocity(body, d, if d < 3 { v[d] } else { 0.0 }));
            }
        }
        check_supports(spec, &nodes)?;
        if let (Some(v), None) = (&spec.velocity, rigid) {
            (0..m.n_nodes()).for_each(|i| m.set_velocity(i, DVec3::from_slice(v)));
        }
        for s in &spec.supports {
            let mask = mask_3d(&s.fix);
            for (i, &x) in nodes.iter().enumerate() {
                if in_box(x, s) {
                    let Some(v) = &s.velocity else {
                        m.fix(i, mask);
                        continue;
                    };
                    m.fix(i, mask & !dof::TRANS);
                    for (a, bit) in [(0, dof::X), (1, dof::Y), (2, dof::Z)] {
                        if mask & bit != 0 {
                            m.prescribe_velocity(i, a, v[a]).map_err(fe)?;
                        }
                    }
                }
            }
        }
        Ok(finish(spec, FePart::new(name, Box::new(m))))
    }
}

fn nearest<V: Vector>(nodes: &[V], x: V) -> usize {
    let d2 = |k: &usize| (nodes[*k] - x).norm2();
    (0..nodes.len()).min_by(|a, b| d2(a).total_cmp(&d2(b))).unwrap_or(0)
}

fn finish<V: Vector>(spec: &StructureSpec, mut part: FePart<V>) -> FePart<V> {
    part.safety = spec.safety;
    part.interface = spec.interface;
    part.subcycle = spec.subcycle;
    for p in &spec.probes {
        part.add_probe(&p.name, V::from_slice(&p.point));
    }
    part
}
