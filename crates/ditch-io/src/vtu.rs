//! VTU (VTK XML UnstructuredGrid) frames: point clouds and polygon meshes.
//!
//! Points are `[f64; 3]`; a 2D caller maps its (x, z) to (x, 0, z) with
//! [`ditch_math::Vector::to_xyz`]. Arrays are written as Float64 (Int64 for
//! [`Values::Int`]) in base64 binary with a UInt64 header, little endian,
//! through vtkio; ParaView and VTK read this format natively.
//!
//! Every write checks first that all arrays have the right length, every value
//! is finite and every cell refers to an existing point; on failure it returns
//! an [`Error`] naming the array and index and writes nothing. The file is
//! written to a hidden temporary sibling and renamed into place, so a reader
//! never sees a half-written frame.

use std::collections::HashSet;
use std::io::Write;
use std::path::Path;

use ditch_math::Vector;

use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, ElementType, IOBuffer,
    UnstructuredGridPiece, Version, VertexNumbers, Vtk,
};

use crate::atomic::{check_finite, write_atomically};
use crate::error::{Error, Result};

/// The values of one named array, one entry per point (or per cell).
#[derive(Clone, Copy, Debug)]
pub enum Values<'a> {
    /// One f64 per entry (pressure, density, ...).
    Scalar(&'a [f64]),
    /// Three components per entry (velocity, force, ...); 2D callers map with `to_xyz`.
    Vector(&'a [[f64; 3]]),
    /// One integer per entry (particle id, part id, flags).
    Int(&'a [i64]),
}

impl Values<'_> {
    /// Number of entries (points or cells), not of components.
    pub fn len(&self) -> usize {
        match self {
            Values::Scalar(v) => v.len(),
            Values::Vector(v) => v.len(),
            Values::Int(v) => v.len(),
        }
    }

    /// True when there are no entries.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A named array of point or cell data.
#[derive(Clone, Copy, Debug)]
pub struct Field<'a> {
    /// The array name shown in ParaView (`velocity`, `pressure`, ...).
    pub name: &'a str,
    /// Its values.
    pub values: Values<'a>,
}

impl<'a> Field<'a> {
    /// A scalar (f64) array.
    pub fn scalar(name: &'a str, values: &'a [f64]) -> Self {
        Field { name, values: Values::Scalar(values) }
    }

    /// A 3-component vector array.
    pub fn vector(name: &'a str, values: &'a [[f64; 3]]) -> Self {
        Field { name, values: Values::Vector(values) }
    }

    /// An integer array.
    pub fn int(name: &'a str, values: &'a [i64]) -> Self {
        Field { name, values: Values::Int(values) }
    }
}

/// One cell of a polygon mesh; the entries are point indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cell {
    /// A segment (2D surfaces, beams): VTK_LINE.
    Line([usize; 2]),
    /// A triangle: VTK_TRIANGLE.
    Triangle([usize; 3]),
    /// A quadrilateral (shells), nodes in order around it: VTK_QUAD.
    Quad([usize; 4]),
    /// A hexahedron (solids), VTK node order: VTK_HEXAHEDRON.
    Hex([usize; 8]),
}

impl Cell {
    fn nodes(&self) -> &[usize] {
        match self {
            Cell::Line(n) => n,
            Cell::Triangle(n) => n,
            Cell::Quad(n) => n,
            Cell::Hex(n) => n,
        }
    }

    fn vtk_type(&self) -> CellType {
        match self {
            Cell::Line(_) => CellType::Line,
            Cell::Triangle(_) => CellType::Triangle,
            Cell::Quad(_) => CellType::Quad,
            Cell::Hex(_) => CellType::Hexahedron,
        }
    }
}

/// Points (or vectors) of a 2D or 3D run as VTU triples: a 2D (x, z) becomes
/// (x, 0, z) by [`Vector::to_xyz`], so 2D and 3D runs look the same in ParaView.
///
/// ```
/// use ditch_math::DVec2;
/// assert_eq!(ditch_io::vtu::xyz(&[DVec2::new(1.0, 2.0)]), vec![[1.0, 0.0, 2.0]]);
/// ```
pub fn xyz<V: Vector>(v: &[V]) -> Vec<[f64; 3]> {
    v.iter().map(|p| p.to_xyz()).collect()
}

