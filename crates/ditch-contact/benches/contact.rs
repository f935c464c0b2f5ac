//! Contact throughput: 100,000 SPH particles (slaves) under a flat plate of master faces,
//! the slave layer of a ditching or slamming case. Particles sit on a lattice of
//! dx = 5 mm below and around the plate, the top row 0.3 dx under it, inside the contact
//! thickness t = dx/2 (those are in contact); the rows beneath are not.
//!
//! - 2D: a 1 m plate of 400 segments (faces of dx/2) over a layer 2 m wide, 400 x 250 particles.
//! - 3D: a 0.4 m x 0.4 m plate of 12,800 triangles (quads of dx split in two) over a layer
//!   0.5 m x 0.5 m, 100 x 100 x 10 particles.
//!
//! `penalty_100k` times `Contact::apply` (face grid rebuild, nearest-face search for every
//! slave, forces and reactions): `2d` and `3d` on the one-sided plate, `2d_shell` and
//! `3d_shell` on the same plate as a shell mid-surface of half thickness 0.5 mm (two-sided:
//! the side memory by particle id, free edges at its rim); `tied_100k` times
//! `TiedContact::apply` on the same plate with
//! the top row tied (the id map over every slave, then the ties). Throughput is in particles.
//! Threads: rayon's default pool (`RAYON_NUM_THREADS` sets it), printed at the start.
#![allow(missing_docs)] // criterion_group! generates an undocumented function

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group, criterion_main, measurement::WallTime};
use ditch_contact::{Contact, ContactParams, MasterSurface, Slaves, TiedContact, TiedParams};
use ditch_math::{DVec2, DVec3, Vector};

const DX: f64 = 0.005;
const RHO: f64 = 1000.0;
const C0: f64 = 50.0;

/// A plate and its slave layer.
struct Case<V> {
    plate: MasterSurface<V>,
    pos: Vec<V>,
    vel: Vec<V>,
    mass: Vec<f64>,
    ids: Vec<u32>,
}

impl<V: Vector> Case<V> {
    /// Particles on the lattice of `counts` (one count per axis) from `lo`, the vertical
    /// axis counted down from 0.3 dx under the plate at height 0.
    fn new(plate: MasterSurface<V>, lo: V, counts: &[usize]) -> Self {
        let n: usize = counts.iter().product();
        let pos: Vec<V> = (0..n)
            .map(|k| {
                let (mut x, mut k) = (V::ZERO, k);
                for (a, &m) in counts.iter().enumerate() {
                    let i = (k % m) as f64;
                    x[a] = if a + 1 == V::DIM { -(0.3 + i) * DX } else { lo[a] + (i + 0.5) * DX };
                    k /= m;
                }
                x
            })
            .collect();
        let mass = vec![RHO * DX.powi(V::DIM as i32); n];
        Self { plate, vel: vec![V::ZERO; n], mass, ids: (0..n as u32).collect(), pos }
    }

    fn slaves(&self) -> Slaves<'_, V> {
        Slaves { pos: &self.pos, vel: &self.vel, mass: &self.mass }
    }
}

/// The 2D case: the plate from x = 0 to 1 at z = 0, faces ordered right to left so that
/// their normals point down, into the water.
fn case_2d() -> Case<DVec2> {
    let nf = 400;
    let nodes = (0..=nf).map(|k| DVec2::new(k as f64 / nf as f64, 0.0)).collect();
    let faces = (0..nf as u32).map(|k| [k + 1, k, 0]).collect();
    Case::new(MasterSurface::new(nodes, faces), DVec2::new(-0.5, 0.0), &[400, 250])
}

/// The 3D case: the plate [0, 0.4]^2 at z = 0, triangles wound so that their normals point down.
fn case_3d() -> Case<DVec3> {
    let m = 80;
    let nodes = (0..(m + 1) * (m + 1)).map(|k| DVec3::new((k % (m + 1)) as f64, (k / (m + 1)) as f64, 0.0) * DX);
    let id = |i: usize, j: usize| (i + (m + 1) * j) as u32;
    let mut faces = Vec::with_capacity(2 * m * m);
    for j in 0..m {
        for i in 0..m {
            faces.push([id(i, j), id(i + 1, j + 1), id(i + 1, j)]);
            faces.push([id(i, j), id(i, j + 1), id(i + 1, j + 1)]);
        }
    }
    Case::new(MasterSurface::new(nodes.collect(), faces), DVec3::new(-0.05, -0.05, 0.0), &[100, 100, 10])
}

/// A group of a few seconds.
fn group<'a>(c: &'a mut Criterion, name: &str) -> BenchmarkGroup<'a, WallTime> {
    let mut g = c.benchmark_group(name);
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    g
}

/// The penalty contact on the plate, one-sided or as a shell of half thickness `half` [m].
fn penalty_one<V: Vector>(g: &mut BenchmarkGroup<'_, WallTime>, name: &str, case: &mut Case<V>, half: f64) {
    let mut contact = Contact::new(ContactParams { thickness: 0.5 * DX, ..ContactParams::default() }, C0);
    let mut force = vec![V::ZERO; case.pos.len()];
    let Case { plate, pos, vel, mass, ids } = case;
    let mut plate = plate.clone().with_half_thickness(vec![half; plate.faces.len()]);
    let plate = &mut plate;
    let slaves = Slaves { pos, vel, mass };
    contact.apply(slaves, ids, plate, &mut force);
    eprintln!(
        "penalty {name}: {} particles, {} faces, {} in contact",
        pos.len(),
        plate.faces.len(),
        contact.n_active()
    );
    g.throughput(Throughput::Elements(pos.len() as u64));
    // the slave forces accumulate over the iterations: harmless for the timing
    g.bench_function(name, |b| b.iter(|| contact.apply(black_box(slaves), ids, plate, &mut force)));
}

fn tied_one<V: Vector>(g: &mut BenchmarkGroup<'_, WallTime>, name: &str, case: &mut Case<V>) {
    let mut tied = TiedContact::new(TiedParams { thickness: 0.5 * DX, ..TiedParams::default() }, C0);
    let n_tied = tied.tie(case.slaves(), &case.ids, &case.plate, DX);
    let mut force = vec![V::ZERO; case.pos.len()];
    let Case { plate, pos, vel, mass, ids } = case;
    let slaves = Slaves { pos, vel, mass };
    eprintln!("tied {name}: {} particles, {} faces, {n_tied} tied", pos.len(), plate.faces.len());
    g.throughput(Throughput::Elements(pos.len() as u64));
    g.bench_function(name, |b| b.iter(|| tied.apply(black_box(slaves), ids, plate, &mut force)));
}

fn contact(c: &mut Criterion) {
    eprintln!("rayon threads: {}", rayon::current_num_threads());
    let (mut c2, mut c3) = (case_2d(), case_3d());
    let mut g = group(c, "penalty_100k");
    penalty_one(&mut g, "2d", &mut c2, 0.0);
    penalty_one(&mut g, "3d", &mut c3, 0.0);
    penalty_one(&mut g, "2d_shell", &mut c2, 0.1 * DX);
    penalty_one(&mut g, "3d_shell", &mut c3, 0.1 * DX);
    g.finish();
    let mut g = group(c, "tied_100k");
    tied_one(&mut g, "2d", &mut c2);
    tied_one(&mut g, "3d", &mut c3);
    g.finish();
}

criterion_group!(benches, contact);
criterion_main!(benches);
