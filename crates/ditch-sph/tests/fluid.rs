//! Invariants of the fluid: conservation, the corrections' sign and volume
//! neutrality, exact renormalised gradients, determinism across thread counts.

use ditch_kernels::{EquationOfState, Tait, Wendland};
use ditch_math::{DVec2, DVec3, Vector};
use ditch_particles::Particles;
use ditch_sph::{Correction, Fluid, FluidParams, MirrorPlane, correction::renormalised_gradient};
use proptest::prelude::*;

/// A jittered n^d block of spacing dx with a density perturbation `bump` at its centre.
fn block<V: Vector>(n: usize, dx: f64, jitter: &[f64], bump: f64) -> Particles<V> {
    let mut parts = Particles::default();
    let centre = n as f64 * dx * 0.5;
    for k in 0..n.pow(V::DIM as u32) {
        let (mut x, mut r) = (V::ZERO, k);
        for a in 0..V::DIM {
            x[a] = ((r % n) as f64 + 0.5 + jitter[(k * 3 + a) % jitter.len()]) * dx;
            r /= n;
        }
        let mut d = x;
        for a in 0..V::DIM {
            d[a] -= centre;
        }
        let rho = 1000.0 + bump * (-d.norm2() / (4.0 * dx * dx)).exp();
        let v = V::unit(0) * (0.1 * jitter[k % jitter.len()]);
        parts.push(x, v, rho, 1000.0 * dx.powi(V::DIM as i32), 1.3 * dx);
    }
    parts
}

fn fluid<V: Vector>(parts: Particles<V>, correction: Correction, planes: Vec<MirrorPlane>) -> Fluid<V, Wendland, Tait> {
    let params = FluidParams { correction, alpha: 0.1, ..FluidParams::default() };
    Fluid::new(parts, Tait::water(20.0), params, V::ZERO, planes)
}

fn step<V: Vector>(f: &mut Fluid<V, Wendland, Tait>) {
    f.predict();
    f.refresh_neighbours(false);
    f.compute_rates();
    let dt = f.stable_dt();
    f.advance(dt);
}

const CORRECTIONS: [Correction; 3] = [
    Correction::Rusanov { xi: 0.5 },
    Correction::MolteniColagrossi { delta: 0.1 },
    Correction::DeltaSph { delta: 0.1 },
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    /// sum_i V_i (drho_i/dt)_correction = 0 to round-off, and without gravity or walls
    /// the momentum rate sum_i m_i a_i vanishes.
    #[test]
    fn corrections_keep_volume_weighted_density_and_momentum(jitter in prop::collection::vec(-0.2..0.2f64, 30)) {
        for c in CORRECTIONS {
            let mut f = fluid::<DVec2>(block(12, 0.01, &jitter, 5.0), c, vec![]);
            step(&mut f);
            f.predict();
            f.refresh_neighbours(false);
            let (s, scale) = f.correction_volume_rate();
            prop_assert!(scale > 0.0 && s.abs() <= 1e-12 * scale, "{c:?}: {s} against {scale}");
            let p = &f.parts;
            let mut m = DVec2::ZERO;
            let mut mag = 0.0;
            for i in 0..p.n_fluid {
                m += p.acc[i] * p.mass[i];
                mag += p.acc[i].length() * p.mass[i];
            }
            prop_assert!(m.length() <= 1e-12 * mag, "momentum rate {m:?} against {mag}");
        }
    }
}

/// A density bump decays under each correction, faster than without: the sign is diffusive.
/// delta-SPH diffuses only the part of the field that is not linear, so it acts more weakly
/// on a smooth bump; it must still beat no correction.
#[test]
fn corrections_smooth_a_density_bump() {
    let spread = |c: Correction| {
        let mut f = fluid::<DVec2>(block(20, 0.01, &[0.0], 10.0), c, vec![]);
        for _ in 0..20 {
            step(&mut f);
        }
        let p = &f.parts;
        let mean = p.rho_n[..p.n_fluid].iter().sum::<f64>() / p.n_fluid as f64;
        p.rho_n[..p.n_fluid].iter().map(|r| (r - mean).powi(2)).sum::<f64>()
    };
    let plain = spread(Correction::None);
    for c in CORRECTIONS {
        let s = spread(c);
        let factor = if matches!(c, Correction::DeltaSph { .. }) { 1.0 } else { 0.9 };
        assert!(s < factor * plain, "{c:?}: variance {s} not below plain {plain}");
    }
}

