//! The run folder: where frames, histories and plots of one run go.
//!
//! ```text
//! <root>/
//!   <name>.pvd          time series index (see [`crate::pvd`])
//!   frames/             <part>_<index>.vtu, one per frame and per part
//!   histories/          <name>.csv
//!   plots/              <name>.png
//! ```
//!
//! [`OutputDir::create`] refuses a folder that exists and is not empty, so a
//! run never mixes its frames with an older one's. With `force` it clears the
//! old output first: the `frames/`, `histories/` and `plots/` folders, the
//! `.pvd` files and the hidden temporary files this crate writes, and nothing
//! else (a case file or notes kept beside the output stay). What it removed is
//! listed by [`OutputDir::cleared`], for the program to say so.

use std::fs;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result, io};

/// A created run folder with its `frames/`, `histories/` and `plots/`.
#[derive(Clone, Debug)]
pub struct OutputDir {
    root: PathBuf,
    cleared: Vec<PathBuf>,
}

impl OutputDir {
    /// Sub-folder of the frames.
    pub const FRAMES: &'static str = "frames";
    /// Sub-folder of the CSV histories.
    pub const HISTORIES: &'static str = "histories";
    /// Sub-folder of the PNG plots.
    pub const PLOTS: &'static str = "plots";

    /// Create the run folder `root` (and its parents) with its sub-folders.
    ///
    /// An existing empty folder is used as it is. An existing non-empty one is
    /// refused with [`Error::NotEmpty`] unless `force` is set; then its old
    /// output is removed as the module docs say, and listed in
    /// [`cleared`](Self::cleared).
    ///
    /// ```
    /// use ditch_io::{Error, OutputDir};
    /// let root = std::env::temp_dir().join(format!("ditch-io-doc-out-{}", std::process::id()));
    /// # let _ = std::fs::remove_dir_all(&root);
    /// let out = OutputDir::create(&root, false).unwrap();
    /// std::fs::write(out.frame_path("fluid", 0), b"old").unwrap();
    /// assert!(matches!(OutputDir::create(&root, false), Err(Error::NotEmpty { .. })));
    /// let out = OutputDir::create(&root, true).unwrap();
    /// assert_eq!(out.cleared().len(), 3); // frames/, histories/, plots/
    /// assert!(!out.frame_path("fluid", 0).exists());
    /// # std::fs::remove_dir_all(&root).unwrap();
    /// ```
    pub fn create(root: impl Into<PathBuf>, force: bool) -> Result<Self> {
        let root = root.into();
        let mut cleared = Vec::new();
        if root.exists() {
            if !root.is_dir() {
                return Err(Error::Io {
                    path: root,
                    source: std::io::Error::new(std::io::ErrorKind::AlreadyExists, "exists and is not a folder"),
                });
            }
            let entries: Vec<PathBuf> = fs::read_dir(&root)
                .map_err(io(&root))?
                .map(|e| e.map(|e| e.path()).map_err(io(&root)))
                .collect::<Result<_>>()?;
            if !entries.is_empty() {
                if !force {
                    return Err(Error::NotEmpty { path: root, entries: entries.len() });
                }
                let mut entries = entries;
                entries.sort();
                for p in entries {
                    if is_ours(&p) {
                        remove(&p)?;
                        cleared.push(p);
                    }
                }
            }
        }
        for sub in [Self::FRAMES, Self::HISTORIES, Self::PLOTS] {
            let d = root.join(sub);
            fs::create_dir_all(&d).map_err(io(&d))?;
        }
        Ok(OutputDir { root, cleared })
    }

    /// The run folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// What [`create`](Self::create) removed with `force` (empty otherwise).
    pub fn cleared(&self) -> &[PathBuf] {
        &self.cleared
    }

    /// `<root>/frames`.
    pub fn frames(&self) -> PathBuf {
        self.root.join(Self::FRAMES)
    }

    /// `<root>/histories`.
    pub fn histories(&self) -> PathBuf {
        self.root.join(Self::HISTORIES)
    }

    /// `<root>/plots`.
    pub fn plots(&self) -> PathBuf {
        self.root.join(Self::PLOTS)
    }

