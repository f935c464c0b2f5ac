//! Running a case: the observer that writes frames and histories and keeps
//! them in memory, and the dispatch over dimension and kernel.

use std::time::Instant;

use ditch_driver::{Observer, RunError, Scene};
use ditch_fe::CellNodes;
use ditch_kernels::{CubicSpline, Kernel, Wendland};
use ditch_math::{DVec2, DVec3, Face, Vector};

use crate::build::{Geometry, build};
use crate::case::{Case, KernelChoice};
use crate::history::HistoryWriter;
use crate::pvd::PvdWriter;
use crate::vtu::{self, Cell, Field};
use crate::{Error, OutputDir};

/// Options of one run besides the case.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Where frames and histories go; `None` keeps results in memory only.
    pub out: Option<OutputDir>,
    /// Stop at this time instead of the case's `t_end`.
    pub t_end: Option<f64>,
    /// Times at which to keep a [`Snapshot`] of the fluid.
    pub snapshots: Vec<f64>,
    /// Print progress to stderr.
    pub progress: bool,
}

/// The fluid at one instant: per fluid particle, position, velocity, pressure and
/// its kernel-smoothed (Shepard-interpolated) pressure.
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    /// Time [s].
    pub t: f64,
    /// Positions (x, y, z) [m].
    pub pos: Vec<[f64; 3]>,
    /// Velocities [m/s].
    pub vel: Vec<[f64; 3]>,
    /// Pressures [Pa].
    pub p: Vec<f64>,
    /// Kernel-smoothed pressure at each particle [Pa].
    pub p_smooth: Vec<f64>,
    /// Volumes m / rho [m^3] (m^2 in 2D).
    pub volume: Vec<f64>,
}

/// What a run produced.
#[derive(Debug)]
pub struct RunOutcome {
    /// History column names and units, `t [s]` first.
    pub columns: Vec<(String, String)>,
    /// History rows.
    pub rows: Vec<Vec<f64>>,
    /// Snapshots at the requested times.
    pub snapshots: Vec<Snapshot>,
    /// Fluid particles.
    pub particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of the time loop [s].
    pub wall_s: f64,
    /// Why the run stopped early, if it did.
    pub error: Option<String>,
    /// Steps whose size each limit set ([`ditch_driver::Scene::dt_limits`]).
    pub dt_limits: Vec<(&'static str, u64)>,
}

impl RunOutcome {
    /// A history column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|(n, _)| n == name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }

    /// Particle-steps per second / 1e6.
    pub fn mipps(&self) -> f64 {
        self.particles as f64 * self.steps as f64 / self.wall_s.max(1e-12) / 1e6
    }