/// The renormalised gradient of a linear density field is exact in the interior.
#[test]
fn renormalised_gradient_is_exact_for_a_linear_field() {
    let jitter = [0.13, -0.07, 0.19, -0.15, 0.02, 0.11, -0.18];
    let parts = block::<DVec3>(10, 0.01, &jitter, 0.0);
    let g = DVec3::new(3.0, -2.0, 5.0);
    let mut f = fluid(parts, Correction::None, vec![]);
    let n = f.parts.len();
    for i in 0..n {
        f.parts.rho_n[i] = 1000.0 + g.dot(f.parts.pos[i]);
    }
    let p = &f.parts;
    let vol: Vec<f64> = (0..n).map(|i| p.mass[i] / p.rho_n[i]).collect();
    let mut out = vec![DVec3::ZERO; n];
    renormalised_gradient::<DVec3, Wendland>(&p.pos, &p.rho_n, &vol, &p.h, f.neighbours(), None, &mut out);
    let p = &f.parts;
    let mut checked = 0;
    for i in 0..p.n_fluid {
        let x = p.pos[i];
        if (0..3).all(|a| x[a] > 0.03 && x[a] < 0.07) {
            assert!((out[i] - g).length() < 1e-9 * g.length(), "{:?}", out[i]);
            checked += 1;
        }
    }
    assert!(checked > 10);
}

/// Ghost walls, every correction, many steps: identical bits on 1 and 2 threads.
#[test]
fn bit_identical_across_thread_counts() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut out = Vec::new();
            for c in CORRECTIONS {
                let planes = vec![MirrorPlane { axis: 1, position: 0.0, side: 1.0 }];
                let mut f = fluid::<DVec2>(block(16, 0.01, &[0.1, -0.2, 0.05], 3.0), c, planes);
                f.gravity = DVec2::new(0.0, -9.81);
                for _ in 0..30 {
                    step(&mut f);
                }
                out.extend(f.parts.pos.iter().map(|x| (x.x.to_bits(), x.y.to_bits())));
                out.extend(f.parts.rho.iter().map(|r| (r.to_bits(), 0)));
            }
            out
        })
    };
    assert_eq!(run(1), run(2));
}

/// Hydrostatic sanity: a column on a mirrored floor stays put with delta-SPH.
#[test]
fn column_on_a_mirrored_floor_stays_at_rest() {
    let dx = 0.02;
    let eos = Tait::water(20.0);
    let mut parts = Particles::default();
    let (nx, nz) = (10, 20);
    let depth = nz as f64 * dx;
    for k in 0..nx * nz {
        let x = DVec2::new((k % nx) as f64 + 0.5, (k / nx) as f64 + 0.5) * dx;
        let rho = eos.density(1000.0 * 9.81 * (depth - x.y));
        parts.push(x, DVec2::ZERO, rho, rho * dx * dx, 1.3 * dx);
    }
    let planes = vec![
        MirrorPlane { axis: 1, position: 0.0, side: 1.0 },
        MirrorPlane { axis: 0, position: 0.0, side: 1.0 },
        MirrorPlane { axis: 0, position: nx as f64 * dx, side: -1.0 },
    ];
    let params = FluidParams { correction: Correction::DeltaSph { delta: 0.1 }, ..FluidParams::default() };
    let mut f = Fluid::<_, Wendland, _>::new(parts, eos, params, DVec2::new(0.0, -9.81), planes);
    for s in 0..2000 {
        step(&mut f);
        f.check(s).unwrap();
    }
    let vmax = f.parts.vel_n[..f.n_fluid()].iter().map(|v| v.length()).fold(0.0, f64::max);
    assert!(vmax < 0.05 * (9.81 * depth).sqrt(), "max |v| = {vmax}");
    let floor = f.sample(DVec2::new(0.1, 0.0), 0.5).unwrap().p;
    assert!((floor / (1000.0 * 9.81 * depth) - 1.0).abs() < 0.05, "floor pressure {floor}");
}

