//! Case files: a RON description of a scene, parsed with serde (unknown fields
//! rejected) and checked before anything runs. Errors name the field, the value
//! and the line and column in the file. Reference: `docs/case-file.md`.

use std::path::{Path, PathBuf};

use ditch_contact::ContactParams;
use ditch_kernels::Tait;
use ditch_sph::FluidParams;
use serde::Deserialize;

use crate::structure::{ModelSpec, StructureSpec};
use ditch_domain::{DampingZone, PeriodicAxis};
use ditch_driver::Interface;

/// A whole case.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// 2 (the x-z plane) or 3.
    pub dim: usize,
    /// Smoothing kernel (default Wendland, eq. 5).
    #[serde(default)]
    pub kernel: KernelChoice,
    /// Particle spacing [m].
    pub dx: f64,
    /// h / dx (default 1.5: on a lattice the Wendland gradient moment sum_j V_j r_ji (x) grad W
    /// is 0.974 at 1.3 in 2D, which raises a steady pressure by 2.7 %, and 0.997 at 1.5).
    #[serde(default = "default_h_factor")]
    pub h_factor: f64,
    /// End time [s].
    pub t_end: f64,
    /// Water: Tait equation of state (eq. 6).
    pub water: Tait,
    /// Gravity magnitude along -z [m/s^2] (default 9.81; 0 for none).
    #[serde(default = "default_g")]
    pub gravity: f64,
    /// Fluid numerics (defaults: see ditch_sph::FluidParams).
    #[serde(default)]
    pub fluid: FluidParams,
    /// Boxes of water on a lattice of spacing dx.
    #[serde(default)]
    pub blocks: Vec<Block>,
    /// Regions of water filled by ditch-filler (EWVT, eqs. 11-12, and CGS): non-uniform
    /// particle sizes from a size field.
    #[serde(default)]
    pub fills: Vec<Fill>,
    /// The tank holding the water, if any.
    #[serde(default)]
    pub tank: Option<Tank>,
    /// Free-slip symmetry planes by mirrored ghosts.
    #[serde(default)]
    pub symmetry: Vec<Plane>,
    /// Rigid bodies made of faces.
    #[serde(default)]
    pub bodies: Vec<Body>,
    /// Finite-element parts (plate strips, shells, solids), in contact with the water.
    #[serde(default)]
    pub structures: Vec<StructureSpec>,
    /// Periodic axes and damping zones of the fluid domain.
    #[serde(default)]
    pub domain: Option<DomainSpec>,
    /// Contact numerics (thickness 0 = dx / 2).
    #[serde(default)]
    pub contact: ContactParams,
    /// Pressure gauges.
    #[serde(default)]
    pub gauges: Vec<GaugeSpec>,
    /// Output intervals.
    #[serde(default)]
    pub output: Output,
    /// A time-step floor below which the run stops [s] (default 1e-9).
    #[serde(default = "default_dt_floor")]
    pub dt_floor: f64,
    /// Histories to plot against reference data (body forces and gauges are always plotted).
    #[serde(default)]
    pub plots: Vec<PlotSpec>,
    /// Folder of the case file (mesh and reference paths are relative to it).
    #[serde(skip)]
    pub dir: PathBuf,
}

/// A history column plotted against time, with reference points from a CSV.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    /// History column, e.g. `x_max`.
    pub column: String,
    /// Reference points.
    pub reference: Reference,
}

/// Reference points: columns `x` and `y` of a CSV ('#' comment lines, a header of
/// names), mapped to SI by t = x * x_scale and value = y * y_scale + y_offset.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// CSV path, relative to the case file.
    pub file: String,
    /// Legend label.
    pub label: String,
    /// Column for time.
    pub x: String,
    /// Column for the value.
    pub y: String,
    /// Time scale (default 1).
    #[serde(default = "one")]
    pub x_scale: f64,
    /// Value scale (default 1).
    #[serde(default = "one")]
    pub y_scale: f64,
    /// Value offset (default 0).
    #[serde(default)]
    pub y_offset: f64,
}

fn one() -> f64 {
    1.0
}