    /// What set the step sizes, e.g. `fluid CFL/force 71 %, structure 29 %` (limits
    /// that set none are left out).
    pub fn dt_summary(&self) -> String {
        let total = self.dt_limits.iter().map(|l| l.1).sum::<u64>().max(1) as f64;
        let parts: Vec<String> = self
            .dt_limits
            .iter()
            .filter(|l| l.1 > 0)
            .map(|(name, k)| format!("{name} {:.0} %", 100.0 * *k as f64 / total))
            .collect();
        parts.join(", ")
    }
}

/// Run a case to its end (or `opts.t_end`).
pub fn run_case(case: &Case, opts: RunOptions) -> Result<RunOutcome, String> {
    match (case.dim, case.kernel) {
        (2, KernelChoice::Wendland) => run::<DVec2, Wendland>(case, opts),
        (2, KernelChoice::CubicSpline) => run::<DVec2, CubicSpline>(case, opts),
        (_, KernelChoice::Wendland) => run::<DVec3, Wendland>(case, opts),
        (_, KernelChoice::CubicSpline) => run::<DVec3, CubicSpline>(case, opts),
    }
}

struct Recorder {
    columns: Vec<(String, String)>,
    rows: Vec<Vec<f64>>,
    row: Vec<f64>,
    history: Option<HistoryWriter>,
    out: Option<OutputDir>,
    pvd: Option<PvdWriter>,
    frame: usize,
    next_frame: f64,
    frame_dt: f64,
    next_row: f64,
    row_dt: f64,
    snap_times: Vec<f64>,
    snapshots: Vec<Snapshot>,
    progress: Option<(indicatif::ProgressBar, Instant, f64)>,
}

fn columns<V: Vector, K: Kernel>(scene: &Scene<V, K>) -> Vec<(String, String)> {
    let w = V::DIM == 2;
    let (force, mass, energy) = if w { ("N/m", "kg/m", "J/m") } else { ("N", "kg", "J") };
    let impulse = if w { "N s/m" } else { "N s" };
    let axes: &[&str] = if w { &["x", "z"] } else { &["x", "y", "z"] };
    let mut c = vec![("t".to_string(), "s".to_string()), ("dt".into(), "s".into())];
    for b in &scene.bodies {
        for a in axes {
            c.push((format!("{}_F{a}", b.name), force.into()));
        }
        c.push((format!("{}_wetted", b.name), if w { "m" } else { "m^2" }.into()));
    }
    for part in &scene.parts {
        let n = &part.name;
        for a in axes {
            c.push((format!("{n}_F{a}"), force.into()));
        }
        for a in axes {
            c.push((format!("{n}_impulse_{a}"), impulse.into()));
            c.push((format!("{n}_fluid_impulse_{a}"), impulse.into()));
            c.push((format!("{n}_momentum_{a}"), impulse.into()));
        }
        for e in ["contact_work", "fluid_work", "kinetic", "internal", "plastic", "hourglass", "external_work"] {
            c.push((format!("{n}_{e}"), energy.into()));
        }
        for pr in &part.probes {
            for a in axes {
                c.push((format!("{}_u{a}", pr.name), "m".into()));
            }
            c.push((format!("{}_strain_outer", pr.name), "-".into()));
            c.push((format!("{}_strain_inner", pr.name), "-".into()));
            c.push((format!("{}_pressure", pr.name), "Pa".into()));
        }
    }
    for g in &scene.gauges {
        c.push((format!("{}_p", g.name), "Pa".into()));
    }
    c.push(("mass".into(), mass.into()));
    c.push(("rho_mean".into(), "kg/m^3".into()));
    c.push(("kinetic".into(), energy.into()));
    c.push(("potential".into(), energy.into()));
    c.push(("x_max".into(), "m".into()));
    c.push(("z_max".into(), "m".into()));
    c
}

impl Recorder {
    fn fill_row<V: Vector, K: Kernel>(&mut self, s: &Scene<V, K>) {
        let p = &s.fluid.parts;
        let n = p.n_fluid;
        self.row.clear();
        self.row.push(s.t);
        self.row.push(s.dt);
        for b in &s.bodies {
            for a in 0..V::DIM {
                self.row.push(b.force[a]);
            }
            self.row.push(b.wetted());
        }
        for part in &s.parts {
            for a in 0..V::DIM {
                self.row.push(part.force[a]);
            }
            let momentum = part.momentum();
            for a in 0..V::DIM {
                self.row.push(part.impulse[a]);
                self.row.push(part.fluid_impulse[a]);
                self.row.push(momentum[a]);
            }
            let e = part.structure.energies();
            // before the first step the kinetic energy is that of the initial velocities
            let kinetic = if part.structure.time() == 0.0 { e.initial_kinetic } else { e.kinetic };
            self.row.extend([part.work, part.fluid_work, kinetic, e.internal, e.plastic, e.hourglass, e.external_work]);
            for pr in &part.probes {
                let u = part.structure.node_displacement(pr.node);
                for a in 0..V::DIM {
                    self.row.push(u[a]);
                }
                self.row.extend(part.structure.gauge_strains(pr.element));
                self.row.push(part.structure.cell_pressure(pr.element));
            }
        }
        for k in 0..s.gauges.len() {
            self.row.push(s.gauge_pressure(k));
        }
        let g = -s.fluid.gravity.vertical();
        self.row.push(p.total_mass());
        self.row.push(p.rho_n[..n].iter().sum::<f64>() / n as f64);
        self.row.push(p.kinetic_energy());
        self.row.push(p.potential_energy(g));
        self.row.push(p.pos[..n].iter().map(|x| x[0]).fold(f64::NEG_INFINITY, f64::max));
        self.row.push(p.pos[..n].iter().map(|x| x.vertical()).fold(f64::NEG_INFINITY, f64::max));
    }