/// A lattice at rest filling a periodic box (2D, both axes; 3D, x and y with a mirrored
/// floor and ceiling) has no edge: every particle feels zero acceleration and no density
/// rate, as deep inside an infinite lattice; without the periodic box the edges would move.
#[test]
fn a_periodic_lattice_has_no_edges() {
    use ditch_neighbours::Periodic;
    let (n, dx) = (12, 0.01);
    let l = n as f64 * dx;
    // compressed, so that an open edge would be pushed out
    let pressed = |mut p: Particles<DVec2>| {
        p.rho.iter_mut().chain(p.rho_n.iter_mut()).for_each(|r| *r = 1010.0);
        p
    };
    let mut f = fluid::<DVec2>(pressed(block(n, dx, &[0.0], 0.0)), Correction::Rusanov { xi: 0.5 }, vec![]);
    f.set_periodic(Some(Periodic::new(DVec2::ZERO, DVec2::splat(l), [true, true, false])));
    f.predict();
    f.refresh_neighbours(false);
    f.compute_rates();
    let amax = f.parts.acc[..f.n_fluid()].iter().map(|a| a.length()).fold(0.0, f64::max);
    let dmax = f.parts.drho[..f.n_fluid()].iter().map(|d| d.abs()).fold(0.0, f64::max);
    assert!(amax < 1e-9 && dmax < 1e-9, "{amax} {dmax}");
    let corner = f.sample(DVec2::new(0.0005, 0.0005), 0.0).unwrap().colour;
    let centre = f.sample(DVec2::splat(0.5 * l + 0.0005), 0.0).unwrap().colour;
    assert!((corner - centre).abs() < 1e-9, "the gauge sees across the corner: {corner} {centre}");

    let planes =
        vec![MirrorPlane { axis: 2, position: 0.0, side: 1.0 }, MirrorPlane { axis: 2, position: l, side: -1.0 }];
    let mut f = fluid::<DVec3>(block(n, dx, &[0.0], 0.0), Correction::Rusanov { xi: 0.5 }, planes);
    f.set_periodic(Some(Periodic::new(DVec3::ZERO, DVec3::splat(l), [true, true, false])));
    f.predict();
    f.refresh_neighbours(false);
    f.compute_rates();
    let amax = f.parts.acc[..f.n_fluid()].iter().map(|a| a.length()).fold(0.0, f64::max);
    assert!(amax < 1e-6, "{amax}");

    let mut open = fluid::<DVec2>(pressed(block(n, dx, &[0.0], 0.0)), Correction::Rusanov { xi: 0.5 }, vec![]);
    open.predict();
    open.compute_rates();
    assert!(open.parts.acc.iter().map(|a| a.length()).fold(0.0, f64::max) > 1.0);
}

// ---- colour-gradient shifting during the run (Groenenboom & Siemann 2015, eq. 10) ----

use ditch_neighbours::Periodic;
use ditch_sph::Regularization;
use ditch_sph::shifting::{Probe, State, probe, volumes};

/// A fluid of `parts` that regularizes every step.
fn cgs<V: Vector>(parts: Particles<V>, alpha: f64, planes: Vec<MirrorPlane>) -> Fluid<V, Wendland, Tait> {
    let regularization = Regularization::Cgs { alpha, every: 1, surface: 0.8 };
    let params = FluidParams { regularization, alpha: 0.1, ..FluidParams::default() };
    Fluid::new(parts, Tait::water(20.0), params, V::ZERO, planes)
}

/// The gather pass at the present positions.
fn colours<V: Vector>(f: &mut Fluid<V, Wendland, Tait>) -> Vec<Probe<V>> {
    f.refresh_neighbours(false);
    let (mut vol, mut out) = (Vec::new(), vec![Probe::default(); f.n_fluid()]);
    volumes(&f.parts, &mut vol);
    probe::<V, Wendland>(State::of(&f.parts, &vol, f.periodic()), f.neighbours(), &f.planes, 0.3, 0.8, &mut out);
    out
}

