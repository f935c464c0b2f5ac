//! PVD time series: the index ParaView opens to play the frames with their
//! physical time.
//!
//! [`PvdWriter`] keeps the list of `(time, part, file)` entries and rewrites the
//! whole `.pvd` (write-then-rename) after each [`PvdWriter::add`], so the file
//! on disk is always complete and ParaView can open the series while the run
//! goes on. File names are stored relative to the `.pvd` file's folder.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::atomic::{check_finite, write_atomically};
use crate::error::{Error, Result, io};

/// One `<DataSet>` entry of a PVD collection.
#[derive(Clone, Debug, PartialEq)]
pub struct PvdEntry {
    /// Physical time of the frame, in seconds.
    pub time: f64,
    /// Part number (0 fluid, 1.. structures, by the caller's numbering); ParaView
    /// shows each part as a block.
    pub part: u32,
    /// The frame file, relative to the `.pvd` file's folder, with `/` separators.
    pub file: String,
}

/// Writer of a PVD collection, rewritten after each frame.
///
/// ```
/// use ditch_io::pvd::PvdWriter;
/// let dir = std::env::temp_dir().join(format!("ditch-io-doc-pvd-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let mut pvd = PvdWriter::new(dir.join("run.pvd"));
/// pvd.add(0.0, 0, "frames/fluid_000000.vtu").unwrap();
/// pvd.add(1e-3, 0, "frames/fluid_000001.vtu").unwrap();
/// let text = std::fs::read_to_string(dir.join("run.pvd")).unwrap();
/// assert!(text.contains(r#"<DataSet timestep="0.001" part="0" file="frames/fluid_000001.vtu"/>"#));
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
#[derive(Clone, Debug)]
pub struct PvdWriter {
    path: PathBuf,
    entries: Vec<PvdEntry>,
}

impl PvdWriter {
    /// A writer for the collection at `path` (conventionally `<run>/<name>.pvd`).
    /// Nothing is written until the first [`add`](Self::add).
    pub fn new(path: impl Into<PathBuf>) -> Self {
        PvdWriter { path: path.into(), entries: Vec::new() }
    }

    /// The `.pvd` file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The entries so far, in the order added.
    pub fn entries(&self) -> &[PvdEntry] {
        &self.entries
    }

    /// Add a frame and rewrite the `.pvd` file atomically.
    ///
    /// `file` may be relative to the `.pvd` folder or a path inside it (then it
    /// is made relative). A non-finite `time` or a file name with XML-special
    /// characters is refused and the entry is not added.
    pub fn add(&mut self, time: f64, part: u32, file: impl AsRef<Path>) -> Result<()> {
        check_finite(&self.path, "timestep", self.entries.len(), time)?;
        let file = self.relative(file.as_ref());
        crate::vtu::check_name(&self.path, &file)?;
        self.entries.push(PvdEntry { time, part, file });
        if let Err(e) = self.write() {
            self.entries.pop();
            return Err(e);
        }
        Ok(())
    }

    /// Rewrite the `.pvd` file from the current entries.
    pub fn write(&self) -> Result<()> {
        let text = self.to_xml();
        write_atomically(&self.path, |w| w.write_all(text.as_bytes()).map_err(io(&self.path)))
    }

    /// The XML text of the collection.
    pub fn to_xml(&self) -> String {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n\
             <VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for e in &self.entries {
            // `{:?}` prints the shortest decimal that reads back to the same f64.
            s.push_str(&format!("    <DataSet timestep=\"{:?}\" part=\"{}\" file=\"{}\"/>\n", e.time, e.part, e.file));
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        s
    }

    fn relative(&self, file: &Path) -> String {
        let base = self.path.parent().unwrap_or(Path::new(""));
        let rel = if base.as_os_str().is_empty() { file } else { file.strip_prefix(base).unwrap_or(file) };
        rel.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
    }
}

/// Parse the entries of a `.pvd` file written by [`PvdWriter`] (or any PVD whose
/// `DataSet` elements carry `timestep`, `part` and `file` attributes).
pub fn read_pvd(path: &Path) -> Result<Vec<PvdEntry>> {
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let Some(start) = line.find("<DataSet") else {
            continue;
        };
        let tag = &line[start..];
        let bad = |message: String| Error::Parse { path: path.to_path_buf(), line: n + 1, message };
        let attr = |name: &str| -> Result<&str> {
            let key = format!(" {name}=\"");
            let i = tag.find(&key).ok_or_else(|| bad(format!("DataSet without `{name}`")))? + key.len();
            let j = tag[i..].find('"').ok_or_else(|| bad(format!("unterminated `{name}`")))?;
            Ok(&tag[i..i + j])
        };
        let time = attr("timestep")?;
        let time = time.parse().map_err(|_| bad(format!("timestep `{time}` is not a number")))?;
        let part = attr("part").unwrap_or("0");
        let part = part.parse().map_err(|_| bad(format!("part `{part}` is not an integer")))?;
        out.push(PvdEntry { time, part, file: attr("file")?.to_string() });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ditch-io-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn rewritten_after_each_frame_and_read_back() {
        let dir = tmp("pvd");
        let path = dir.join("run.pvd");
        let mut pvd = PvdWriter::new(&path);
        assert!(!path.exists());
        pvd.add(0.0, 0, dir.join("frames").join("fluid_000000.vtu")).unwrap();
        let one = std::fs::read_to_string(&path).unwrap();
        assert_eq!(one.matches("<DataSet").count(), 1);
        assert!(one.ends_with("</VTKFile>\n"));
        pvd.add(0.0, 1, "frames/shell_000000.vtu").unwrap();
        pvd.add(2.5e-7, 0, "frames/fluid_000001.vtu").unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\""));
        assert!(text.contains("<DataSet timestep=\"0.0\" part=\"0\" file=\"frames/fluid_000000.vtu\"/>"));
        assert!(text.contains("timestep=\"2.5e-7\" part=\"0\""));
        let back = read_pvd(&path).unwrap();
        assert_eq!(back, pvd.entries());
        assert_eq!(back[2].time, 2.5e-7);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn refuses_nan_time_and_keeps_file() {
        let dir = tmp("pvd-nan");
        let path = dir.join("run.pvd");
        let mut pvd = PvdWriter::new(&path);
        pvd.add(0.1, 0, "a.vtu").unwrap();
        let e = pvd.add(f64::NAN, 0, "b.vtu").unwrap_err();
        assert!(e.to_string().contains("timestep"), "{e}");
        assert!(pvd.add(0.2, 0, "a&b.vtu").is_err());
        assert_eq!(pvd.entries().len(), 1);
        assert_eq!(read_pvd(&path).unwrap().len(), 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
