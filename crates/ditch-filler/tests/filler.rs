//! Integration tests of ditch-filler: the quality targets on small 2D
//! and 3D cases (quick, run by default), determinism, errors, invariants of the
//! EWVT step, and the 100k-particle 3D ramp (heavy, `#[ignore]`).
//!
//! Targets: interior colour RMS within 1 % of 1, total volume within 0.5 % of
//! the domain's, no two particles closer than 0.5 local dx, nothing outside.

use std::time::Instant;

use ditch_filler::{DomainSpec, FillDim, FillError, FillSpec, Filled, SizeSpec, Start, SurfaceSpec, fill};
use ditch_math::{DVec2, DVec3, Vector};
use proptest::prelude::*;

fn ramp(from: f64, to: f64, dim: usize, length: f64) -> SizeSpec {
    let mut dir = vec![0.0; dim];
    dir[0] = 1.0;
    SizeSpec::Ramp { from, to, origin: vec![0.0; dim], direction: dir, length }
}

fn unit_box(dim: usize, max: &[f64]) -> DomainSpec {
    DomainSpec::Box { min: vec![0.0; dim], max: max.to_vec() }
}

/// Check the targets and print the metrics.
fn check<V: FillDim>(name: &str, f: &Filled<V>, secs: f64) {
    let q = &f.quality;
    println!(
        "{name}: n {} ghosts {} colour rms {:.5} (interior {:.5}, {} particles) max {:.4} | volume error {:.2e} | \
         min dist {:.3} dx, min wall {:.3} dx | h scale {:.4} | expand {} ewvt {} (last {:.2e}) cgs {} (last {:.2e}) | {secs:.2} s",
        q.particles,
        q.ghosts,
        q.colour_rms,
        q.colour_rms_interior,
        q.interior_particles,
        q.colour_max_deviation,
        q.volume_error,
        q.min_distance,
        q.min_wall_distance,
        q.h_scale,
        q.expand_iterations,
        q.ewvt_iterations,
        q.ewvt_last_step,
        q.cgs_iterations,
        q.cgs_last_step
    );
    assert_eq!(q.outside, 0, "{name}: particles outside");
    assert!(q.colour_rms < 0.01, "{name}: colour RMS {}", q.colour_rms);
    assert!(q.colour_rms_interior < 0.01, "{name}: interior colour RMS {}", q.colour_rms_interior);
    assert!(q.volume_error.abs() < 0.005, "{name}: volume error {}", q.volume_error);
    assert!(q.min_distance > 0.5, "{name}: min distance {}", q.min_distance);
    let v: f64 = f.volume.iter().sum();
    assert!((v / q.volume_domain - 1.0).abs() < 0.005);
    assert_eq!(f.pos.len(), f.h.len());
    assert_eq!(f.ghosts.len(), f.ghost_source.len());
}

fn timed<V: FillDim>(spec: &FillSpec) -> (Filled<V>, f64) {
    let t = Instant::now();
    let f = fill::<V>(spec).expect("fill");
    (f, t.elapsed().as_secs_f64())
}

#[test]
fn box_2d_uniform_from_a_jittered_start() {
    let mut spec = FillSpec::new(unit_box(2, &[0.4, 0.2]), SizeSpec::Constant(0.015));
    spec.start = Start::Jittered { seed: 3 };
    let (f, s) = timed::<DVec2>(&spec);
    check("box 2D uniform jittered", &f, s);
    assert_eq!(f.pos.len(), 800);
}

#[test]
fn box_2d_ramp_4_to_1() {
    let spec = FillSpec::new(unit_box(2, &[1.0, 0.4]), ramp(0.006, 0.024, 2, 1.0));
    let (f, s) = timed::<DVec2>(&spec);
    check("box 2D ramp 4:1", &f, s);
    // h follows the ramp (times the global scale).
    for (x, h) in f.pos.iter().zip(&f.h) {
        let target = 0.006 + 0.018 * x.x.clamp(0.0, 1.0);
        assert!((h / (f.quality.h_scale * target) - 1.0).abs() < 1e-12);
    }
}

#[test]
fn box_3d_ramp_4_to_1_small() {
    let spec = FillSpec::new(unit_box(3, &[1.0, 0.5, 0.5]), ramp(0.03, 0.12, 3, 1.0));
    let (f, s) = timed::<DVec3>(&spec);
    check("box 3D ramp 4:1", &f, s);
}