/// Positions by stable id.
fn by_id<V: Vector>(f: &Fluid<V, Wendland, Tait>) -> Vec<V> {
    let mut x = vec![V::ZERO; f.n_fluid()];
    for i in 0..f.n_fluid() {
        x[f.parts.id[i] as usize] = f.parts.pos[i];
    }
    x
}

/// A periodic n^2 lattice of spacing dx whose disc of radius `r0` about `centre` is
/// pulled towards it: x -> c + (x - c)(1 - a (1 - |x - c|^2 / r0^2)^2), a compact,
/// monotone map (the core is compressed by 1 - a, the rim stretched a little).
fn clumped(n: usize, dx: f64, centre: DVec2, r0: f64, a: f64) -> Fluid<DVec2, Wendland, Tait> {
    let l = n as f64 * dx;
    let per = Periodic::new(DVec2::ZERO, DVec2::splat(l), [true, true, false]);
    let mut parts = Particles::default();
    for k in 0..n * n {
        let x = DVec2::new((k % n) as f64 + 0.5, (k / n) as f64 + 0.5) * dx;
        let d = per.delta(x, centre);
        let s = d.length_squared() / (r0 * r0);
        let x = if s < 1.0 { per.wrap(centre + d * (1.0 - a * (1.0 - s).powi(2))) } else { x };
        parts.push(x, DVec2::new(0.3, -0.1), 1000.0, 1000.0 * dx * dx, 1.3 * dx);
    }
    let mut f = cgs(parts, 0.5, vec![]);
    f.set_periodic(Some(per));
    f
}

/// Largest |x - x0| over particles (matched by id) that satisfy `pick(x0)`, minimum image.
fn max_move(f: &Fluid<DVec2, Wendland, Tait>, x0: &[DVec2], pick: impl Fn(DVec2) -> bool) -> f64 {
    let x1 = by_id(f);
    let d = |a: DVec2, b: DVec2| f.periodic().map_or(a - b, |p| p.delta(a, b));
    (0..x0.len()).filter(|&k| pick(x0[k])).map(|k| d(x1[k], x0[k]).length()).fold(0.0, f64::max)
}

