//! End-to-end: a small 2D "run" through the public API only, and the files it
//! leaves checked with vtkio and the CSV/PVD readers.

use std::path::PathBuf;

use ditch_io::history::{HistoryWriter, read_csv};
use ditch_io::plot::{PlotText, Series, font, plot_series};
use ditch_io::pvd::{PvdWriter, read_pvd};
use ditch_io::vtu::{self, Cell, Field};
use ditch_io::{Error, OutputDir};
use ditch_math::{DVec2, DVec3};
use vtkio::model::{Attribute, DataSet, Vtk};

fn root(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ditch-io-it-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn point_arrays(path: &std::path::Path) -> (usize, Vec<(String, usize, Vec<f64>)>) {
    let vtk = Vtk::import(path).unwrap();
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        panic!("not a vtu");
    };
    let piece = pieces.into_iter().next().unwrap().into_loaded_piece_data(None).unwrap();
    let n = piece.num_points();
    let arrays = piece
        .data
        .point
        .into_iter()
        .map(|a| match a {
            Attribute::DataArray(d) => {
                let c = d.num_comp();
                (d.name, c, d.data.cast_into::<f64>().unwrap())
            }
            Attribute::Field { .. } => panic!("field attribute"),
        })
        .collect();
    (n, arrays)
}

#[test]
fn a_small_run_leaves_readable_files() {
    let root = root("run");
    let out = OutputDir::create(&root, false).unwrap();
    let mut pvd = PvdWriter::new(out.pvd_path("run"));
    let mut hist = HistoryWriter::create(out.history_path("probe"), &[("z_front", "m"), ("p", "Pa")], 1).unwrap();

    let n = 50;
    let dt = 1e-3;
    for frame in 0..4 {
        let t = frame as f64 * dt;
        let pos: Vec<DVec2> = (0..n).map(|i| DVec2::new(i as f64 * 0.01, 0.2 - 9.81 * t * t / 2.0)).collect();
        let vel: Vec<DVec2> = (0..n).map(|_| DVec2::new(0.0, -9.81 * t)).collect();
        let rho: Vec<f64> = (0..n).map(|i| 1000.0 + i as f64 * 0.1).collect();
        let id: Vec<i64> = (0..n as i64).collect();
        let file = out.frame_path("fluid", frame);
        vtu::write_points(
            &file,
            &vtu::xyz(&pos),
            &[Field::vector("velocity", &vtu::xyz(&vel)), Field::scalar("density", &rho), Field::int("id", &id)],
        )
        .unwrap();
        pvd.add(t, 0, &file).unwrap();
        // A 3D shell part beside the fluid.
        let nodes = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let shell = out.frame_path("shell", frame);
        vtu::write_mesh(
            &shell,
            &vtu::xyz(&nodes),
            &[Cell::Quad([0, 1, 2, 3])],
            &[],
            &[Field::scalar("thickness", &[0.002])],
        )
        .unwrap();
        pvd.add(t, 1, &shell).unwrap();
        hist.push(&[t, pos[0].y, 101325.0 + t]).unwrap();
    }
    drop(hist);

    // Frames: 2D (x, z) written as (x, 0, z), arrays intact.
    let (np, arrays) = point_arrays(&out.frame_path("fluid", 3));
    assert_eq!(np, n);
    let names: Vec<&str> = arrays.iter().map(|a| a.0.as_str()).collect();
    assert_eq!(names, ["velocity", "density", "id"]);
    assert_eq!(arrays[0].1, 3);
    assert_eq!(arrays[0].2[1], 0.0, "2D vectors have y = 0");
    assert_eq!(arrays[0].2[2], -9.81 * 3.0 * dt);
    assert_eq!(arrays[2].2[49], 49.0);

    // PVD: both parts, physical times, relative file names.
    let entries = read_pvd(&out.pvd_path("run")).unwrap();
    assert_eq!(entries.len(), 8);
    assert_eq!(entries[6].file, "frames/fluid_000003.vtu");
    assert_eq!(entries[7].part, 1);
    assert_eq!(entries[7].time, 3.0 * dt);
    for e in &entries {
        assert!(root.join(&e.file).is_file(), "{}", e.file);
    }

    // History back by name, then plotted against a "reference".
    let h = read_csv(&out.history_path("probe")).unwrap();
    assert_eq!(h.rows(), 4);
    assert_eq!(h.unit("z_front"), Some("m"));
    let t = h.require("t").unwrap();
    let z = h.require("z_front").unwrap();
    let z_ref: Vec<f64> = t.iter().map(|t| 0.2 - 9.81 * t * t / 2.0).collect();
    let text = plot_series(
        &out.plot_path("z_front"),
        "Free fall of a particle row",
        "t [s]",
        "z [m]",
        &[Series::new("ditch", t, z)],
        Some(&Series::new("analytic", t, &z_ref)),
    )
    .unwrap();
    assert!(std::fs::metadata(out.plot_path("z_front")).unwrap().len() > 1000);
    assert_eq!(text == PlotText::Drawn, font().is_some());

    // The folder is now refused, then cleared with force.
    assert!(matches!(OutputDir::create(&root, false), Err(Error::NotEmpty { .. })));
    let again = OutputDir::create(&root, true).unwrap();
    assert_eq!(again.cleared().len(), 4);
    assert!(!again.frame_path("fluid", 0).exists());
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn nan_in_a_frame_is_an_error_naming_the_array() {
    let root = root("nan");
    let out = OutputDir::create(&root, false).unwrap();
    let file = out.frame_path("fluid", 0);
    let p = [1.0, f64::NAN, 3.0];
    let e = vtu::write_points(&file, &[[0.0; 3]; 3], &[Field::scalar("pressure", &p)]).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("`pressure`") && msg.contains("index 1") && msg.contains("fluid_000000.vtu"), "{msg}");
    assert_eq!(std::fs::read_dir(out.frames()).unwrap().count(), 0);
    std::fs::remove_dir_all(&root).unwrap();
}