fn circle(n: usize, r: f64) -> SurfaceSpec {
    SurfaceSpec {
        nodes: (0..n)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / n as f64;
                vec![r * t.cos(), r * t.sin()]
            })
            .collect(),
        faces: (0..n).map(|k| vec![k, (k + 1) % n]).collect(),
    }
}

#[test]
fn circle_2d_refined_towards_its_wall() {
    // A closed polygon of 96 segments, h growing away from the wall by 4 % a layer.
    let c = circle(96, 0.25);
    let size = SizeSpec::Distance { surface: c.clone(), h_surface: 0.006, growth: 1.04, h_max: 0.015, band: 0.0 };
    let spec = FillSpec::new(DomainSpec::Surface(c), size);
    let (f, s) = timed::<DVec2>(&spec);
    check("circle 2D graded", &f, s);
    let r_max = f.pos.iter().map(|p| p.length()).fold(0.0, f64::max);
    assert!(r_max < 0.25, "inside the polygon");
}

/// The unit cube as a closed mesh of 6 quads (split into 12 triangles).
fn cube_mesh(l: f64) -> SurfaceSpec {
    let nodes = (0..8)
        .map(|i| {
            vec![if i & 1 == 0 { 0.0 } else { l }, if i & 2 == 0 { 0.0 } else { l }, if i & 4 == 0 { 0.0 } else { l }]
        })
        .collect();
    let faces = vec![
        vec![0, 4, 6, 2],
        vec![1, 3, 7, 5],
        vec![0, 1, 5, 4],
        vec![2, 6, 7, 3],
        vec![0, 2, 3, 1],
        vec![4, 5, 7, 6],
    ];
    SurfaceSpec { nodes, faces }
}

#[test]
fn cube_mesh_3d_refined_towards_its_floor() {
    let floor = SurfaceSpec {
        nodes: vec![vec![0.0, 0.0, 0.0], vec![0.4, 0.0, 0.0], vec![0.4, 0.4, 0.0], vec![0.0, 0.4, 0.0]],
        faces: vec![vec![0, 1, 2, 3]],
    };
    let size = SizeSpec::Distance { surface: floor, h_surface: 0.025, growth: 1.1, h_max: 0.06, band: 0.0 };
    let spec = FillSpec::new(DomainSpec::Surface(cube_mesh(0.4)), size);
    let (f, s) = timed::<DVec3>(&spec);
    check("cube mesh 3D graded", &f, s);
}

#[test]
fn expanding_start_fills_the_box() {
    let mut spec = FillSpec::new(unit_box(2, &[0.3, 0.2]), SizeSpec::Constant(0.015));
    spec.start = Start::Expand { centre: None, scale: 0.5, iterations: 2000 };
    let (f, s) = timed::<DVec2>(&spec);
    check("box 2D expanding", &f, s);
    assert!(f.quality.expand_iterations > 10 && f.quality.expand_iterations < 2000, "{}", f.quality.expand_iterations);
}

/// Colour C_i = sum_j V_j W(r_ij, h_ij) by brute force over the minimum images along x
/// (period `l`), independent of the filler's ghosts; only the particles more than one
/// support from the walls in z are compared.
fn periodic_colours(f: &Filled<DVec2>, l: f64, hf: f64, z: (f64, f64)) -> Vec<(f64, f64)> {
    use ditch_kernels::{Kernel, Wendland};
    let n = f.pos.len();
    (0..n)
        .filter(|&i| f.pos[i].y - z.0 > 2.0 * f.h[i] && z.1 - f.pos[i].y > 2.0 * f.h[i])
        .map(|i| {
            let c: f64 = (0..n)
                .map(|j| {
                    let mut r = f.pos[i] - f.pos[j];
                    r.x -= l * (r.x / l).round();
                    (f.h[j] / hf).powi(2) * Wendland::w::<DVec2>(r.length(), 0.5 * (f.h[i] + f.h[j]))
                })
                .sum();
            (f.pos[i].x, c)
        })
        .collect()
}