/// Requirement 7 of Groenenboom & Siemann (2015), section 3.2: on a perfect lattice
/// (a periodic box in 2D and 3D, and an open block on a mirrored floor) eq. 10 moves
/// nothing and the state stays as it was, whatever the velocity and density fields.
#[test]
fn cgs_leaves_a_perfect_lattice_alone() {
    fn check<V: Vector>(mut f: Fluid<V, Wendland, Tait>, dx: f64) {
        let n = f.n_fluid();
        // smooth fields; the volumes m / rho are those of the lattice, dx^d
        for i in 0..n {
            let x = f.parts.pos[i];
            f.parts.vel[i] = V::unit(0) * (1.0 + (40.0 * x[1]).sin());
            f.parts.rho[i] = 1000.0 + 3.0 * (30.0 * x[0]).cos();
            f.parts.mass[i] = f.parts.rho[i] * dx.powi(V::DIM as i32);
        }
        let before = f.parts.clone();
        for k in 1..=3 {
            assert!(f.regularize(k));
        }
        let p = &f.parts;
        for i in 0..n {
            assert!((p.pos[i] - before.pos[i]).norm() < 1e-12 * dx, "{i}: moved {:?}", p.pos[i] - before.pos[i]);
            assert!((p.vel[i] - before.vel[i]).norm() < 1e-12 && (p.rho[i] - before.rho[i]).abs() < 1e-9);
            assert!((p.mass[i] / before.mass[i] - 1.0).abs() < 1e-12);
        }
    }
    let dx = 0.01;
    let mut f = cgs(block::<DVec2>(16, dx, &[0.0], 0.0), 0.3, vec![]);
    f.set_periodic(Some(Periodic::new(DVec2::ZERO, DVec2::splat(16.0 * dx), [true, true, false])));
    check(f, dx);
    let mut f = cgs(block::<DVec3>(8, dx, &[0.0], 0.0), 0.3, vec![]);
    f.set_periodic(Some(Periodic::new(DVec3::ZERO, DVec3::splat(8.0 * dx), [true, true, true])));
    check(f, dx);
    let floor = MirrorPlane { axis: 1, position: 0.0, side: 1.0 };
    check(cgs(block::<DVec2>(16, dx, &[0.0], 0.0), 0.3, vec![floor]), dx);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    /// Requirement 6: total mass and momentum (half-step and full-step velocities) are
    /// kept to round-off by shifts of a jittered block with uneven masses, densities and
    /// velocities: in a periodic 2D box, as an open block on a floor, and in a 3D box.
    /// The kinetic energy of a smooth velocity field (one wave across the 2D block,
    /// 14 dx) changes by less than 1% (its error is second order in k |delta r|; the
    /// 3D box, 8 dx, resolves its wave too coarsely for a bound to mean much).
    #[test]
    fn cgs_conserves_mass_and_momentum(
        jitter in prop::collection::vec(-0.25..0.25f64, 40),
        spread in prop::collection::vec(-1.0..1.0f64, 17),
    ) {
        fn run<V: Vector>(mut f: Fluid<V, Wendland, Tait>, spread: &[f64], l: f64, ke_tol: Option<f64>) -> Result<(), TestCaseError> {
            let n = f.n_fluid();
            let k = 2.0 * std::f64::consts::PI / l;
            for i in 0..n {
                let r = |k: usize| spread[(i * 7 + k) % spread.len()];
                let x = f.parts.pos[i];
                f.parts.mass[i] *= 1.0 + 0.1 * r(0);
                f.parts.rho[i] += 5.0 * r(1);
                for a in 0..V::DIM {
                    let b = (a + 1) % V::DIM;
                    f.parts.vel[i][a] = spread[a] + spread[3 + a] * (k * x[b] + spread[6 + a]).sin();
                    f.parts.vel_n[i][a] = f.parts.vel[i][a] + 0.01 * r(2 + a);
                }
            }
            let totals = |p: &Particles<V>| {
                let (mut m, mut pv, mut pn, mut scale, mut ke) = (0.0, V::ZERO, V::ZERO, 0.0, 0.0);
                for i in 0..p.n_fluid {
                    m += p.mass[i];
                    pv += p.vel[i] * p.mass[i];
                    pn += p.vel_n[i] * p.mass[i];
                    scale += p.mass[i] * (p.vel[i].norm() + p.vel_n[i].norm());
                    ke += 0.5 * p.mass[i] * p.vel[i].norm2();
                }
                (m, pv, pn, scale, ke)
            };
            let (m0, pv0, pn0, scale, ke0) = totals(&f.parts);
            let x0 = f.parts.pos.clone();
            for k in 1..=3 {
                prop_assert!(f.regularize(k));
            }
            let (m1, pv1, pn1, _, ke1) = totals(&f.parts);
            prop_assert!(f.parts.pos[..n].iter().zip(&x0).any(|(a, b)| a != b), "nothing moved (dim {})", V::DIM);
            prop_assert!((m1 - m0).abs() <= 1e-12 * m0, "mass {m0} -> {m1}");
            prop_assert!((pv1 - pv0).norm() <= 1e-12 * scale, "momentum {pv0:?} -> {pv1:?}");
            prop_assert!((pn1 - pn0).norm() <= 1e-12 * scale, "full-step momentum {pn0:?} -> {pn1:?}");
            if let Some(tol) = ke_tol {
                prop_assert!((ke1 - ke0).abs() <= tol * ke0, "kinetic energy {ke0} -> {ke1}");
            }
            Ok(())
        }
        let dx = 0.01;
        let mut f = cgs(block::<DVec2>(14, dx, &jitter, 0.0), 0.3, vec![]);
        f.set_periodic(Some(Periodic::new(DVec2::ZERO, DVec2::splat(14.0 * dx), [true, true, false])));
        run(f, &spread, 14.0 * dx, Some(1e-2))?;
        let floor = MirrorPlane { axis: 1, position: 0.0, side: 1.0 };
        // 20 dx wide: the wall and free-surface exemptions (and the spurious surface flags
        // heavy jitter raises inside) still leave an interior that moves
        run(cgs(block::<DVec2>(20, dx, &jitter, 0.0), 0.3, vec![floor]), &spread, 20.0 * dx, Some(1e-2))?;
        let mut f = cgs(block::<DVec3>(8, dx, &jitter, 0.0), 0.3, vec![]);
        f.set_periodic(Some(Periodic::new(DVec3::ZERO, DVec3::splat(8.0 * dx), [true, true, true])));
        run(f, &spread, 8.0 * dx, None)?;
    }
}