fn default_h_factor() -> f64 {
    1.5
}
fn default_g() -> f64 {
    9.81
}
fn default_dt_floor() -> f64 {
    1e-9
}

/// Kernel choice.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
pub enum KernelChoice {
    /// Wendland C2, eq. 5 of Groenenboom & Siemann (2015).
    #[default]
    Wendland,
    /// Cubic B-spline.
    CubicSpline,
}

/// Water filled toward a size field by `ditch_filler` (its `FillSpec`); the filler's h
/// is the particles' h, its volumes give the masses.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fill {
    /// What to fill and how (see ditch_filler::FillSpec).
    pub spec: ditch_filler::FillSpec,
    /// Initial velocity [m/s] (default at rest).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// Free-surface level for a hydrostatic initial density [m] (default: rho0 everywhere).
    #[serde(default)]
    pub surface: Option<f64>,
}

/// A box of water particles.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    /// Lower corner [m].
    pub min: Vec<f64>,
    /// Upper corner [m].
    pub max: Vec<f64>,
    /// Initial velocity [m/s] (default at rest).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// Start from the hydrostatic density of a free surface at the block's top (default true).
    #[serde(default = "yes")]
    pub hydrostatic: bool,
}

fn yes() -> bool {
    true
}

/// How a tank wall acts on the water.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
pub enum WallKind {
    /// Mirrored ghost particles (free slip).
    #[default]
    Ghost,
    /// Penalty contact with a rigid face.
    Contact,
}

/// An axis-aligned open-top tank.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tank {
    /// Lower corner [m].
    pub min: Vec<f64>,
    /// Upper corner [m]; the top is open.
    pub max: Vec<f64>,
    /// Wall model of every wall (default Ghost).
    #[serde(default)]
    pub walls: WallKind,
    /// Exceptions per wall: `[("z_min", Contact)]`; walls are `x_min`, `x_max`,
    /// `y_min`, `y_max` (3D) and `z_min` (the floor); the top is open.
    #[serde(default)]
    pub per_wall: Vec<(String, WallKind)>,
}

/// The wall names of a tank in `dim` dimensions, in the order (axis, low side first).
pub fn tank_walls(dim: usize) -> &'static [&'static str] {
    if dim == 2 { &["x_min", "x_max", "z_min"] } else { &["x_min", "x_max", "y_min", "y_max", "z_min"] }
}

impl Tank {
    /// The model of wall `name`.
    pub fn wall(&self, name: &str) -> WallKind {
        self.per_wall.iter().find(|(n, _)| n == name).map_or(self.walls, |(_, k)| *k)
    }
}

/// A symmetry plane.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plane {
    /// Normal axis 0..dim.
    pub axis: usize,
    /// Coordinate [m].
    pub position: f64,
    /// +1 when the water is on the larger-coordinate side, -1 otherwise.
    pub side: f64,
}

/// Shape of a rigid body.
#[derive(Clone, Debug, Deserialize)]
pub enum Shape {
    /// A flat plate, its lower face horizontal: centre of the lower face, width (x) and thickness.
    /// In 3D, `depth` along y.
    Plate {
        /// Centre of the lower face [m].
        centre: Vec<f64>,
        /// Width along x [m].
        width: f64,
        /// Thickness [m].
        thickness: f64,
        /// Depth along y in 3D [m].
        #[serde(default)]
        depth: f64,
    },
    /// A symmetric 2D wedge, keel down: apex, deadrise angle, half-width of its top.
    Wedge {
        /// Keel point [m].
        apex: Vec<f64>,
        /// Deadrise [deg].
        deadrise_deg: f64,
        /// Half-width [m].
        half_width: f64,
        /// Only the half at x >= apex (with a symmetry plane through the keel).
        #[serde(default)]
        half: bool,
    },
    /// A 2D polyline, drawn clockwise around the solid so its normals face the water.
    Polyline {
        /// Points [[x, z], ...] [m].
        points: Vec<Vec<f64>>,
    },
    /// An axis-aligned solid box, faces pointing out.
    Box {
        /// Lower corner [m].
        min: Vec<f64>,
        /// Upper corner [m].
        max: Vec<f64>,
    },
    /// A 3D triangle list, right-hand normals toward the water.
    Triangles {
        /// Node coordinates [[x, y, z], ...] [m].
        nodes: Vec<Vec<f64>>,
        /// Node indices of each triangle.
        triangles: Vec<[u32; 3]>,
    },
}