#[test]
fn a_periodic_fill_has_no_seam() {
    // Graded across the periodic axis only, as the water of a translating window.
    let (l, depth) = (0.6, 0.3);
    let size =
        SizeSpec::Ramp { from: 0.006, to: 0.012, origin: vec![0.0, depth], direction: vec![0.0, -1.0], length: depth };
    let mut spec = FillSpec::new(unit_box(2, &[l, depth]), size);
    spec.periodic = vec![0];
    let (f, s) = timed::<DVec2>(&spec);
    check("box 2D periodic in x, ramp 2:1 in z", &f, s);
    assert!(f.pos.iter().all(|p| p.x >= 0.0 && p.x < l));
    // No particle crowds the other side's across the seam (minimum image).
    let n = f.pos.len();
    let mut closest = f64::INFINITY;
    for i in 0..n {
        for j in 0..i {
            let mut r = f.pos[i] - f.pos[j];
            r.x -= l * (r.x / l).round();
            let dx = 0.5 * (f.h[i] + f.h[j]) / spec.h_factor;
            closest = closest.min(r.length() / dx);
        }
    }
    assert!(closest > 0.5, "closest pair {closest} dx");
    // The colour within one support of the seam is as good as in the middle.
    let c = periodic_colours(&f, l, spec.h_factor, (0.0, depth));
    let rms = |near: bool| {
        let e: Vec<f64> =
            c.iter().filter(|(x, _)| (x.min(l - x) < 0.04) == near).map(|(_, c)| (c - 1.0).powi(2)).collect();
        ((e.iter().sum::<f64>() / e.len() as f64).sqrt(), e.len())
    };
    let ((seam, ns), (middle, nm)) = (rms(true), rms(false));
    println!("colour RMS at the seam {seam:.5} ({ns}), elsewhere {middle:.5} ({nm})");
    assert!(ns > 50 && seam < 0.01 && seam < 1.5 * middle.max(0.002), "seam {seam}, middle {middle}");
    // Without the periodic axis the same box has walls at x = 0 and l, and no particle
    // comes within the wall gap of them.
    spec.periodic.clear();
    let walled = fill::<DVec2>(&spec).unwrap();
    let near = |g: &Filled<DVec2>| g.pos.iter().zip(&g.h).filter(|(p, h)| p.x.min(l - p.x) < 0.3 * *h / 1.5).count();
    assert!(near(&f) > 5 && near(&walled) == 0, "{} {}", near(&f), near(&walled));
}

#[test]
fn identical_on_one_and_two_threads() {
    let spec = FillSpec::new(unit_box(2, &[0.5, 0.3]), ramp(0.008, 0.024, 2, 0.5));
    let run = |t: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap();
        pool.install(|| fill::<DVec2>(&spec).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a, b, "bit-identical fills");
    let mut spec = FillSpec::new(unit_box(3, &[0.3, 0.2, 0.2]), ramp(0.02, 0.05, 3, 0.3));
    spec.periodic = vec![1];
    let run = |t: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap();
        pool.install(|| fill::<DVec3>(&spec).unwrap())
    };
    assert_eq!(run(1), run(2), "bit-identical fills in 3D (periodic in y)");
}

#[test]
fn errors_name_the_field_and_value() {
    let mut spec = FillSpec::new(unit_box(2, &[1.0, 1.0]), SizeSpec::Constant(0.1));
    spec.h_factor = 0.0;
    assert_eq!(fill::<DVec2>(&spec).unwrap_err().to_string(), "h_factor = 0: must be positive and finite");
    let spec = FillSpec::new(unit_box(2, &[1.0, 1.0]), SizeSpec::Constant(1e-5));
    let e = fill::<DVec2>(&spec).unwrap_err();
    assert!(matches!(e, FillError::TooManyParticles { .. }), "{e}");
    let mut spec = FillSpec::new(unit_box(2, &[1.0, 1.0]), SizeSpec::Constant(0.1));
    spec.walls.gap = 2.0;
    assert!(fill::<DVec2>(&spec).unwrap_err().to_string().starts_with("walls.gap = 2"));
    let mut open = circle(12, 1.0);
    open.faces.truncate(11);
    let spec = FillSpec::new(DomainSpec::Surface(open), SizeSpec::Constant(0.1));
    let e = fill::<DVec2>(&spec).unwrap_err().to_string();
    assert!(e.contains("not closed") && e.contains("node 0"), "{e}");
    let spec = FillSpec::new(unit_box(3, &[1.0, 1.0, 1.0]), SizeSpec::Constant(0.1));
    let e = fill::<DVec2>(&spec).unwrap_err().to_string();
    assert_eq!(e, "domain.min has 3 components, expected 2 (the fill is 2D)");
    let mut spec = FillSpec::new(unit_box(2, &[1.0, 1.0]), SizeSpec::Constant(0.1));
    spec.periodic = vec![2];
    assert_eq!(fill::<DVec2>(&spec).unwrap_err().to_string(), "periodic[0] = 2: an axis of 2D is 0..1");
    spec.periodic = vec![0, 0];
    assert_eq!(fill::<DVec2>(&spec).unwrap_err().to_string(), "periodic[1] = 0: the axis is given twice");
    spec.periodic = vec![0, 1];
    assert!(fill::<DVec2>(&spec).unwrap_err().to_string().contains("at least one axis must have walls"));
    let mut spec = FillSpec::new(DomainSpec::Surface(circle(12, 1.0)), SizeSpec::Constant(0.1));
    spec.periodic = vec![0];
    assert_eq!(fill::<DVec2>(&spec).unwrap_err().to_string(), "periodic[0] = 0: only a Box domain can be periodic");
}