    /// `<root>/frames/<part>_<index, 6 digits>.vtu`, e.g. `frames/fluid_000042.vtu`.
    pub fn frame_path(&self, part: &str, index: usize) -> PathBuf {
        self.frames().join(format!("{part}_{index:06}.vtu"))
    }

    /// `<root>/histories/<name>.csv`.
    pub fn history_path(&self, name: &str) -> PathBuf {
        self.histories().join(format!("{name}.csv"))
    }

    /// `<root>/plots/<name>.png`.
    pub fn plot_path(&self, name: &str) -> PathBuf {
        self.plots().join(format!("{name}.png"))
    }

    /// `<root>/<name>.pvd`; its entries name frames as `frames/...`.
    pub fn pvd_path(&self, name: &str) -> PathBuf {
        self.root.join(format!("{name}.pvd"))
    }
}

/// Entries of a run folder that a run writes: the three sub-folders, `.pvd`
/// files and this crate's hidden temporaries (`.<name>.tmp`, `.<name>.tmp.png`).
fn is_ours(p: &Path) -> bool {
    let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    [OutputDir::FRAMES, OutputDir::HISTORIES, OutputDir::PLOTS].contains(&name.as_str())
        || name.ends_with(".pvd")
        || (name.starts_with('.') && (name.ends_with(".tmp") || name.ends_with(".tmp.png")))
}

fn remove(p: &Path) -> Result<()> {
    let meta = fs::symlink_metadata(p).map_err(io(p))?;
    if meta.is_dir() { fs::remove_dir_all(p).map_err(io(p)) } else { fs::remove_file(p).map_err(io(p)) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ditch-io-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn creates_layout_and_paths() {
        let base = tmp("out-new");
        let root = base.join("nested").join("run");
        let out = OutputDir::create(&root, false).unwrap();
        for d in [out.frames(), out.histories(), out.plots()] {
            assert!(d.is_dir(), "{}", d.display());
        }
        assert_eq!(out.frame_path("fluid", 42), root.join("frames").join("fluid_000042.vtu"));
        assert_eq!(out.history_path("forces"), root.join("histories/forces.csv"));
        assert_eq!(out.plot_path("forces"), root.join("plots/forces.png"));
        assert_eq!(out.pvd_path("run"), root.join("run.pvd"));
        assert!(out.cleared().is_empty());
        // Existing but empty: accepted without force.
        fs::remove_dir_all(&root).unwrap();
        fs::create_dir_all(&root).unwrap();
        OutputDir::create(&root, false).unwrap();
        fs::remove_dir_all(&base).unwrap();
    }

    #[test]
    fn refuses_non_empty_and_force_clears_only_output() {
        let root = tmp("out-force");
        let out = OutputDir::create(&root, false).unwrap();
        fs::write(out.frame_path("fluid", 0), b"x").unwrap();
        fs::write(out.history_path("h"), b"x").unwrap();
        fs::write(out.pvd_path("run"), b"x").unwrap();
        fs::write(root.join(".run.pvd.tmp"), b"x").unwrap();
        fs::write(root.join("case.ron"), b"keep me").unwrap();

        let e = OutputDir::create(&root, false).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, Error::NotEmpty { entries: 6, .. }), "{msg}");
        assert!(msg.contains(&root.display().to_string()), "{msg}");
        assert!(out.frame_path("fluid", 0).exists(), "nothing removed without force");

        let out = OutputDir::create(&root, true).unwrap();
        let cleared: Vec<String> =
            out.cleared().iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
        assert_eq!(cleared, [".run.pvd.tmp", "frames", "histories", "plots", "run.pvd"]);
        assert!(!out.frame_path("fluid", 0).exists());
        assert!(out.frames().is_dir());
        assert_eq!(fs::read(root.join("case.ron")).unwrap(), b"keep me");
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn refuses_a_file() {
        let root = tmp("out-file");
        fs::write(&root, b"x").unwrap();
        let e = OutputDir::create(&root, true).unwrap_err();
        assert!(e.to_string().contains("not a folder"), "{e}");
        fs::remove_file(&root).unwrap();
    }
}