/// Write a point cloud (one vertex cell per point) with named point arrays.
///
/// ```
/// use ditch_io::vtu::{write_points, Field};
/// let dir = std::env::temp_dir().join(format!("ditch-io-doc-vtu-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let points = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]];
/// let p = [1.0e3, 2.0e3];
/// let v = [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0]];
/// write_points(&dir.join("fluid.vtu"), &points,
///              &[Field::scalar("pressure", &p), Field::vector("velocity", &v)]).unwrap();
/// let bad = [0.0, f64::NAN];
/// let err = write_points(&dir.join("bad.vtu"), &points, &[Field::scalar("pressure", &bad)]);
/// assert!(err.unwrap_err().to_string().contains("`pressure`"));
/// assert!(!dir.join("bad.vtu").exists());
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_points(path: &Path, points: &[[f64; 3]], point_data: &[Field]) -> Result<()> {
    check_points(path, points)?;
    check_fields(path, points.len(), point_data, "point")?;
    let n = points.len() as u64;
    let cells = Cells {
        cell_verts: VertexNumbers::XML { connectivity: (0..n).collect(), offsets: (1..=n).collect() },
        types: vec![CellType::Vertex; points.len()],
    };
    write_piece(path, points, cells, point_data, &[])
}

/// Write a polygon mesh (lines, triangles and quads, mixed as needed) with
/// named point and cell arrays.
///
/// ```
/// use ditch_io::vtu::{write_mesh, Cell, Field};
/// let dir = std::env::temp_dir().join(format!("ditch-io-doc-mesh-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let nodes = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
/// let thickness = [0.002];
/// write_mesh(&dir.join("shell.vtu"), &nodes, &[Cell::Quad([0, 1, 2, 3])], &[],
///            &[Field::scalar("thickness", &thickness)]).unwrap();
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_mesh(
    path: &Path,
    points: &[[f64; 3]],
    cells: &[Cell],
    point_data: &[Field],
    cell_data: &[Field],
) -> Result<()> {
    check_points(path, points)?;
    check_fields(path, points.len(), point_data, "point")?;
    check_fields(path, cells.len(), cell_data, "cell")?;
    let mut connectivity = Vec::with_capacity(cells.len() * 4);
    let mut offsets = Vec::with_capacity(cells.len());
    for (c, cell) in cells.iter().enumerate() {
        for &p in cell.nodes() {
            if p >= points.len() {
                return Err(Error::BadCell { path: path.to_path_buf(), cell: c, point: p, points: points.len() });
            }
            connectivity.push(p as u64);
        }
        offsets.push(connectivity.len() as u64);
    }
    let cells = Cells {
        cell_verts: VertexNumbers::XML { connectivity, offsets },
        types: cells.iter().map(Cell::vtk_type).collect(),
    };
    write_piece(path, points, cells, point_data, cell_data)
}

fn check_points(path: &Path, points: &[[f64; 3]]) -> Result<()> {
    for (i, p) in points.iter().enumerate() {
        for &x in p {
            check_finite(path, "points", i, x)?;
        }
    }
    Ok(())
}

fn check_fields(path: &Path, expected: usize, fields: &[Field], what: &str) -> Result<()> {
    let mut seen = HashSet::new();
    for f in fields {
        check_name(path, f.name)?;
        if !seen.insert(f.name) {
            return Err(Error::BadName {
                path: path.to_path_buf(),
                name: f.name.to_string(),
                reason: if what == "point" {
                    "two point arrays have this name"
                } else {
                    "two cell arrays have this name"
                },
            });
        }
        if f.values.len() != expected {
            return Err(Error::Length {
                path: path.to_path_buf(),
                array: f.name.to_string(),
                expected,
                found: f.values.len(),
            });
        }
        match f.values {
            Values::Scalar(v) => {
                for (i, &x) in v.iter().enumerate() {
                    check_finite(path, f.name, i, x)?;
                }
            }
            Values::Vector(v) => {
                for (i, x) in v.iter().enumerate() {
                    for &c in x {
                        check_finite(path, f.name, i, c)?;
                    }
                }
            }
            Values::Int(_) => {}
        }
    }
    Ok(())
}

