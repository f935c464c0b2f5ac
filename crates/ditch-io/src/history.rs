//! CSV histories: time series written during a run, and the reader for them
//! and for reference data.
//!
//! A history file has one header line of `name [unit]` columns, the first
//! being `t [s]`, then one row per sample, comma separated, each number
//! written as the shortest decimal that reads back to the same f64:
//!
//! ```text
//! t [s],force_z [N],pressure_p1 [Pa]
//! 0.0,0.0,101325.0
//! 1e-5,12.5,101400.25
//! ```
//!
//! [`read_csv`] reads such files, and reference CSVs too: lines starting with
//! `#` are comments (source, units, notes), blank lines are skipped, the first
//! other line is the header, whose names may or may not carry a `[unit]`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::atomic::check_finite;
use crate::error::{Error, Result, io};

/// Appends rows to a CSV history, flushing every `flush_every` rows (and on
/// [`flush`](Self::flush) and drop), so that a history can be read or
/// plotted while the run goes on and loses at most `flush_every - 1` rows in
/// a crash.
#[derive(Debug)]
pub struct HistoryWriter {
    path: PathBuf,
    out: BufWriter<File>,
    names: Vec<String>,
    flush_every: usize,
    pending: usize,
    rows: usize,
    line: String,
}

impl HistoryWriter {
    /// Create (or truncate) the file and write the header: `t [s]` first, then
    /// each `(name, unit)` of `columns` as `name [unit]` (`name [-]` for an
    /// empty unit). Names must be non-empty and free of `,`, `[`, `]`, `"`
    /// and line breaks. `flush_every` is clamped to at least 1.
    ///
    /// ```
    /// use ditch_io::history::{HistoryWriter, read_csv};
    /// let path = std::env::temp_dir().join(format!("ditch-io-doc-hist-{}.csv", std::process::id()));
    /// let mut h = HistoryWriter::create(&path, &[("force_z", "N")], 10).unwrap();
    /// h.push(&[0.0, 1.5]).unwrap();
    /// h.push(&[1e-3, 2.5]).unwrap();
    /// drop(h); // flushes
    /// let table = read_csv(&path).unwrap();
    /// assert_eq!(table.column("force_z"), Some(&[1.5, 2.5][..]));
    /// assert_eq!(table.unit("t"), Some("s"));
    /// # std::fs::remove_file(&path).unwrap();
    /// ```
    pub fn create(path: impl Into<PathBuf>, columns: &[(&str, &str)], flush_every: usize) -> Result<Self> {
        let path = path.into();
        let mut header = String::from("t [s]");
        for (name, unit) in columns {
            check_column_name(&path, name)?;
            if !unit.is_empty() {
                check_column_name(&path, unit)?;
            }
            if *name == "t" {
                return Err(Error::BadName { path, name: name.to_string(), reason: "`t` is the first column already" });
            }
            let unit = if unit.is_empty() { "-" } else { unit };
            header.push_str(&format!(",{name} [{unit}]"));
        }
        header.push('\n');
        let file = File::create(&path).map_err(io(&path))?;
        let mut out = BufWriter::new(file);
        out.write_all(header.as_bytes()).map_err(io(&path))?;
        out.flush().map_err(io(&path))?;
        Ok(HistoryWriter {
            path,
            out,
            names: std::iter::once("t").chain(columns.iter().map(|c| c.0)).map(String::from).collect(),
            flush_every: flush_every.max(1),
            pending: 0,
            rows: 0,
            line: String::new(),
        })
    }

    /// The file written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Number of rows pushed so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Append one row: `row[0]` is the time, then one value per column given to
    /// [`create`](Self::create). A row of the wrong length or with a non-finite
    /// value is refused (naming the column and the row number) and not written.
    pub fn push(&mut self, row: &[f64]) -> Result<()> {
        if row.len() != self.names.len() {
            return Err(Error::Length {
                path: self.path.clone(),
                array: format!("row {}", self.rows),
                expected: self.names.len(),
                found: row.len(),
            });
        }
        for (c, &v) in row.iter().enumerate() {
            check_finite(&self.path, &self.names[c], self.rows, v)?;
        }
        self.line.clear();
        for (c, v) in row.iter().enumerate() {
            if c > 0 {
                self.line.push(',');
            }
            self.line.push_str(&format!("{v:?}"));
        }
        self.line.push('\n');
        self.out.write_all(self.line.as_bytes()).map_err(io(&self.path))?;
        self.rows += 1;
        self.pending += 1;
        if self.pending >= self.flush_every {
            self.flush()?;
        }
        Ok(())
    }

    /// Write buffered rows to the file now.
    pub fn flush(&mut self) -> Result<()> {
        self.pending = 0;
        self.out.flush().map_err(io(&self.path))
    }
}