/// A rigid body.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Name used in histories.
    pub name: String,
    /// Geometry.
    pub shape: Shape,
    /// Prescribed constant velocity [m/s] (default at rest).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// Face length [m] (default dx / 2).
    #[serde(default)]
    pub face_size: f64,
}

/// The fluid domain's conditions (see `ditch_domain`).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSpec {
    /// Periodic axes, fixed or translating.
    #[serde(default)]
    pub periodic: Vec<PeriodicAxis>,
    /// Damping zones.
    #[serde(default)]
    pub zones: Vec<DampingZone>,
    /// What the translating faces follow: the node of a structure nearest a point.
    #[serde(default)]
    pub follow: Option<Follow>,
}

/// What translating faces follow: a rigid body, or the node of a structure nearest a point.
#[derive(Clone, Debug, Deserialize)]
pub enum Follow {
    /// A rigid body by name.
    Body(String),
    /// The node of structure `part` nearest `point`.
    Node {
        /// Structure name.
        part: String,
        /// Point [m].
        point: Vec<f64>,
    },
}

/// A pressure gauge.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaugeSpec {
    /// Name used in histories.
    pub name: String,
    /// Point [m].
    pub point: Vec<f64>,
    /// Name of the body (or structure: it rides on the nearest node) it rides on.
    #[serde(default)]
    pub body: Option<String>,
    /// For a body gauge: read the contact pressure on the body over a face of this
    /// size [m] instead of interpolating the fluid (default 0: interpolate).
    #[serde(default)]
    pub window: f64,
}

/// Output intervals of simulated time.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Output {
    /// Between frames [s] (0: no frames).
    pub frame_interval: f64,
    /// Between history rows [s] (0: every step).
    pub history_interval: f64,
}

impl Default for Output {
    fn default() -> Self {
        Self { frame_interval: 0.01, history_interval: 1e-4 }
    }
}

/// A case-file error: what, and where in the file.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Read {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// Not valid RON for a case: syntax, unknown or missing field.
    #[error("{path}:{line}:{col}: {msg}")]
    Parse {
        /// File.
        path: PathBuf,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        col: usize,
        /// Cause.
        msg: String,
    },
    /// Valid syntax, unsound value.
    #[error("{path}:{line}: field `{field}` = {value}: {msg}")]
    Value {
        /// File.
        path: PathBuf,
        /// Line of the field's first mention (0 when not found).
        line: usize,
        /// Field.
        field: String,
        /// The value as written.
        value: String,
        /// Why it is refused.
        msg: String,
    },
}

impl Case {
    /// Read, parse and check a case file.
    pub fn load(path: &Path) -> Result<Self, CaseError> {
        let text = std::fs::read_to_string(path).map_err(|source| CaseError::Read { path: path.into(), source })?;
        Self::parse(path, &text)
    }

    /// Parse and check case text; `path` is for messages.
    pub fn parse(path: &Path, text: &str) -> Result<Self, CaseError> {
        let mut case: Case = ron::from_str(text).map_err(|e| CaseError::Parse {
            path: path.into(),
            line: e.position.line,
            col: e.position.col,
            msg: e.code.to_string(),
        })?;
        case.dir = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
        case.check(path, text)?;
        Ok(case)
    }