/// Array names must be non-empty and free of XML-special characters.
pub(crate) fn check_name(path: &Path, name: &str) -> Result<()> {
    let reason = if name.is_empty() {
        Some("empty")
    } else if name.contains(['<', '>', '&', '"', '\'']) {
        Some("contains one of < > & \" '")
    } else if name.chars().any(char::is_control) {
        Some("contains a control character")
    } else {
        None
    };
    match reason {
        Some(reason) => Err(Error::BadName { path: path.to_path_buf(), name: name.to_string(), reason }),
        None => Ok(()),
    }
}

fn attribute(f: &Field) -> Attribute {
    let (elem, data) = match f.values {
        Values::Scalar(v) => (ElementType::Scalars { num_comp: 1, lookup_table: None }, IOBuffer::F64(v.to_vec())),
        Values::Vector(v) => (ElementType::Vectors, IOBuffer::F64(v.iter().flatten().copied().collect())),
        Values::Int(v) => (ElementType::Scalars { num_comp: 1, lookup_table: None }, IOBuffer::I64(v.to_vec())),
    };
    Attribute::DataArray(DataArray { name: f.name.to_string(), elem, data })
}

fn write_piece(
    path: &Path,
    points: &[[f64; 3]],
    cells: Cells,
    point_data: &[Field],
    cell_data: &[Field],
) -> Result<()> {
    let vtk = Vtk {
        version: Version::new((1, 0)),
        byte_order: ByteOrder::LittleEndian,
        title: String::new(),
        file_path: None,
        data: DataSet::inline(UnstructuredGridPiece {
            points: IOBuffer::F64(points.iter().flatten().copied().collect()),
            cells,
            data: Attributes {
                point: point_data.iter().map(attribute).collect(),
                cell: cell_data.iter().map(attribute).collect(),
            },
        }),
    };
    write_atomically(path, |w| {
        vtk.write_xml(&mut *w).map_err(|e| Error::Vtk { path: path.to_path_buf(), message: e.to_string() })?;
        w.write_all(b"\n").map_err(crate::error::io(path))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    pub(crate) fn tmp_dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ditch-io-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn piece(path: &Path) -> UnstructuredGridPiece {
        let vtk = Vtk::import(path).unwrap();
        match vtk.data {
            DataSet::UnstructuredGrid { mut pieces, .. } => {
                assert_eq!(pieces.len(), 1);
                pieces.remove(0).into_loaded_piece_data(None).expect("inline piece")
            }
            other => panic!("not an unstructured grid: {other:?}"),
        }
    }

    fn array<'a>(attrs: &'a [Attribute], name: &str) -> &'a DataArray {
        attrs
            .iter()
            .find_map(|a| match a {
                Attribute::DataArray(d) if d.name == name => Some(d),
                _ => None,
            })
            .unwrap_or_else(|| panic!("no array {name}"))
    }

    #[test]
    fn point_cloud_round_trip() {
        let dir = tmp_dir("vtu-points");
        let path = dir.join("fluid_000000.vtu");
        let n = 37;
        let points: Vec<[f64; 3]> = (0..n).map(|i| [i as f64 * 0.1, 0.0, 1.0 / (i as f64 + 1.0)]).collect();
        let pressure: Vec<f64> = (0..n).map(|i| 1e5 + (i as f64).sin()).collect();
        let velocity: Vec<[f64; 3]> = (0..n).map(|i| [i as f64, -1e-300, 3e300]).collect();
        let id: Vec<i64> = (0..n as i64).map(|i| i * 1_000_000_007).collect();
        write_points(
            &path,
            &points,
            &[Field::scalar("pressure", &pressure), Field::vector("velocity", &velocity), Field::int("id", &id)],
        )
        .unwrap();
        assert!(!crate::atomic::temp_path(&path).exists());

        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\""));
        assert!(text.contains("byte_order=\"LittleEndian\""));

        let p = piece(&path);
        assert_eq!(p.num_points(), n);
        let back: Vec<f64> = p.points.clone().into_vec().unwrap();
        assert_eq!(back, points.iter().flatten().copied().collect::<Vec<_>>());
        assert_eq!(p.cells.types, vec![CellType::Vertex; n]);
        let (conn, offs) = p.cells.cell_verts.into_xml();
        assert_eq!(conn, (0..n as u64).collect::<Vec<_>>());
        assert_eq!(offs, (1..=n as u64).collect::<Vec<_>>());

        let pr = array(&p.data.point, "pressure");
        assert_eq!(pr.num_comp(), 1);
        assert_eq!(pr.data.clone().into_vec::<f64>().unwrap(), pressure);
        let v = array(&p.data.point, "velocity");
        assert_eq!(v.num_comp(), 3);
        let flat: Vec<f64> = velocity.iter().flatten().copied().collect();
        assert_eq!(v.data.clone().into_vec::<f64>().unwrap(), flat);
        let ids = array(&p.data.point, "id");
        assert_eq!(ids.data.clone().into_vec::<i64>().unwrap(), id);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn mesh_round_trip_mixed_cells() {
        let dir = tmp_dir("vtu-mesh");
        let path = dir.join("shell.vtu");
        let pts = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [2.0, 0.5, 0.0]];
        let cells = [Cell::Quad([0, 1, 2, 3]), Cell::Triangle([1, 4, 2]), Cell::Line([3, 0])];
        let disp: Vec<[f64; 3]> = pts.iter().map(|p| [0.0, 0.0, -p[0]]).collect();
        let stress = [1.0e6, 2.0e6, 0.0];
        write_mesh(&path, &pts, &cells, &[Field::vector("displacement", &disp)], &[Field::scalar("stress", &stress)])
            .unwrap();
        let p = piece(&path);
        assert_eq!(p.cells.types, vec![CellType::Quad, CellType::Triangle, CellType::Line]);
        let (conn, offs) = p.cells.cell_verts.into_xml();
        assert_eq!(conn, vec![0, 1, 2, 3, 1, 4, 2, 3, 0]);
        assert_eq!(offs, vec![4, 7, 9]);
        let s = array(&p.data.cell, "stress");
        assert_eq!(s.data.clone().into_vec::<f64>().unwrap(), stress.to_vec());
        assert_eq!(array(&p.data.point, "displacement").num_comp(), 3);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn refuses_non_finite_bad_lengths_and_cells_and_keeps_old_file() {
        let dir = tmp_dir("vtu-guard");
        let path = dir.join("f.vtu");
        let pts = [[0.0; 3], [1.0, 0.0, 0.0]];
        let good = [1.0, 2.0];
        write_points(&path, &pts, &[Field::scalar("density", &good)]).unwrap();
        let before = std::fs::read(&path).unwrap();

        let nan = [1.0, f64::NAN];
        let e = write_points(&path, &pts, &[Field::scalar("density", &nan)]).unwrap_err();
        match &e {
            Error::NonFinite { array, index, .. } => {
                assert_eq!(array, "density");
                assert_eq!(*index, 1);
            }
            other => panic!("{other}"),
        }
        assert!(e.to_string().contains("index 1"), "{e}");
        let inf = [[0.0, f64::INFINITY, 0.0], [0.0; 3]];
        let e = write_points(&path, &pts, &[Field::vector("velocity", &inf)]).unwrap_err();
        assert!(matches!(e, Error::NonFinite { index: 0, .. }), "{e}");
        let bad_pts = [[0.0; 3], [f64::NAN, 0.0, 0.0]];
        let e = write_points(&path, &bad_pts, &[]).unwrap_err();
        assert!(e.to_string().contains("`points`"), "{e}");
        let short = [1.0];
        let e = write_points(&path, &pts, &[Field::scalar("mass", &short)]).unwrap_err();
        assert!(matches!(e, Error::Length { expected: 2, found: 1, .. }), "{e}");
        let e = write_mesh(&path, &pts, &[Cell::Line([0, 2])], &[], &[]).unwrap_err();
        assert!(matches!(e, Error::BadCell { cell: 0, point: 2, .. }), "{e}");
        let e = write_points(&path, &pts, &[Field::scalar("h", &good), Field::scalar("h", &good)]).unwrap_err();
        assert!(matches!(e, Error::BadName { .. }), "{e}");
        let e = write_points(&path, &pts, &[Field::scalar("a<b", &good)]).unwrap_err();
        assert!(matches!(e, Error::BadName { .. }), "{e}");

        assert_eq!(std::fs::read(&path).unwrap(), before);
        let entries = std::fs::read_dir(&dir).unwrap().count();
        assert_eq!(entries, 1, "no temporary file left behind");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn empty_cloud_is_valid() {
        let dir = tmp_dir("vtu-empty");
        let path = dir.join("e.vtu");
        write_points(&path, &[], &[Field::scalar("pressure", &[])]).unwrap();
        assert_eq!(piece(&path).num_points(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