impl Drop for HistoryWriter {
    fn drop(&mut self) {
        let _ = self.out.flush();
    }
}

fn check_column_name(path: &Path, name: &str) -> Result<()> {
    let reason = if name.trim().is_empty() {
        Some("empty")
    } else if name.contains([',', '[', ']', '"', '\n', '\r']) {
        Some("contains one of , [ ] \" or a line break")
    } else if name.trim() != name {
        Some("has leading or trailing spaces")
    } else {
        None
    };
    match reason {
        Some(reason) => Err(Error::BadName { path: path.to_path_buf(), name: name.to_string(), reason }),
        None => Ok(()),
    }
}

/// One column of a [`Table`].
#[derive(Clone, Debug, PartialEq)]
pub struct TableColumn {
    /// The name, without the unit (`force_z` for `force_z [N]`).
    pub name: String,
    /// The unit in brackets, if the header gave one.
    pub unit: Option<String>,
    /// The values, one per row.
    pub values: Vec<f64>,
}

/// Columns of numbers read from a CSV file, looked up by name.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// The file read.
    pub path: PathBuf,
    /// The columns, in file order.
    pub columns: Vec<TableColumn>,
}

impl Table {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.values.len())
    }

    /// The column names, in file order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.columns.iter().map(|c| c.name.as_str())
    }

    /// The values of the column called `name` (the name without its unit, or
    /// the full header text `name [unit]`).
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.find(name).map(|c| c.values.as_slice())
    }

    /// Like [`column`](Self::column), but an error naming the file and the
    /// columns present when it is missing.
    pub fn require(&self, name: &str) -> Result<&[f64]> {
        self.column(name).ok_or_else(|| Error::MissingColumn {
            path: self.path.clone(),
            name: name.to_string(),
            available: self.names().collect::<Vec<_>>().join(", "),
        })
    }

    /// The unit of the column called `name`, if its header gave one.
    pub fn unit(&self, name: &str) -> Option<&str> {
        self.find(name).and_then(|c| c.unit.as_deref())
    }

    fn find(&self, name: &str) -> Option<&TableColumn> {
        let name = name.trim();
        self.columns
            .iter()
            .find(|c| c.name == name || c.unit.as_ref().is_some_and(|u| format!("{} [{}]", c.name, u) == name))
    }
}

/// Split `force_z [N]` into (`force_z`, Some(`N`)); a name without brackets has
/// no unit.
fn split_header(field: &str) -> (String, Option<String>) {
    let field = field.trim();
    if let (Some(open), true) = (field.rfind('['), field.ends_with(']')) {
        let name = field[..open].trim().to_string();
        let unit = field[open + 1..field.len() - 1].trim().to_string();
        (name, Some(unit))
    } else {
        (field.to_string(), None)
    }
}

/// Read a CSV of numbers: `#` comment lines and blank lines skipped, the first
/// other line the header, every following line one number per column.
/// Errors name the file, the line and the column.
pub fn read_csv(path: &Path) -> Result<Table> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    parse_csv(path, &text)
}