    // `!(x > y)` on purpose: a NaN fails the checks too.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn check(&self, path: &Path, text: &str) -> Result<(), CaseError> {
        let err_in = |section: &str, field: &str, value: String, msg: &str| CaseError::Value {
            path: path.into(),
            line: line_of_in(text, section, field),
            field: field.into(),
            value,
            msg: msg.into(),
        };
        let err = |field: &str, value: String, msg: &str| err_in("", field, value, msg);
        if self.dim != 2 && self.dim != 3 {
            return Err(err("dim", self.dim.to_string(), "must be 2 or 3"));
        }
        let positive = [
            ("dx", self.dx),
            ("h_factor", self.h_factor),
            ("t_end", self.t_end),
            ("rho0", self.water.rho0),
            ("c0", self.water.c0),
            ("gamma", self.water.gamma),
        ];
        for (f, v) in positive {
            if !(v > 0.0 && v.is_finite()) {
                return Err(err(f, v.to_string(), "must be positive and finite"));
            }
        }
        if self.blocks.is_empty() && self.fills.is_empty() {
            return Err(err("blocks", "[]".into(), "a case needs at least one block or fill of water"));
        }
        let vec_in = |section: &str, f: &str, v: &[f64]| {
            if v.len() != self.dim || v.iter().any(|x| !x.is_finite()) {
                Err(err_in(section, f, format!("{v:?}"), &format!("needs {} finite components", self.dim)))
            } else {
                Ok(())
            }
        };
        let vec_ok = |f: &str, v: &[f64]| vec_in("", f, v);
        for b in &self.blocks {
            vec_ok("min", &b.min)?;
            vec_ok("max", &b.max)?;
            if let Some(v) = &b.velocity {
                vec_ok("velocity", v)?;
            }
            if (0..self.dim).any(|a| b.max[a] - b.min[a] < self.dx) {
                return Err(err("max", format!("{:?}", b.max), "a block must be at least dx wide on every axis"));
            }
        }
        for f in &self.fills {
            if let Some(v) = &f.velocity {
                vec_in("fills", "velocity", v)?;
            }
        }
        if let Some(t) = &self.tank {
            vec_in("tank", "min", &t.min)?;
            vec_in("tank", "max", &t.max)?;
            if let Some((n, _)) = t.per_wall.iter().find(|(n, _)| !tank_walls(self.dim).contains(&n.as_str())) {
                return Err(err_in(
                    "tank",
                    "per_wall",
                    format!("{n:?}"),
                    &format!("walls are {:?}", tank_walls(self.dim)),
                ));
            }
            for b in &self.blocks {
                if (0..self.dim).any(|a| b.min[a] < t.min[a] - 1e-12 || b.max[a] > t.max[a] + 1e-12) {
                    return Err(err(
                        "blocks",
                        format!("{:?}..{:?}", b.min, b.max),
                        &format!("particles outside the tank {:?}..{:?}", t.min, t.max),
                    ));
                }
            }
        }
        for s in &self.symmetry {
            if s.axis >= self.dim || s.side.abs() != 1.0 {
                return Err(err("symmetry", format!("axis {} side {}", s.axis, s.side), "axis < dim, side +1 or -1"));
            }
        }
        for b in &self.bodies {
            if let Some(v) = &b.velocity {
                vec_in("bodies", "velocity", v)?;
            }
            match &b.shape {
                Shape::Plate { centre, width, thickness, depth } => {
                    vec_ok("centre", centre)?;
                    if !(*width > 0.0 && *thickness > 0.0 && (self.dim == 2 || *depth > 0.0)) {
                        return Err(err(
                            "width",
                            format!("{width} x {thickness} x {depth}"),
                            "plate sizes must be positive",
                        ));
                    }
                }
                Shape::Wedge { apex, deadrise_deg, half_width, .. } => {
                    vec_ok("apex", apex)?;
                    if self.dim != 2 || !(*deadrise_deg > 0.0 && *deadrise_deg < 90.0 && *half_width > 0.0) {
                        return Err(err(
                            "deadrise_deg",
                            deadrise_deg.to_string(),
                            "a 2D wedge needs 0 < deadrise < 90 and half_width > 0",
                        ));
                    }
                }
                Shape::Polyline { points } => {
                    if self.dim != 2 || points.len() < 2 {
                        return Err(err(
                            "points",
                            format!("{} points", points.len()),
                            "a 2D polyline needs 2 or more points",
                        ));
                    }
                    for p in points {
                        vec_ok("points", p)?;
                    }
                }
                Shape::Box { min, max } => {
                    vec_in("bodies", "min", min)?;
                    vec_in("bodies", "max", max)?;
                    if (0..self.dim).any(|a| max[a] <= min[a]) {
                        return Err(err_in("bodies", "max", format!("{max:?}"), "a box needs max > min on every axis"));
                    }
                }
                Shape::Triangles { nodes, triangles } => {
                    if self.dim != 3 || triangles.is_empty() {
                        return Err(err(
                            "triangles",
                            format!("{} triangles", triangles.len()),
                            "a 3D triangle list needs triangles",
                        ));
                    }
                    for p in nodes {
                        vec_ok("nodes", p)?;
                    }
                    if let Some(t) = triangles.iter().find(|t| t.iter().any(|&k| k as usize >= nodes.len())) {
                        return Err(err(
                            "triangles",
                            format!("{t:?}"),
                            &format!("node index beyond the {} nodes", nodes.len()),
                        ));
                    }
                }
            }
        }
        let mut names: Vec<&str> = self.bodies.iter().map(|b| b.name.as_str()).collect();
        for st in &self.structures {
            let sec = "structures";
            if names.contains(&st.name.as_str()) {
                return Err(err_in(sec, "name", format!("{:?}", st.name), "a body or structure of that name exists"));
            }
            names.push(&st.name);
            if let Some(v) = &st.velocity {
                vec_in(sec, "velocity", v)?;
            }
            for s in &st.supports {
                vec_in(sec, "min", &s.min)?;
                vec_in(sec, "max", &s.max)?;
                if let Some(v) = &s.velocity {
                    vec_in(sec, "velocity", v)?;
                }
            }
            for m in &st.masses {
                vec_in(sec, "point", &m.point)?;
                if !(m.mass > 0.0 && m.mass.is_finite()) {
                    return Err(err_in(sec, "mass", m.mass.to_string(), "must be positive"));
                }
            }
            for p in &st.probes {
                vec_in(sec, "point", &p.point)?;
            }
            if let Interface::Tied { distance, params } = &st.interface {
                if !(*distance > 0.0 && distance.is_finite()) {
                    return Err(err_in(sec, "distance", distance.to_string(), "the tie reach must be positive"));
                }
                if !(params.thickness >= 0.0 && params.kappa > 0.0 && params.damping >= 0.0) {
                    return Err(err_in(
                        sec,
                        "params",
                        format!("{params:?}"),
                        "thickness >= 0, kappa > 0, damping >= 0",
                    ));
                }
                if st.subcycle {
                    return Err(err_in(
                        sec,
                        "subcycle",
                        "true".into(),
                        "subcycling needs the sliding `Contact` interface",
                    ));
                }
            }
            if !(st.safety > 0.0 && st.safety <= 1.0) {
                return Err(err_in(sec, "safety", st.safety.to_string(), "must be in (0, 1]"));
            }
            let known = |m: &str| ditch_fe::material::PRESETS.contains(&m) || st.materials.iter().any(|x| x.name == m);
            let mut materials: Vec<&str> = Vec::new();
            let mut thickness = Vec::new();
            match &st.model {
                ModelSpec::Rigid { mass, .. } => {
                    if !(*mass > 0.0 && mass.is_finite()) {
                        return Err(err_in(sec, "mass", mass.to_string(), "a rigid part needs a positive mass"));
                    }
                }
                ModelSpec::Strip { points, elements, thickness: t, width, integration_points, material, .. } => {
                    if self.dim != 2 {
                        return Err(err_in(sec, "model", "Strip".into(), "a Strip is a 2D model"));
                    }
                    if points.len() < 2 {
                        return Err(err_in(sec, "points", format!("{} points", points.len()), "needs 2 or more"));
                    }
                    for p in points {
                        vec_in(sec, "points", p)?;
                    }
                    if *elements == 0 {
                        return Err(err_in(sec, "elements", "0".into(), "needs at least one element per segment"));
                    }
                    if !(1..=5).contains(integration_points) {
                        return Err(err_in(sec, "integration_points", integration_points.to_string(), "must be 1..=5"));
                    }
                    if !(*width > 0.0) {
                        return Err(err_in(sec, "width", width.to_string(), "must be positive"));
                    }
                    thickness.push(*t);
                    materials.push(material);
                }
                ModelSpec::Plate { nx, ny, lx, ly, section, .. } => {
                    if self.dim != 3 || *nx == 0 || *ny == 0 || !(*lx > 0.0 && *ly > 0.0) {
                        return Err(err_in(
                            sec,
                            "nx",
                            format!("{nx} x {ny}, {lx} x {ly} m"),
                            "a 3D plate of positive size",
                        ));
                    }
                    thickness.push(section.thickness);
                    materials.push(&section.material);
                }
                ModelSpec::Solid { material, .. } => {
                    if self.dim != 3 {
                        return Err(err_in(sec, "model", "Solid".into(), "a hex Solid is a 3D model"));
                    }
                    materials.push(material);
                }
                ModelSpec::Gmsh { shells, solids, .. } => {
                    if self.dim != 3 {
                        return Err(err_in(sec, "model", "Gmsh".into(), "a Gmsh mesh is a 3D model"));
                    }
                    thickness.extend(shells.iter().map(|(_, s)| s.thickness));
                    materials.extend(shells.iter().map(|(_, s)| s.material.as_str()));
                    materials.extend(solids.iter().map(|(_, m)| m.as_str()));
                }
            }
            if let Some(t) = thickness.iter().find(|t| !(**t > 0.0 && t.is_finite())) {
                return Err(err_in(sec, "thickness", t.to_string(), "must be positive"));
            }
            if let Some(m) = materials.iter().find(|m| !known(m)) {
                return Err(err_in(
                    sec,
                    "material",
                    format!("{m:?}"),
                    &format!("unknown material (presets {:?} or `materials`)", ditch_fe::material::PRESETS),
                ));
            }
        }
        if let Some(d) = &self.domain {
            let sec = "domain";
            for p in &d.periodic {
                let what = format!("axis {} {}..{}", p.axis, p.lo, p.hi);
                if p.axis >= self.dim || !(p.hi > p.lo) {
                    return Err(err_in(sec, "periodic", what, "axis < dim, lo < hi"));
                }
                if self.tank.is_some() && p.axis + 1 < self.dim {
                    return Err(err_in(sec, "periodic", what, "a tank has walls across this axis"));
                }
                if self.symmetry.iter().any(|s| s.axis == p.axis) {
                    return Err(err_in(sec, "periodic", what, "a symmetry plane lies across this axis"));
                }
                if p.hi - p.lo <= 2.0 * 2.0 * self.h_factor * self.dx * 1.5 {
                    return Err(err_in(sec, "periodic", what, "the period must exceed twice the kernel support"));
                }
            }
            for z in &d.zones {
                if z.axis >= self.dim || z.start == z.end || !(z.relaxation_time > 0.0) {
                    return Err(err_in(
                        sec,
                        "zones",
                        format!("axis {} {}..{} tau {}", z.axis, z.start, z.end, z.relaxation_time),
                        "axis < dim, start != end, relaxation_time > 0",
                    ));
                }
            }
            if let Some(f) = &d.follow {
                match f {
                    Follow::Body(b) if !self.bodies.iter().any(|x| &x.name == b) => {
                        return Err(err_in(sec, "follow", format!("{b:?}"), "no body of that name"));
                    }
                    Follow::Node { part, point } => {
                        vec_in(sec, "point", point)?;
                        if !self.structures.iter().any(|s| &s.name == part) {
                            return Err(err_in(sec, "part", format!("{part:?}"), "no structure of that name"));
                        }
                    }
                    _ => {}
                }
                if !d.periodic.iter().any(|p| p.translating) {
                    return Err(err_in(sec, "follow", format!("{f:?}"), "needs a translating periodic axis"));
                }
            }
        }
        for g in &self.gauges {
            vec_in("gauges", "point", &g.point)?;
            if let Some(b) = &g.body {
                let on_part = self.structures.iter().any(|s| &s.name == b);
                if !self.bodies.iter().any(|x| &x.name == b) && !on_part {
                    return Err(err("body", format!("{b:?}"), "no body or structure of that name"));
                }
                if on_part && g.window > 0.0 {
                    return Err(err("window", g.window.to_string(), "a gauge on a structure interpolates (window 0)"));
                }
            }
        }
        Ok(())
    }
}