/// Requirements 1 and 2: a clumped disc in a periodic lattice (core compressed by 20%)
/// becomes regular, the colour RMS within 8 dx of it dropping tenfold within 6
/// applications of alpha = 0.5, and the effect stays local: particles three supports
/// (7.8 dx) beyond the disc move by less than 1e-3 dx, and those farther than one
/// support per application do not move at all. The same clump across the corner of the
/// box (periodic images) gives the same displacements.
#[test]
fn cgs_regularizes_a_clumped_patch_locally() {
    let (n, dx, r0) = (40, 0.01, 0.05);
    let centre = DVec2::splat(0.2);
    let mut f = clumped(n, dx, centre, r0, 0.2);
    let rms = |f: &mut Fluid<DVec2, Wendland, Tait>| {
        let col = colours(f);
        let per = *f.periodic().unwrap();
        let near = |i: usize| per.delta(f.parts.pos[i], centre).length() < 8.0 * dx;
        let c: Vec<f64> = (0..f.n_fluid()).filter(|&i| near(i)).map(|i| col[i].c).collect();
        let mean = c.iter().sum::<f64>() / c.len() as f64;
        (c.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / c.len() as f64).sqrt()
    };
    let (rms0, x0) = (rms(&mut f), by_id(&f));
    let mut applied = 0;
    while rms(&mut f) > 0.1 * rms0 {
        applied += 1;
        assert!(applied <= 6, "colour RMS {} after 6 applications, from {rms0}", rms(&mut f));
        assert!(f.regularize(applied));
    }
    let per = *f.periodic().unwrap();
    let dist = |x: DVec2| per.delta(x, centre).length();
    let support = 2.6 * dx;
    let far = max_move(&f, &x0, |x| dist(x) > r0 + 3.0 * support);
    let beyond = max_move(&f, &x0, |x| dist(x) > r0 + applied as f64 * support);
    assert!(far < 1e-3 * dx && beyond < 1e-12 * dx, "moves {far:e} and {beyond:e} after {applied} applications");
    // uniform mass and velocity: the Taylor terms are differences, so they stay bit for bit
    let p = &f.parts;
    assert!(p.mass.iter().all(|&m| m == 1000.0 * dx * dx) && p.vel.iter().all(|&v| v == DVec2::new(0.3, -0.1)));

    // across the corner of the box: site (a, b) here is site (a + 20, b + 20) there
    let mut g = clumped(n, dx, DVec2::ZERO, r0, 0.2);
    let g0 = by_id(&g);
    for k in 1..=applied {
        g.regularize(k);
    }
    let (xf, xg) = (by_id(&f), by_id(&g));
    for k in 0..n * n {
        let kf = ((k % n) + 20) % n + ((k / n + 20) % n) * n;
        let (df, dg) = (per.delta(xf[kf], x0[kf]), per.delta(xg[k], g0[k]));
        assert!((df - dg).length() < 1e-9 * dx, "site {k}: {df:?} against {dg:?}");
    }
}

