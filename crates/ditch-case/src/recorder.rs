//! The recorder of a run: history rows at the case's interval (to memory and to a CSV
//! file), frames of the fluid and of every part at the frame interval (VTU files and
//! their PVD series), snapshots of the fluid at asked times, and a progress bar.
//! Columns and frames come from the scene ([`Scene::record`], [`ditch_driver::Part::frame`]),
//! never from a list kept here.

use std::time::Instant;

use ditch_driver::{Observer, Row, Scene};
use ditch_fe::CellNodes;
use ditch_io::history::HistoryWriter;
use ditch_io::pvd::PvdWriter;
use ditch_io::vtu::{self, Cell, Field};
use ditch_io::{Error, OutputDir};
use ditch_kernels::Kernel;
use ditch_math::Vector;

use crate::case::Case;
use crate::run::{RunOptions, Snapshot};

/// History columns (name, unit) and rows, and the snapshots: what a run keeps in memory.
pub(crate) type Kept = (Vec<(String, String)>, Vec<Vec<f64>>, Vec<Snapshot>);

/// Writes and keeps what a run shows, after every step ([`Observer`]).
pub(crate) struct Recorder {
    columns: Vec<(String, String)>,
    rows: Vec<Vec<f64>>,
    row: Row,
    history: Option<HistoryWriter>,
    frames: Option<(OutputDir, PvdWriter)>,
    frame: usize,
    next_frame: f64,
    frame_dt: f64,
    next_row: f64,
    row_dt: f64,
    snap_times: Vec<f64>,
    snapshots: Vec<Snapshot>,
    progress: Option<(indicatif::ProgressBar, Instant, f64)>,
}

impl Recorder {
    /// A recorder for `scene` run to `t_end` as `case` and `opts` say; it records the
    /// initial state at once (the first history row, the first frame).
    pub(crate) fn new<V: Vector, K: Kernel>(
        scene: &Scene<V, K>,
        case: &Case,
        opts: &RunOptions,
        t_end: f64,
    ) -> Result<Self, Error> {
        let mut header = Row::with_header();
        scene.record(&mut header);
        let columns = header.header().unwrap_or_default().to_vec();
        let history = match &opts.out {
            Some(out) => {
                let c: Vec<(&str, &str)> = columns[1..].iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
                Some(HistoryWriter::create(out.history_path("history"), &c, 200)?)
            }
            None => None,
        };
        if opts.progress {
            let names: Vec<&str> = scene.parts.iter().map(|p| p.name()).collect();
            eprintln!("  {} particles; parts {names:?}; to t = {t_end} s", scene.fluid.n_fluid());
        }
        let mut snap_times = opts.snapshots.clone();
        snap_times.sort_by(f64::total_cmp);
        let mut rec = Recorder {
            columns,
            rows: Vec::new(),
            row: Row::values_only(),
            history,
            frames: opts.out.clone().map(|o| {
                let pvd = PvdWriter::new(o.pvd_path("run"));
                (o, pvd)
            }),
            frame: 0,
            next_frame: 0.0,
            frame_dt: case.output.frame_interval,
            next_row: 0.0,
            row_dt: case.output.history_interval,
            snap_times,
            snapshots: Vec::new(),
            progress: opts.progress.then(|| (progress_bar(), Instant::now(), t_end)),
        };
        rec.record(scene)?;
        Ok(rec)
    }

    /// Close the bar, flush the history; what was kept in memory.
    pub(crate) fn finish(mut self) -> Result<Kept, Error> {
        if let Some((bar, _, _)) = &self.progress {
            bar.finish();
        }
        if let Some(h) = &mut self.history {
            h.flush()?;
        }
        Ok((self.columns, self.rows, self.snapshots))
    }

