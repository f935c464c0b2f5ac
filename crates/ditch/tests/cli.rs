//! The `ditch` program seen from outside: exit codes, the one-line error
//! messages with file:line(:col), what `check` prints, what `run` writes, and
//! that an earlier run's output is neither overwritten without `--force` nor
//! lost when a run blows up.
//!
//! Every case is tiny (200 particles, a few ms of simulated time) and lives in
//! its own temporary folder; the program runs with that folder as its working
//! directory so messages name `case.ron` and nothing else.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A good 2D case, 200 particles, 32 steps; its line numbers matter to the tests:
/// 3 `dx`, 4 `t_end`, 5 `water`, 6 `blocks`, 7 `tank`, 9 the body.
const GOOD: &str = r#"(
    dim: 2,
    dx: 0.01,
    t_end: 0.005,
    water: (rho0: 1000.0, c0: 20.0, gamma: 7.0, p0: 0.0, p_min: -1e5),
    blocks: [(min: [0.0, 0.0], max: [0.2, 0.1])],
    tank: Some((min: [0.0, 0.0], max: [0.5, 0.3])),
    bodies: [
        (name: "plate", shape: Plate(centre: [0.1, 0.105], width: 0.1, thickness: 0.01), velocity: Some([0.0, -1.0])),
    ],
    gauges: [(name: "centre", point: [0.1, 0.105], body: Some("plate"))],
    output: (frame_interval: 0.001, history_interval: 0.0005),
)
"#;

/// `GOOD` with `from` replaced by `to` (which must occur exactly once).
fn edit(from: &str, to: &str) -> String {
    assert_eq!(GOOD.matches(from).count(), 1, "`{from}` not unique in GOOD");
    GOOD.replace(from, to)
}

/// A fresh temporary folder holding `case.ron`.
fn case_dir(text: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("case.ron"), text).unwrap();
    dir
}

/// Run `ditch ARGS` in `dir`.
fn ditch(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ditch")).args(args).current_dir(dir).output().expect("the ditch binary starts")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Exit status non-zero and exactly one line on stderr, starting `error: `; that line.
fn one_error_line(o: &Output) -> String {
    let err = stderr(o);
    assert!(!o.status.success(), "expected failure, got {:?}; stderr:\n{err}", o.status);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "expected one line on stderr, got:\n{err}");
    assert!(lines[0].starts_with("error: "), "{err}");
    lines[0].to_string()
}

/// `check` and `run` on the same broken case: both fail with the same one
/// line, and `run` creates no output folder. Returns that line.
fn both_refuse(text: &str) -> String {
    let dir = case_dir(text);
    let c = one_error_line(&ditch(dir.path(), &["check", "case.ron"]));
    let r = one_error_line(&ditch(dir.path(), &["run", "case.ron", "--out", "out", "--threads", "1"]));
    assert_eq!(c, r, "check and run disagree");
    assert!(!dir.path().join("out").exists(), "a refused case must not create its output folder");
    c
}

/// `error: case.ron:LINE:COL: ...` -> (LINE, COL, rest).
fn line_col(msg: &str) -> (usize, usize, String) {
    let rest = msg.strip_prefix("error: case.ron:").unwrap_or_else(|| panic!("no `error: case.ron:` prefix: {msg}"));
    let mut it = rest.splitn(3, ':');
    let line = it.next().unwrap().parse().unwrap_or_else(|_| panic!("{msg}"));
    let col = it.next().unwrap().parse().unwrap_or_else(|_| panic!("{msg}"));
    let text = it.next().unwrap_or_else(|| panic!("{msg}"));
    assert!(text.starts_with(' ') && text.len() > 1, "{msg}");
    (line, col, text.trim().to_string())
}

