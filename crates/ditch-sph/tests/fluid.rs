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

    let planes = vec![MirrorPlane { axis: 2, position: 0.0, side: 1.0 }, MirrorPlane { axis: 2, position: l, side: -1.0 }];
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