    fn write_frame<V: Vector, K: Kernel>(&mut self, s: &Scene<V, K>) -> Result<(), Error> {
        let (Some(out), Some(pvd)) = (&self.out, &mut self.pvd) else {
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
        for (k, b) in s.bodies.iter().enumerate() {
            let nv = <V::Face as Face<V>>::NV;
            let cells: Vec<Cell> = b
                .surface
                .faces
                .iter()
                .map(|f| {
                    if nv == 2 {
                        Cell::Line([f[0] as usize, f[1] as usize])
                    } else {
                        Cell::Triangle([f[0] as usize, f[1] as usize, f[2] as usize])
                    }
                })
                .collect();
            let file = out.frame_path(&b.name, self.frame);
            let force = vtu::xyz(&b.surface.node_force);
            vtu::write_mesh(
                &file,
                &vtu::xyz(&b.surface.nodes),
                &cells,
                &[Field::vector("contact_force", &force)],
                &[],
            )?;
            pvd.add(s.t, k as u32 + 1, &file)?;
        }
        let nb = s.bodies.len() as u32 + 1;
        for (k, part) in s.parts.iter().enumerate() {
            let fr = part.structure.fields();
            let cells: Vec<Cell> = fr
                .cells
                .iter()
                .map(|c| match *c {
                    CellNodes::Line(n) => Cell::Line(n),
                    CellNodes::Quad(n) if n[2] == n[3] => Cell::Triangle([n[0], n[1], n[2]]),
                    CellNodes::Quad(n) => Cell::Quad(n),
                    CellNodes::Hex(n) => Cell::Hex(n),
                })
                .collect();
            let force = vtu::xyz(&part.surface.node_force);
            let mut points: Vec<Field> = fr.point_fields.iter().map(|(n, v)| Field::vector(n, v)).collect();
            points.push(Field::vector("contact_force", &force));
            let cell_fields: Vec<Field> = fr.cell_fields.iter().map(|(n, v)| Field::scalar(n, v)).collect();
            let file = out.frame_path(&part.name, self.frame);
            vtu::write_mesh(&file, &fr.points, &cells, &points, &cell_fields)?;
            pvd.add(s.t, nb + k as u32, &file)?;
        }
        pvd.write()?;
        self.frame += 1;
        Ok(())
    }

    fn snapshot<V: Vector, K: Kernel>(&mut self, s: &Scene<V, K>) {
        let p = &s.fluid.parts;
        let n = p.n_fluid;
        let p_smooth = (0..n).map(|i| s.fluid.sample(p.pos[i], 0.0).map_or(p.p[i], |q| q.p)).collect();
        self.snapshots.push(Snapshot {
            t: s.t,
            pos: vtu::xyz(&p.pos[..n]),
            vel: vtu::xyz(&p.vel_n[..n]),
            p: p.p[..n].to_vec(),
            p_smooth,
            volume: (0..n).map(|i| p.mass[i] / p.rho_n[i]).collect(),
        });
    }

    fn record<V: Vector, K: Kernel>(&mut self, s: &Scene<V, K>) -> Result<(), Error> {
        if s.t >= self.next_row {
            self.fill_row(s);
            if let Some(h) = &mut self.history {
                h.push(&self.row)?;
            }
            self.rows.push(self.row.clone());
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
            self.snapshot(s);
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
}

impl<V: Vector, K: Kernel> Observer<V, K> for Recorder {
    fn after_step(&mut self, scene: &Scene<V, K>) -> Result<(), String> {
        self.record(scene).map_err(|e| e.to_string())
    }
}

fn run<V: Geometry, K: Kernel>(case: &Case, opts: RunOptions) -> Result<RunOutcome, String> {
    run_scene(case, build::<V, K>(case)?, opts)
}

/// Run a scene built from `case` (by [`build`], then changed: an initial field the case
/// file cannot state, say) to the case's end, recording as [`run_case`] does.
pub fn run_scene<V: Vector, K: Kernel>(
    case: &Case,
    mut scene: Scene<V, K>,
    opts: RunOptions,
) -> Result<RunOutcome, String> {
    let t_end = opts.t_end.unwrap_or(case.t_end);
    let cols = columns(&scene);
    let history = match &opts.out {
        Some(out) => {
            let c: Vec<(&str, &str)> = cols[1..].iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
            Some(HistoryWriter::create(out.history_path("history"), &c, 200).map_err(|e| e.to_string())?)
        }
        None => None,
    };
    let mut snap_times = opts.snapshots.clone();
    snap_times.sort_by(f64::total_cmp);
    let mut rec = Recorder {
        columns: cols,
        rows: Vec::new(),
        row: Vec::new(),
        history,
        pvd: opts.out.as_ref().map(|o| PvdWriter::new(o.pvd_path("run"))),
        out: opts.out,
        frame: 0,
        next_frame: 0.0,
        frame_dt: case.output.frame_interval,
        next_row: 0.0,
        row_dt: case.output.history_interval,
        snap_times,
        snapshots: Vec::new(),
        progress: opts.progress.then(|| {
            let bar = indicatif::ProgressBar::new(1000);
            bar.set_style(
                indicatif::ProgressStyle::with_template("  [{bar:30}] {percent:>3}%  {msg}  ETA {eta}")
                    .expect("a valid template")
                    .progress_chars("=> "),
            );
            (bar, Instant::now(), t_end)
        }),
    };
    rec.record(&scene).map_err(|e| e.to_string())?;
    let start = Instant::now();
    let result = scene.run(t_end, &mut rec);
    let wall_s = start.elapsed().as_secs_f64();
    if let Some((bar, _, _)) = &rec.progress {
        bar.finish();
    }
    if let Some(h) = &mut rec.history {
        h.flush().map_err(|e| e.to_string())?;
    }
    let error = match result {
        Ok(()) => None,
        Err(RunError::Scene(e)) => Some(e.to_string()),
        Err(e @ RunError::Observer(_)) => return Err(e.to_string()),
    };
    Ok(RunOutcome {
        columns: rec.columns,
        rows: rec.rows,
        snapshots: rec.snapshots,
        particles: scene.fluid.n_fluid(),
        steps: scene.step,
        wall_s,
        error,
        dt_limits: scene.dt_limits().to_vec(),
    })
}