/// Every file under `root`, relative path -> bytes.
fn snapshot(root: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, d: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for e in fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.insert(p.strip_prefix(root).unwrap().into(), fs::read(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(root, root, &mut out);
    out
}

/// Sorted file names in `d`.
fn names(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(d)
        .unwrap_or_else(|e| panic!("{}: {e}", d.display()))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The `file="..."` entries of a PVD file.
fn pvd_files(pvd: &str) -> Vec<String> {
    pvd.split("file=\"").skip(1).map(|s| s[..s.find('"').unwrap()].to_string()).collect()
}

/// Standard base64 (with `=` padding, whitespace ignored).
fn base64(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {:?}", c as char),
    };
    let mut out = Vec::new();
    let (mut acc, mut bits) = (0u32, 0);
    for c in s.bytes().filter(|c| !c.is_ascii_whitespace()) {
        if c == b'=' {
            // Padding ends a block; drop the partial byte.
            acc = 0;
            bits = 0;
            continue;
        }
        acc = (acc << 6) | u32::from(val(c));
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    out
}

/// All Float64 values of a VTU frame (every `DataArray type="Float64"`,
/// base64 binary with a UInt64 byte-count header, or ascii), with the array names.
fn vtu_floats(xml: &str) -> Vec<(String, Vec<f64>)> {
    let mut arrays = Vec::new();
    for chunk in xml.split("<DataArray").skip(1) {
        let (tag, body) = chunk.split_once('>').unwrap();
        if !tag.contains("type=\"Float64\"") {
            continue;
        }
        let name = tag.split("Name=\"").nth(1).map_or("?".into(), |s| s[..s.find('"').unwrap()].to_string());
        let body = &body[..body.find("</DataArray>").unwrap()];
        let values = if tag.contains("format=\"ascii\"") {
            body.split_whitespace().map(|t| t.parse::<f64>().unwrap_or(f64::NAN)).collect()
        } else {
            assert!(tag.contains("format=\"binary\""), "{tag}");
            assert!(!xml.contains("compressor="), "compressed VTU not expected");
            let bytes = base64(body);
            assert!(bytes.len() >= 8, "{name}: no header");
            let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
            assert_eq!(bytes.len() - 8, n, "{name}: header says {n} bytes");
            assert_eq!(n % 8, 0, "{name}: not whole f64s");
            bytes[8..].chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect()
        };
        arrays.push((name, values));
    }
    arrays
}

/// A frame exists, is non-empty, has `points` points and only finite Float64 values.
fn assert_clean_frame(path: &Path, points: Option<usize>) {
    let xml = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(xml.contains("<VTKFile"), "{}: not a VTK file", path.display());
    if let Some(n) = points {
        assert!(xml.contains(&format!("NumberOfPoints=\"{n}\"")), "{}: expected {n} points", path.display());
    }
    let arrays = vtu_floats(&xml);
    assert!(arrays.iter().any(|(n, _)| n == "velocity"), "{}: no velocity array", path.display());
    for (name, v) in &arrays {
        assert!(!v.is_empty(), "{}: `{name}` empty", path.display());
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            panic!("{}: `{name}`[{k}] = {}", path.display(), v[k]);
        }
    }
}

// ---------------------------------------------------------------- 1. syntax

#[test]
fn a_syntax_error_names_file_line_and_column() {
    // A comma missing in the middle of line 5: reported at the next token, `c0`.
    let text = edit("rho0: 1000.0, c0", "rho0: 1000.0 c0");
    let msg = both_refuse(&text);
    let (line, col, _) = line_col(&msg);
    let line5 = text.lines().nth(4).unwrap();
    assert_eq!(line, 5, "{msg}");
    assert_eq!(col, line5.find("c0").unwrap() + 1, "{msg}");

    // A stray character after a number on line 3.
    let msg = both_refuse(&edit("dx: 0.01,", "dx: 0.01x,"));
    assert_eq!(line_col(&msg).0, 3, "{msg}");

    // A doubled comma on line 5.
    let msg = both_refuse(&edit("gamma: 7.0,", "gamma: 7.0,,"));
    assert_eq!(line_col(&msg).0, 5, "{msg}");
}

#[test]
fn a_comma_missing_at_the_end_of_a_line_is_reported_where_the_parser_stops() {
    // The comma after `t_end` (line 4) is missing; the parser notices at the
    // next field, line 5 column 5. Either line is helpful; it must be one of them.
    let msg = both_refuse(&edit("t_end: 0.005,", "t_end: 0.005"));
    let (line, col, rest) = line_col(&msg);
    assert!((4..=5).contains(&line), "{msg}");
    assert!(col >= 1, "{msg}");
    assert!(rest.to_lowercase().contains("comma"), "{msg}");
}

// ------------------------------------------------ 2. unknown and missing fields

#[test]
fn an_unknown_field_is_named_with_its_line_and_column() {
    let msg = both_refuse(&edit("t_end:", "t_stop:"));
    let (line, col, rest) = line_col(&msg);
    assert_eq!(line, 4, "{msg}");
    assert!((5..=11).contains(&col), "{msg}");
    assert!(rest.contains("`t_stop`"), "{msg}");
    // And inside a nested struct, on its own line.
    let msg = both_refuse(&edit("name: \"plate\",", "name: \"plate\", colour: 3,"));
    let (line, _, rest) = line_col(&msg);
    assert_eq!(line, 9, "{msg}");
    assert!(rest.contains("`colour`") && rest.contains("Body"), "{msg}");
}

#[test]
fn a_missing_field_is_named_with_a_line_and_column() {
    let text = edit("    dx: 0.01,\n", "");
    let msg = both_refuse(&text);
    let (line, _, rest) = line_col(&msg);
    // Noticed when the struct ends: somewhere in the file.
    assert!((1..=text.lines().count()).contains(&line), "{msg}");
    assert!(rest.contains("`dx`") && rest.contains("missing"), "{msg}");
    // A missing field of the water.
    let msg = both_refuse(&edit("c0: 20.0, ", ""));
    let (line, _, rest) = line_col(&msg);
    assert_eq!(line, 5, "{msg}");
    assert!(rest.contains("`c0`") && rest.contains("missing"), "{msg}");
}

// ----------------------------------------------------------- 3. unsound values

#[test]
fn a_non_positive_dx_is_refused_with_field_value_and_line() {
    let msg = both_refuse(&edit("dx: 0.01", "dx: -0.01"));
    assert_eq!(msg, "error: case.ron:3: field `dx` = -0.01: must be positive and finite");
    let msg = both_refuse(&edit("dx: 0.01", "dx: 0.0"));
    assert_eq!(msg, "error: case.ron:3: field `dx` = 0: must be positive and finite");
}

// ------------------------------------------------------- 4. outside the tank

#[test]
fn water_outside_the_tank_is_refused_naming_blocks() {
    let msg = both_refuse(&edit("max: [0.2, 0.1]", "max: [0.7, 0.1]"));
    assert!(msg.starts_with("error: case.ron:6: field `blocks`"), "{msg}");
    assert!(msg.contains("outside the tank"), "{msg}");
    assert!(msg.contains("[0.7, 0.1]"), "{msg}");
}

#[test]
fn a_bad_tank_corner_is_reported_on_the_tank_line() {
    let msg = both_refuse(&edit("tank: Some((min: [0.0, 0.0]", "tank: Some((min: [0.0]"));
    assert!(msg.contains("field `min` = [0.0]"), "{msg}");
    assert!(msg.starts_with("error: case.ron:7: "), "{msg}");
}

// --------------------------------------------------------------- 5. blow-up

#[test]
fn a_blow_up_stops_with_a_diagnosis_and_keeps_the_frames_written() {
    // Water thrown at the floor at 50 m/s with c0 = 20 m/s: within some 30
    // steps particles go through the ghost wall and a density leaves
    // [0.5, 2] rho0. A frame after every step (frame_interval < dt).
    let text = GOOD
        .replace("max: [0.2, 0.1])]", "max: [0.2, 0.1], velocity: Some([0.0, -50.0]))]")
        .replace("t_end: 0.005", "t_end: 0.02")
        .replace("frame_interval: 0.001, history_interval: 0.0005", "frame_interval: 1e-6, history_interval: 0.0");
    let dir = case_dir(&text);
    let o = ditch(dir.path(), &["run", "case.ron", "--out", "out", "--threads", "1"]);
    let err = stderr(&o);
    assert!(!o.status.success(), "the run should fail:\n{err}");
    let last = err.lines().last().unwrap();
    assert!(last.starts_with("error: run stopped: particle "), "{err}");
    assert!(last.contains("(frames written so far are kept)"), "{err}");

    // `particle ID at [x, y, z] has density RHO ... at step S`
    let rest = last.strip_prefix("error: run stopped: particle ").unwrap();
    let (id, rest) = rest.split_once(" at [").unwrap();
    let id: usize = id.parse().unwrap_or_else(|_| panic!("{last}"));
    assert!(id < 200, "{last}");
    let (pos, rest) = rest.split_once(']').unwrap();
    let pos: Vec<f64> = pos.split(',').map(|s| s.trim().parse().unwrap_or_else(|_| panic!("{last}"))).collect();
    assert_eq!(pos.len(), 3, "{last}");
    assert!(pos.iter().all(|x| x.is_finite()), "{last}");
    assert!(rest.contains("density"), "{last}");
    let step: usize = rest
        .split(" at step ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no step in {last}"));
    assert!(step >= 2, "blew up too early to leave frames: {last}");

    // One fluid frame at t = 0 and after each completed step before the bad one.
    let out = dir.path().join("out");
    // (The plate gets a frame of its own each time.)
    let frames = names(&out.join("frames"));
    let mut expected: Vec<String> =
        (0..step).flat_map(|k| [format!("fluid_{k:06}.vtu"), format!("plate_{k:06}.vtu")]).collect();
    expected.sort();
    assert_eq!(frames, expected, "{err}");
    for k in 0..step {
        assert_clean_frame(&out.join(format!("frames/fluid_{k:06}.vtu")), Some(200));
    }
    let pvd = fs::read_to_string(out.join("run.pvd")).unwrap();
    let mut listed = pvd_files(&pvd);
    listed.sort();
    let want: Vec<String> = expected.iter().map(|f| format!("frames/{f}")).collect();
    assert_eq!(listed, want, "{pvd}");
    assert!(!pvd.to_lowercase().contains("nan"), "{pvd}");

    // The history up to the bad step is kept too, without NaN.
    let csv = fs::read_to_string(out.join("histories/history.csv")).unwrap();
    // A row at t = 0 and after each completed step (history_interval 0).
    assert_eq!(csv.lines().count(), 1 + step, "{csv}");
    assert!(!csv.to_lowercase().contains("nan"), "{csv}");
}

// ------------------------------------------------------------ 6. no overwrite

#[test]
fn a_second_run_needs_force_and_leaves_the_first_untouched() {
    let dir = case_dir(GOOD);
    let run = |extra: &[&str]| {
        let mut args = vec!["run", "case.ron", "--out", "res"];
        args.extend_from_slice(extra);
        ditch(dir.path(), &args)
    };
    let o = run(&["--threads", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let res = dir.path().join("res");
    fs::write(res.join("notes.txt"), "kept beside the output").unwrap();
    let before = snapshot(&res);
    assert!(before.len() > 5, "{before:?}");

    let o = run(&[]);
    let msg = one_error_line(&o);
    assert!(msg.contains("res") && msg.contains("not empty"), "{msg}");
    assert_eq!(snapshot(&res), before, "a refused run changed the folder");

    let o = run(&["--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let after = snapshot(&res);
    assert_eq!(after.keys().collect::<Vec<_>>(), before.keys().collect::<Vec<_>>(), "the same files again");
    assert_eq!(after[Path::new("notes.txt")], b"kept beside the output", "--force removes only the run's own output");
}

// ------------------------------------------------------------------ 7. check

#[test]
fn check_prints_the_estimates_and_writes_nothing() {
    let dir = case_dir(GOOD);
    let before = snapshot(dir.path());
    let o = ditch(dir.path(), &["check", "case.ron"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o), "", "check is quiet on stderr");
    let out = stdout(&o);
    let field = |name: &str| -> String {
        let l = out
            .lines()
            .find(|l| l.trim_start().starts_with(name))
            .unwrap_or_else(|| panic!("no `{name}` line in:\n{out}"));
        l.trim_start()[name.len()..].trim().to_string()
    };
    assert!(out.starts_with("case.ron: valid 2D case"), "{out}");
    // 20 x 10 particles.
    assert_eq!(field("particles"), "200", "{out}");
    // dt = cfl h / (c + v) = 0.25 * 0.015 / (20.139 + 1.981) (h = 1.5 dx by default): the
    // sound speed of the deepest particle (Tait, 0.095 m down) and the speed the water
    // is taken to reach, the front of the column 2 sqrt(g H) with H = 0.1 m
    let dt = field("dt (estimate)");
    let dt_val: f64 = dt.split_whitespace().next().unwrap().parse().unwrap();
    let expected = 0.25 * 0.015 / (20.139 + 2.0 * (9.81f64 * 0.1).sqrt());
    assert!((dt_val / expected - 1.0).abs() < 1e-3, "{out}");
    assert!(dt.contains(" s, set by fluid CFL/force"), "{out}");
    // t_end / dt
    let steps: f64 = field("steps").split_whitespace().next().unwrap().parse().unwrap();
    assert!((steps - 0.005 / dt_val).abs() <= 0.51, "{out}");
    assert!(field("memory").contains("MB"), "{out}");
    let rt = field("run time");
    assert!(rt.contains(" s ") && rt.contains("estimate"), "{out}");
    assert_eq!(snapshot(dir.path()), before, "check wrote something");
    assert_eq!(names(dir.path()), ["case.ron"]);
}

// -------------------------------------------------------------------- 8. run

#[test]
fn a_tiny_run_writes_frames_histories_pvd_and_plots() {
    let dir = case_dir(GOOD);
    let o = ditch(dir.path(), &["run", "case.ron", "--out", "res", "--threads", "1"]);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("200 particles"), "{err}");
    let res = dir.path().join("res");

    // Frames at t = 0, 1, ..., 5 ms, of the fluid and of the plate.
    let frames = names(&res.join("frames"));
    let mut want: Vec<String> =
        (0..6).flat_map(|k| [format!("fluid_{k:06}.vtu"), format!("plate_{k:06}.vtu")]).collect();
    want.sort();
    assert_eq!(frames, want);
    for k in 0..6 {
        assert_clean_frame(&res.join(format!("frames/fluid_{k:06}.vtu")), Some(200));
    }

    // The PVD lists every frame, and nothing that does not exist.
    let pvd = fs::read_to_string(res.join("run.pvd")).unwrap();
    let mut listed = pvd_files(&pvd);
    listed.sort();
    let want: Vec<String> = want.iter().map(|f| format!("frames/{f}")).collect();
    assert_eq!(listed, want, "{pvd}");

    // History: a header of `name [unit]` columns, `t [s]` first, then rows of
    // as many finite numbers.
    let csv = fs::read_to_string(res.join("histories/history.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "t [s]", "{csv}");
    for col in &header {
        let (name, unit) = col.split_once(" [").unwrap_or_else(|| panic!("column `{col}` is not `name [unit]`"));
        assert!(!name.is_empty() && !name.contains(' '), "{col}");
        assert!(unit.ends_with(']') && unit.len() > 1, "{col}");
    }
    for want in ["plate_Fz [N/m]", "centre_p [Pa]", "mass [kg/m]"] {
        assert!(header.contains(&want), "no `{want}` in {header:?}");
    }
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert!(rows.len() >= 5, "{csv}");
    for r in &rows {
        assert_eq!(r.len(), header.len(), "{csv}");
        assert!(r.iter().all(|v| v.is_finite()), "{csv}");
    }

    // One plot per body force Fz and gauge pressure, each a PNG.
    assert_eq!(names(&res.join("plots")), ["centre_p.png", "plate_Fz.png"]);
    for p in ["centre_p.png", "plate_Fz.png"] {
        let png = fs::read(res.join("plots").join(p)).unwrap();
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "{p} is not a PNG");
    }
    // Nothing else at the top: the three folders and the PVD.
    assert_eq!(names(&res), ["frames", "histories", "plots", "run.pvd"]);
}

#[test]
fn a_history_is_plotted_against_its_reference_csv() {
    let plots = r#"    plots: [(column: "centre_p", reference: (file: "ref.csv", label: "theory", x: "T", y: "P",
             x_scale: 0.001, y_scale: 1000.0))],
    output:"#;
    let dir = case_dir(&edit("    output:", plots));
    fs::write(dir.path().join("ref.csv"), "# a reference\nT,P\n1,2\n2,3\n").unwrap();
    let o = ditch(dir.path(), &["run", "case.ron", "--out", "out"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let png = fs::read(dir.path().join("out/plots/centre_p_vs_reference.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));

    let bad = edit("    output:", &plots.replace("column: \"centre_p\"", "column: \"nowhere\""));
    let dir = case_dir(&bad);
    let o = ditch(dir.path(), &["run", "case.ron", "--out", "out"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("no history column `nowhere`"), "{}", stderr(&o));
}