/// Requirement 4: particles within a support of a mirror plane, the free surface and
/// particles within a support of it do not move, while the interior does.
#[test]
fn cgs_exempts_walls_and_the_free_surface() {
    let (n, dx) = (18, 0.01);
    let jitter = [0.11, -0.2, 0.05, 0.17, -0.09, 0.2, -0.14];
    let planes =
        vec![MirrorPlane { axis: 1, position: 0.0, side: 1.0 }, MirrorPlane { axis: 0, position: 0.0, side: 1.0 }];
    let mut f = cgs(block::<DVec2>(n, dx, &jitter, 0.0), 0.3, planes);
    let x0 = by_id(&f);
    assert!(f.regularize(1));
    let top = n as f64 * dx;
    let wall = max_move(&f, &x0, |x| x.x < 2.6 * dx || x.y < 2.6 * dx);
    let surface = max_move(&f, &x0, |x| x.x > top - 2.0 * dx || x.y > top - 2.0 * dx);
    let inside =
        max_move(&f, &x0, |x| (6.0 * dx..top - 6.0 * dx).contains(&x.x) && (6.0 * dx..top - 6.0 * dx).contains(&x.y));
    assert!(
        wall == 0.0 && surface == 0.0 && inside > 1e-3 * dx,
        "wall {wall:e} surface {surface:e} interior {inside:e}"
    );
}

/// A dynamic run on a mirrored floor with gravity, regularized every other step:
/// identical bits on 1 and 2 threads, and nothing blows up.
#[test]
fn cgs_is_bit_identical_across_thread_counts() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let planes = vec![MirrorPlane { axis: 1, position: 0.0, side: 1.0 }];
            let mut f = cgs::<DVec2>(block(16, 0.01, &[0.1, -0.2, 0.05], 3.0), 0.3, planes);
            f.params.regularization = Regularization::Cgs { alpha: 0.3, every: 2, surface: 0.8 };
            f.gravity = DVec2::new(0.0, -9.81);
            let mut applied = 0;
            for s in 0..40 {
                step(&mut f);
                applied += f.regularize(s) as usize;
                f.check(s).unwrap();
            }
            assert_eq!(applied, 19);
            let p = &f.parts;
            let mut out: Vec<u64> = p.pos.iter().flat_map(|x| [x.x.to_bits(), x.y.to_bits()]).collect();
            out.extend(p.vel.iter().flat_map(|v| [v.x.to_bits(), v.y.to_bits()]));
            out.extend(p.rho.iter().chain(&p.mass).map(|r| r.to_bits()));
            out
        })
    };
    assert_eq!(run(1), run(2));
}

/// A 2D dam break (a 0.2 x 0.4 m column in a 1 m tank, mirrored walls) to t = 0.3 s with
/// CGS every 5 steps runs stably, keeps its mass, and its front ends within 1% of the
/// run without.
#[test]
fn cgs_dam_break_runs_stably() {
    let run = |regularization: Regularization| {
        let (dx, eos) = (0.01, Tait::water(25.0));
        let mut parts = Particles::default();
        for k in 0..40 * 20 {
            let x = DVec2::new((k % 20) as f64 + 0.5, (k / 20) as f64 + 0.5) * dx;
            let rho = eos.density(1000.0 * 9.81 * (0.4 - x.y));
            parts.push(x, DVec2::ZERO, rho, 1000.0 * dx * dx, 1.3 * dx);
        }
        let planes = vec![
            MirrorPlane { axis: 1, position: 0.0, side: 1.0 },
            MirrorPlane { axis: 0, position: 0.0, side: 1.0 },
            MirrorPlane { axis: 0, position: 1.0, side: -1.0 },
        ];
        let params = FluidParams { regularization, ..FluidParams::default() };
        let mut f = Fluid::<_, Wendland, _>::new(parts, eos, params, DVec2::new(0.0, -9.81), planes);
        let m0 = f.parts.total_mass();
        let (mut t, mut s, mut applied) = (0.0, 0, 0);
        while t < 0.3 {
            f.predict();
            f.refresh_neighbours(false);
            f.compute_rates();
            let dt = f.stable_dt();
            f.advance(dt);
            applied += f.regularize(s) as usize;
            f.check(s).unwrap();
            (t, s) = (t + dt, s + 1);
        }
        assert!((f.parts.total_mass() / m0 - 1.0).abs() < 1e-12);
        (f.parts.pos[..f.n_fluid()].iter().map(|x| x.x).fold(0.0, f64::max), applied)
    };
    let (front0, _) = run(Regularization::Off);
    let (front, applied) = run(Regularization::Cgs { alpha: 0.3, every: 5, surface: 0.8 });
    assert!(applied > 400, "{applied}");
    assert!((front / front0 - 1.0).abs() < 0.01, "front {front} against {front0}");
}