/// Neighbours of particle `i` within `r` by brute force (for the invariants below).
fn neighbours<V: Vector>(pos: &[V], i: usize, r: f64) -> Vec<u32> {
    (0..pos.len()).filter(|&j| j != i && (pos[i] - pos[j]).norm() < r).map(|j| j as u32).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// On a perfect uniform lattice the EWVT step (eq. 11) moves no interior particle: every
    /// neighbour's push is cancelled by the opposite one.
    #[test]
    fn ewvt_step_is_zero_on_a_uniform_lattice(dx in 0.01..1.0f64, hf in 1.0..2.0f64, eps in 0.01..0.5f64) {
        let m = 9i32;
        let pos: Vec<DVec3> = (-m..=m)
            .flat_map(|a| (-m..=m).flat_map(move |b| (-m..=m).map(move |c| DVec3::new(a as f64, b as f64, c as f64) * dx)))
            .collect();
        let h = vec![hf * dx; pos.len()];
        let centre = pos.len() / 2;
        let nb = neighbours(&pos, centre, 2.0 * hf * dx);
        let d = ditch_filler::displacement(centre, &nb, &pos, &h, 0.05, eps);
        prop_assert!(d.length() < 1e-12 * dx, "{d:?}");
        let (c, g) = ditch_filler::colour(centre, &nb, &pos, &h, hf);
        prop_assert!(g.length() * dx < 1e-12 && (c - 1.0).abs() < 0.05);
    }

    /// For a configuration symmetric under x -> -x, the EWVT displacement and the CGS shift
    /// are antisymmetric: the image of a particle moves as the image of its move.
    #[test]
    fn displacement_field_of_a_symmetric_set_is_antisymmetric(
        pts in proptest::collection::vec((-1.0..1.0f64, -1.0..1.0f64), 4..40),
        h0 in 0.2..0.6f64,
    ) {
        let mut pos: Vec<DVec2> = pts.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
        let half = pos.len();
        pos.extend(pts.iter().map(|&(x, y)| DVec2::new(-x, -y)));
        let h: Vec<f64> = pos.iter().map(|p| h0 * (1.0 + 0.3 * p.length_squared())).collect();
        for i in 0..half {
            let (ni, nj) = (neighbours(&pos, i, 4.0 * h0 * 1.6), neighbours(&pos, i + half, 4.0 * h0 * 1.6));
            let a = ditch_filler::displacement(i, &ni, &pos, &h, 0.05, 0.1);
            let b = ditch_filler::displacement(i + half, &nj, &pos, &h, 0.05, 0.1);
            prop_assert!((a + b).length() <= 1e-12 * (1.0 + a.length()), "{a:?} {b:?}");
            let (_, ga) = ditch_filler::colour(i, &ni, &pos, &h, 1.5);
            let (_, gb) = ditch_filler::colour(i + half, &nj, &pos, &h, 1.5);
            prop_assert!((ga + gb).length() <= 1e-12 * (1.0 + ga.length()));
        }
    }
}

/// The performance target: a 3D box of 100k particles with a 4:1 size ramp
/// in under 60 s on 2 cores (release build). Heavy: run with
/// `cargo test --release -p ditch-filler -- --ignored --nocapture`.
#[test]
#[ignore = "heavy: 100k particles in 3D, about a minute"]
fn box_3d_100k_ramp_under_a_minute() {
    // N = integral of (h_factor / h)^3 over the unit cube = (1.5 / h0)^3 (1 - 1/16) / 6 = 100k.
    let h0 = 1.5 * (0.15625f64 / 1.0e5).powf(1.0 / 3.0);
    let spec = FillSpec::new(unit_box(3, &[1.0, 1.0, 1.0]), ramp(h0, 4.0 * h0, 3, 1.0));
    let (f, s) = timed::<DVec3>(&spec);
    check("box 3D 100k ramp 4:1", &f, s);
    assert!((f.pos.len() as f64 / 1.0e5 - 1.0).abs() < 0.02, "{} particles", f.pos.len());
    assert!(s < 60.0, "{s:.1} s");
}