/// [`read_csv`] on text already in memory; `path` is only used in messages.
pub fn parse_csv(path: &Path, text: &str) -> Result<Table> {
    let bad = |line: usize, message: String| Error::Parse { path: path.to_path_buf(), line, message };
    let mut columns: Vec<TableColumn> = Vec::new();
    let mut have_header = false;
    for (n, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if !have_header {
            for f in &fields {
                let (name, unit) = split_header(f);
                if name.is_empty() {
                    return Err(bad(n + 1, "empty column name in header".into()));
                }
                if columns.iter().any(|c| c.name == name) {
                    return Err(bad(n + 1, format!("column `{name}` appears twice")));
                }
                columns.push(TableColumn { name, unit, values: Vec::new() });
            }
            have_header = true;
            continue;
        }
        if fields.len() != columns.len() {
            return Err(bad(n + 1, format!("{} fields, the header has {}", fields.len(), columns.len())));
        }
        for (c, f) in fields.iter().enumerate() {
            let v: f64 =
                f.parse().map_err(|_| bad(n + 1, format!("`{f}` in column `{}` is not a number", columns[c].name)))?;
            columns[c].values.push(v);
        }
    }
    if !have_header {
        return Err(bad(0, "no header line".into()));
    }
    Ok(Table { path: path.to_path_buf(), columns })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn tmp_file(tag: &str) -> PathBuf {
        std::env::temp_dir().join(format!("ditch-io-{tag}-{}.csv", std::process::id()))
    }

    #[test]
    fn history_round_trip_with_units() {
        let path = tmp_file("hist");
        let mut h = HistoryWriter::create(&path, &[("force_z", "N"), ("energy", "J"), ("ratio", "")], 2).unwrap();
        let rows = [[0.0, 0.0, 1.0, 0.5], [1e-5, -12.25, 1.0000000000000002, 1.0 / 3.0], [2e-5, 6.02e23, 5e-324, 0.1]];
        for r in &rows {
            h.push(r).unwrap();
        }
        assert_eq!(h.rows(), 3);
        // Two rows flushed, the third still buffered.
        let partial = std::fs::read_to_string(&path).unwrap();
        assert_eq!(partial.lines().count(), 3);
        assert_eq!(partial.lines().next().unwrap(), "t [s],force_z [N],energy [J],ratio [-]");
        drop(h);
        let t = read_csv(&path).unwrap();
        assert_eq!(t.rows(), 3);
        assert_eq!(t.names().collect::<Vec<_>>(), ["t", "force_z", "energy", "ratio"]);
        assert_eq!(t.unit("force_z"), Some("N"));
        assert_eq!(t.unit("ratio"), Some("-"));
        for (c, name) in ["t", "force_z", "energy", "ratio"].iter().enumerate() {
            let col: Vec<f64> = rows.iter().map(|r| r[c]).collect();
            assert_eq!(t.column(name).unwrap(), col.as_slice(), "{name}");
        }
        assert_eq!(t.column("force_z [N]"), t.column("force_z"));
        let e = t.require("force_x").unwrap_err().to_string();
        assert!(e.contains("force_x") && e.contains("force_z"), "{e}");
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn refuses_bad_rows_and_names() {
        let path = tmp_file("hist-bad");
        let mut h = HistoryWriter::create(&path, &[("p", "Pa")], 1).unwrap();
        let e = h.push(&[0.0, f64::NAN]).unwrap_err();
        assert!(matches!(&e, Error::NonFinite { array, index: 0, .. } if array == "p"), "{e}");
        assert!(matches!(h.push(&[0.0]), Err(Error::Length { .. })));
        h.push(&[0.0, 1.0]).unwrap();
        assert_eq!(h.rows(), 1);
        drop(h);
        assert_eq!(read_csv(&path).unwrap().rows(), 1);
        for cols in [&[("a,b", "N")][..], &[("", "N")], &[("a", "N]")], &[("t", "s")]] {
            assert!(HistoryWriter::create(&path, cols, 1).is_err(), "{cols:?}");
        }
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn reads_reference_csv_with_comments() {
        let text = "# Martin & Moyce 1952, n^2 = 2\n# columns: time and front\n\n\
                    T, Z\n0.0, 1.0\n 0.41 ,1.11\n# mid comment\n0.84,1.22\n";
        let t = parse_csv(Path::new("ref.csv"), text).unwrap();
        assert_eq!(t.column("T"), Some(&[0.0, 0.41, 0.84][..]));
        assert_eq!(t.column("Z"), Some(&[1.0, 1.11, 1.22][..]));
        assert_eq!(t.unit("Z"), None);
    }

    #[test]
    fn parse_errors_name_line_and_column() {
        let e = parse_csv(Path::new("r.csv"), "# c\nx [m],y [m]\n1,2\n3,abc\n").unwrap_err();
        let s = e.to_string();
        assert!(s.starts_with("r.csv:4:") && s.contains("`y`"), "{s}");
        let e = parse_csv(Path::new("r.csv"), "x,y\n1,2,3\n").unwrap_err();
        assert!(e.to_string().starts_with("r.csv:2:"), "{e}");
        assert!(parse_csv(Path::new("r.csv"), "# only comments\n").is_err());
        assert!(parse_csv(Path::new("r.csv"), "x,x\n").is_err());
    }

    proptest! {
        #[test]
        fn any_finite_row_round_trips(rows in prop::collection::vec(
            prop::array::uniform3(prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO), 0..20)) {
            let path = std::env::temp_dir().join(format!(
                "ditch-io-prop-{}-{:?}.csv", std::process::id(), std::thread::current().id()));
            let mut h = HistoryWriter::create(&path, &[("a", "m"), ("b", "kg")], 7).unwrap();
            for r in &rows {
                h.push(r).unwrap();
            }
            drop(h);
            let t = read_csv(&path).unwrap();
            prop_assert_eq!(t.rows(), rows.len());
            for (c, name) in ["t", "a", "b"].iter().enumerate() {
                let col: Vec<f64> = rows.iter().map(|r| r[c]).collect();
                prop_assert_eq!(t.column(name).unwrap(), col.as_slice());
            }
            std::fs::remove_file(&path).unwrap();
        }
    }
}