/// 1-based line of the first `field:` at or after the line of `section:` (the
/// whole text when `section` is empty), 0 when absent.
fn line_of_in(text: &str, section: &str, field: &str) -> usize {
    let from = if section.is_empty() { 0 } else { line_of(text, section, 0).saturating_sub(1) };
    line_of(text, field, from)
}

/// 1-based line of the first `field:` from line index `from` on, 0 when absent.
fn line_of(text: &str, field: &str, from: usize) -> usize {
    let pat = format!("{field}:");
    text.lines()
        .enumerate()
        .skip(from)
        .find(|(_, l)| {
            let l = l.trim_start();
            l.starts_with(&pat) || l.contains(&format!(" {pat}")) || l.contains(&format!("({pat}"))
        })
        .map_or(0, |(k, _)| k + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"(
        dim: 2,
        dx: 0.01,
        t_end: 0.1,
        water: (rho0: 1000.0, c0: 20.0, gamma: 7.0, p0: 0.0, p_min: -1e5),
        blocks: [(min: [0.0, 0.0], max: [0.2, 0.1])],
        tank: Some((min: [0.0, 0.0], max: [0.5, 0.3])),
    )"#;

    fn parse(s: &str) -> Result<Case, CaseError> {
        Case::parse(Path::new("case.ron"), s)
    }

    #[test]
    fn a_good_case_parses() {
        let c = parse(GOOD).unwrap();
        assert_eq!((c.dim, c.h_factor, c.gravity), (2, 1.5, 9.81));
    }

    #[test]
    fn syntax_errors_give_line_and_column() {
        let e = parse(&GOOD.replace("t_end: 0.1,", "t_end: 0.1")).unwrap_err().to_string();
        assert!(e.starts_with("case.ron:5:"), "{e}");
    }

    #[test]
    fn unknown_and_missing_fields_are_named() {
        let e = parse(&GOOD.replace("t_end", "t_stop")).unwrap_err().to_string();
        assert!(e.contains("t_stop"), "{e}");
        let e = parse(&GOOD.replace("dx: 0.01,", "")).unwrap_err().to_string();
        assert!(e.contains("dx"), "{e}");
    }

    #[test]
    fn unsound_values_name_field_value_and_line() {
        let e = parse(&GOOD.replace("dx: 0.01", "dx: -0.01")).unwrap_err().to_string();
        assert_eq!(e, "case.ron:3: field `dx` = -0.01: must be positive and finite");
        let e = parse(&GOOD.replace("max: [0.2, 0.1]", "max: [0.7, 0.1]")).unwrap_err().to_string();
        assert!(e.contains("outside the tank") && e.starts_with("case.ron:6:"), "{e}");
    }

    #[test]
    fn a_tied_solid_parses_and_a_bad_tie_is_named() {
        let solid = r#"structures: [(name: "pool", interface: Tied(distance: 0.02),
            model: Solid(mesh: (nx: 1, ny: 1, nz: 2, size: (0.1, 0.1, 0.2)), material: "water"))],
        )"#;
        let three = GOOD.replace("dim: 2", "dim: 3").replace("[0.0, 0.0]", "[0.0, 0.0, 0.0]");
        let three = three.replace("[0.2, 0.1]", "[0.2, 0.2, 0.1]").replace("[0.5, 0.3]", "[0.5, 0.5, 0.3]");
        let case = three.trim_end().trim_end_matches(')').to_string() + solid;
        let c = parse(&case).unwrap();
        assert!(matches!(c.structures[0].interface, Interface::Tied { distance, .. } if distance == 0.02));
        let sub = case.replace("interface: Tied(distance: 0.02),", "interface: Tied(distance: 0.02), subcycle: true,");
        let e = parse(&sub).unwrap_err().to_string();
        assert!(e.contains("subcycle") && e.contains("Contact"), "{e}");
        let e = parse(&case.replace("distance: 0.02", "distance: -1.0")).unwrap_err().to_string();
        assert!(e.contains("`distance` = -1") && e.contains("positive"), "{e}");
        let e = parse(&case.replace("dim: 3", "dim: 2")).unwrap_err().to_string();
        assert!(!e.is_empty());
    }
}