    fn record<V: Vector, K: Kernel>(&mut self, s: &Scene<V, K>) -> Result<(), Error> {
        if s.t >= self.next_row {
            self.row.clear();
            s.record(&mut self.row);
            if let Some(h) = &mut self.history {
                h.push(self.row.values())?;
            }
            self.rows.push(self.row.values().to_vec());
            self.next_row += self.row_dt;
            if self.next_row <= s.t {
                self.next_row = s.t + self.row_dt;
            }
        }
        if self.frame_dt > 0.0 && s.t >= self.next_frame {
            self.write_frame(s)?;
            self.next_frame += self.frame_dt;
        }
        while self.snap_times.first().is_some_and(|&t| s.t >= t) {
            self.snap_times.remove(0);
            self.snapshots.push(snapshot(s));
        }
        if let Some((bar, start, t_end)) = &self.progress
            && s.step % 20 == 0
        {
            bar.set_position((s.t / t_end * 1000.0) as u64);
            let rate = s.step as f64 / start.elapsed().as_secs_f64().max(1e-9);
            bar.set_message(format!("t = {:.4e} s  dt = {:.2e} s  {rate:.0} steps/s", s.t, s.dt));
        }
        Ok(())
    }

    /// One frame: the fluid particles (part 0 of the series), then every part's mesh.
    fn write_frame<V: Vector, K: Kernel>(&mut self, s: &Scene<V, K>) -> Result<(), Error> {
        let Some((out, pvd)) = &mut self.frames else {
            return Ok(());
        };
        let p = &s.fluid.parts;
        let n = p.n_fluid;
        let id: Vec<i64> = p.id[..n].iter().map(|&i| i as i64).collect();
        let file = out.frame_path("fluid", self.frame);
        vtu::write_points(
            &file,
            &vtu::xyz(&p.pos[..n]),
            &[
                Field::vector("velocity", &vtu::xyz(&p.vel_n[..n])),
                Field::scalar("pressure", &p.p[..n]),
                Field::scalar("density", &p.rho_n[..n]),
                Field::scalar("mass", &p.mass[..n]),
                Field::scalar("h", &p.h[..n]),
                Field::int("id", &id),
            ],
        )?;
        pvd.add(s.t, 0, &file)?;
        for (k, part) in s.parts.iter().enumerate() {
            let fr = part.frame();
            let cells: Vec<Cell> = fr.cells.iter().map(cell).collect();
            let points: Vec<Field> = fr.point_fields.iter().map(|(n, v)| Field::vector(n, v)).collect();
            let cell_fields: Vec<Field> = fr.cell_fields.iter().map(|(n, v)| Field::scalar(n, v)).collect();
            let file = out.frame_path(part.name(), self.frame);
            vtu::write_mesh(&file, &fr.points, &cells, &points, &cell_fields)?;
            pvd.add(s.t, k as u32 + 1, &file)?;
        }
        pvd.write()?;
        self.frame += 1;
        Ok(())
    }
}

impl<V: Vector, K: Kernel> Observer<V, K> for Recorder {
    type Error = Error;
    fn after_step(&mut self, scene: &Scene<V, K>) -> Result<(), Error> {
        self.record(scene)
    }
}

/// A part's output cell as a VTU cell (a quad repeating its last node is a triangle).
fn cell(c: &CellNodes) -> Cell {
    match *c {
        CellNodes::Line(n) => Cell::Line(n),
        CellNodes::Quad(n) if n[2] == n[3] => Cell::Triangle([n[0], n[1], n[2]]),
        CellNodes::Quad(n) => Cell::Quad(n),
        CellNodes::Hex(n) => Cell::Hex(n),
    }
}

/// The fluid now, with the kernel-smoothed pressure at each particle.
fn snapshot<V: Vector, K: Kernel>(s: &Scene<V, K>) -> Snapshot {
    let p = &s.fluid.parts;
    let n = p.n_fluid;
    let p_smooth = (0..n).map(|i| s.fluid.sample(p.pos[i], 0.0).map_or(p.p[i], |q| q.p)).collect();
    Snapshot {
        t: s.t,
        pos: vtu::xyz(&p.pos[..n]),
        vel: vtu::xyz(&p.vel_n[..n]),
        p: p.p[..n].to_vec(),
        p_smooth,
        volume: (0..n).map(|i| p.mass[i] / p.rho_n[i]).collect(),
    }
}

fn progress_bar() -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template("  [{bar:30}] {percent:>3}%  {msg}  ETA {eta}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    bar
}
