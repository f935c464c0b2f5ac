//! Particle regularization during the run: colour-gradient shifting (CGS) of
//! Groenenboom & Siemann (2015), section 3.2, eq. 10, after Lind, Xu, Stansby &
//! Rogers (2012), J. Comput. Phys. 231, 1499-1523.
//!
//! Every application, taken after the leap-frog update ([`crate::Fluid::regularize`]):
//!
//! 1. **Gather pass** ([`probe`], over the neighbour list, fluid and ghosts): the colour
//!    C_i = sum_j V_j W_ij (self term included, V_j = m_j / rho_j), its gradient
//!    grad C_i = sum_j V_j grad_i W_ij, and the renormalisation matrix
//!    M_i = sum_j V_j grad_i W_ij (x) r_ji (Randles & Libersky 1996; the identity on a
//!    full regular neighbourhood). A particle is *wall* when a mirror plane is within
//!    its support or a ghost is among its neighbours within support, and *surface*
//!    when C_i is below the case's threshold or det M_i < [`DET_SURFACE`] (a deficient,
//!    one-sided neighbourhood: the free surface, a jet, a splash). Every other particle
//!    gets the displacement of eq. 10, delta r_i = -alpha h_i^2 sum_j V_j grad_i W_ij,
//!    limited to [`MAX_SHIFT`] h_i, and the state found at its new position by a
//!    first-order Taylor expansion with the renormalised kernel gradient,
//!    phi_i <- phi_i + delta r_i . L_i sum_j V_j (phi_j - phi_i) grad_i W_ij, L_i = M_i^-1,
//!    for phi = density, velocity and mass, so that the volume V = m / rho is
//!    interpolated too: the "appropriate interpolation method for the density and
//!    particle volume" that section 3.2 asks for (THEORY-NOTES, colour-gradient
//!    shifting). The expansion is exact for linear fields.
//! 2. **Exemption** ([`movers`], over neighbour indices only): a particle moves only if
//!    it is neither wall nor surface and has no ghost and no surface particle among its
//!    neighbours (the Verlet list: a support plus the skin). Particles near the
//!    boundary are exempt, as section 3.2 says after Lind et al. (2012): their colour
//!    gradient points out of the fluid.
//! 3. **Conservation**: a Taylor step is consistent but not conservative: its total,
//!    sum_i delta r_i . grad(m phi)_i, need not vanish (a region shifted as a whole
//!    samples the field elsewhere). The defect of total mass and then of each momentum
//!    component is taken back from the moved particles in proportion to their own
//!    change |Delta_i| (deterministic chunked sums): the totals are exact to round-off,
//!    and a particle that did not move is not touched.
//!
//! Positions are written as x + delta r (the caller wraps periodic ones); the
//! half-step and full-step velocity and density get the same corrections, and the
//! pressure and sound speed of a shifted particle follow from the equation of state.
//! The rates (acceleration, density rate) are left as evaluated: the next step
//! recomputes them.
//!
//! # The seven requirements of Groenenboom & Siemann (2015), section 3.2
//!
//! 1. *A more regular distribution within a limited number of steps.* Eq. 10 is an
//!    explicit diffusion step of the colour: linearised about a lattice, a displacement
//!    wave of wave vector q is multiplied by 1 - alpha k(q) per application, where
//!    k(q) is h^2 times the lattice sum of V Hess W (1 - cos q . r_j); for the Wendland
//!    kernel its largest value is k = 3.0, 2.7, 2.6 (2D) and 3.3, 2.8, 2.7 (3D) at
//!    h = 1.2, 1.3, 1.5 dx. The test `cgs_regularizes_a_clumped_patch_locally` asks
//!    for the colour RMS of a clumped patch to drop tenfold within 6 applications.
//! 2. *The effect of a local correction stays local.* Each pass reads one kernel
//!    support (plus the skin); the conservation step changes only moved particles.
//!    The same test checks that particles a few supports away do not move.
//! 3. *Numerically stable, not excessive CPU.* Stable for alpha k < 2, so alpha below
//!    0.6 (h = 1.2 dx) to 0.73 (h = 1.3 dx), tighter than the paper's "smaller than
//!    one": at h = 1.3 dx a jittered lattice settles for alpha = 0.1-0.5 and goes
//!    unstable (clamped, not diverging) at 0.8. alpha = 1/k (about 0.35) damps the
//!    shortest waves fastest. The shift is capped at [`MAX_SHIFT`] h. One rayon
//!    gather with kernel evaluations over the existing neighbour list, one over its
//!    indices, O(n) chunked sums; buffers are reused, and a run without
//!    regularization pays nothing (see `benches/step.rs`, `cgs_vs_rates_100k`).
//! 4. *The exterior surface stays close to the original one.* Particles at the free
//!    surface and within a support of it, and within a support of walls and
//!    symmetry planes, do not move, so the boundary of the fluid is not displaced
//!    (tested: the top layer of a block and the particles near its floor stay put).
//! 5. *Updated mass, velocity, density and other properties defined properly.* The
//!    renormalised first-order Taylor expansion above (tested exact for linear
//!    fields); pressure and sound speed from the equation of state.
//! 6. *Total mass, momentum and energy conserved accurately.* Mass and momentum exactly
//!    (to round-off: tested 1e-12 relative, measured 2e-15). Kinetic energy is not
//!    exact: the Taylor interpolation of a velocity field of wave number k errs at
//!    second order in k |delta r| (tested below 1% after three applications to strongly
//!    jittered 2D blocks with one wave across 14 dx, measured up to 0.2%).
//! 7. *Modifications close to zero for initially smooth distributions.* On a regular
//!    lattice whose volumes m / rho match it, grad C = 0 and nothing moves (tested:
//!    less than 1e-12 dx, whatever the velocity field). The Taylor terms are
//!    difference forms, zero for uniform fields, so a uniform-mass fluid keeps its
//!    masses, and a uniform flow its velocities, bit for bit (tested).

use ditch_kernels::{EquationOfState, Kernel};
use ditch_math::{Matrix, Vector};
use ditch_neighbours::{NeighbourList, Periodic};
use ditch_particles::Particles;
use rayon::prelude::*;

use crate::ghost::MirrorPlane;
use crate::rates::separation;

/// Largest shift of one application, in units of the particle's h.
pub const MAX_SHIFT: f64 = 0.2;

/// det M_i below which a neighbourhood counts as deficient (free surface). A regular
/// interior neighbourhood has det M = 0.93-1 (Wendland, h = 1.2-2 dx), a flat free
/// surface 0.24-0.37 and the neighbours of a missing particle 0.67 or more.
pub const DET_SURFACE: f64 = 0.5;

/// Particles per chunk of the deterministic reductions.
const CHUNK: usize = 4096;

/// The fluid fields the passes read.
#[derive(Clone, Copy)]
pub struct State<'a, V> {
    /// Positions, fluid then ghosts.
    pub pos: &'a [V],
    /// Velocities (the leap-frog half-step ones).
    pub vel: &'a [V],
    /// Densities (the half-step ones).
    pub rho: &'a [f64],
    /// Masses.
    pub mass: &'a [f64],
    /// Smoothing lengths.
    pub h: &'a [f64],
    /// Volumes m / rho, see [`volumes`].
    pub vol: &'a [f64],
    /// Number of fluid particles; entries from here on are ghosts.
    pub n_fluid: usize,
    /// The periodic box, if any (separations are minimum images).
    pub periodic: Option<&'a Periodic<V>>,
}

impl<'a, V: Vector> State<'a, V> {
    /// The fields of `p` as they stand, with its volumes `vol`.
    pub fn of(p: &'a Particles<V>, vol: &'a [f64], periodic: Option<&'a Periodic<V>>) -> Self {
        Self { pos: &p.pos, vel: &p.vel, rho: &p.rho, mass: &p.mass, h: &p.h, vol, n_fluid: p.n_fluid, periodic }
    }
}

/// V_i = m_i / rho_i of every particle of `p`, fluid and ghosts, into `out` (resized).
pub fn volumes<V: Vector>(p: &Particles<V>, out: &mut Vec<f64>) {
    out.resize(p.len(), 0.0);
    out.par_iter_mut().enumerate().for_each(|(i, v)| *v = p.mass[i] / p.rho[i]);
}

/// What the gather pass finds at a fluid particle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Probe<V> {
    /// The colour C_i = sum_j V_j W_ij, self term included.
    pub c: f64,
    /// Its gradient sum_j V_j grad_i W_ij, as in eq. 10.
    pub grad: V,
    /// A mirror plane or a ghost is within the particle's support.
    pub wall: bool,
    /// Colour below the case's threshold or det M_i < [`DET_SURFACE`].
    pub surface: bool,
    /// The shift delta r_i of eq. 10, capped; zero for wall and surface particles.
    pub shift: V,
    /// Taylor change of the density for that shift.
    pub drho: f64,
    /// Taylor change of the velocity; after [`Shifter::apply`]'s conservation step,
    /// the change of momentum m v.
    pub dv: V,
    /// Taylor change of the mass.
    pub dm: f64,
}

/// W and dW/dr with the shared factors computed once.
#[inline(always)]
fn w_dw<V: Vector, K: Kernel>(r: f64, h: f64) -> (f64, f64) {
    let inv_h = 1.0 / h;
    let s = K::sigma(V::DIM) * inv_h.powi(V::DIM as i32);
    let q = r * inv_h;
    (s * K::f(q), s * inv_h * K::df(q))
}

/// The gather pass over fluid particles `0..out.len()` (see the module docs): colour,
/// flags, and for a particle that is neither wall nor surface the capped shift of eq. 10
/// with `alpha` and the renormalised Taylor changes at its new position. `surface` is
/// the colour below which a particle counts as free surface.
pub fn probe<V: Vector, K: Kernel>(
    s: State<'_, V>,
    nl: &NeighbourList,
    planes: &[MirrorPlane],
    alpha: f64,
    surface: f64,
    out: &mut [Probe<V>],
) {
    let n = s.n_fluid;
    out.par_iter_mut().enumerate().for_each(|(i, o)| {
        let (xi, hi, vi, rhoi, mi) = (s.pos[i], s.h[i], s.vel[i], s.rho[i], s.mass[i]);
        let mut wall = planes.iter().any(|pl| pl.distance(xi) < K::SUPPORT * hi);
        let mut c = s.vol[i] * K::w::<V>(0.0, hi);
        let (mut g, mut m) = (V::ZERO, V::Mat::ZERO);
        // sum_j V_j (phi_j - phi_i) grad_i W_ij for density and mass; the velocity's as
        // sum_j V_j (v_j - v_i) (x) grad_i W_ij
        let (mut gr, mut gm, mut gv) = (V::ZERO, V::ZERO, V::Mat::ZERO);
        for &j in nl.neighbours(i) {
            let j = j as usize;
            let rij = separation(s.periodic, xi, s.pos[j]);
            let r2 = rij.norm2();
            let hij = 0.5 * (hi + s.h[j]);
            let reach = K::SUPPORT * hij;
            if r2 >= reach * reach {
                continue;
            }
            wall |= j >= n;
            let r = r2.sqrt();
            let (w, dw) = w_dw::<V, K>(r, hij);
            let vj = s.vol[j];
            c += vj * w;
            if r > 0.0 {
                let gw = rij * (vj * dw / r);
                g += gw;
                m = m + V::Mat::outer(gw, -rij);
                gr += gw * (s.rho[j] - rhoi);
                gm += gw * (s.mass[j] - mi);
                gv = gv + V::Mat::outer(s.vel[j] - vi, gw);
            }
        }
        let det = m.det();
        let is_surface = c < surface || det < DET_SURFACE;
        *o = Probe { c, grad: g, wall, surface: is_surface, ..Probe::default() };
        if wall || is_surface {
            return;
        }
        // eq. 10, capped
        let d = g * (-alpha * hi * hi);
        let dn = d.norm();
        let shift = if dn > MAX_SHIFT * hi { d * (MAX_SHIFT * hi / dn) } else { d };
        // delta r . L_i sum_j ... = (L_i delta r) . sum_j ..., M_i (so L_i) being symmetric
        let e = m.inv().mul_vec(shift);
        (o.shift, o.drho, o.dm, o.dv) = (shift, e.dot(gr), e.dot(gm), gv.mul_vec(e));
    });
}

/// Whether each fluid particle moves: it is neither wall nor surface, and no ghost and
/// no surface particle is among its neighbours (the Verlet list: within a support plus
/// the skin).
pub fn movers<V: Vector>(nl: &NeighbourList, probes: &[Probe<V>], out: &mut [bool]) {
    let n = probes.len();
    out.par_iter_mut().enumerate().for_each(|(i, o)| {
        let p = &probes[i];
        *o =
            !(p.wall || p.surface) && nl.neighbours(i).iter().all(|&j| (j as usize) < n && !probes[j as usize].surface);
    });
}

/// The in-run CGS with its reused buffers; [`crate::Fluid`] holds one, empty until
/// the first application.
#[derive(Clone, Debug, Default)]
pub struct Shifter<V> {
    vol: Vec<f64>,
    probes: Vec<Probe<V>>,
    moves: Vec<bool>,
    sums: Vec<[f64; 7]>,
}

impl<V: Vector> Shifter<V> {
    /// One application to the fluid particles of `p` (ghosts must be current and the
    /// neighbour list valid at the present positions) with `alpha` of eq. 10 and the
    /// free-surface colour `surface`; returns how many particles moved. See the module docs.
    #[allow(clippy::too_many_arguments)]
    pub fn apply<K: Kernel, E: EquationOfState>(
        &mut self,
        p: &mut Particles<V>,
        nl: &NeighbourList,
        periodic: Option<&Periodic<V>>,
        planes: &[MirrorPlane],
        eos: &E,
        alpha: f64,
        surface: f64,
    ) -> usize {
        let n = p.n_fluid;
        volumes(p, &mut self.vol);
        self.probes.resize(n, Probe::default());
        self.moves.resize(n, false);
        probe::<V, K>(State::of(p, &self.vol, periodic), nl, planes, alpha, surface, &mut self.probes);
        movers(nl, &self.probes, &mut self.moves);
        let moves = &self.moves[..];

        // mass: the Taylor defect back from the changed particles, in proportion to |dm|
        let t = chunk_sums(&self.probes, &mut self.sums, |i, c| {
            if moves[i] { [c.dm, c.dm.abs(), 1.0, 0.0, 0.0, 0.0, 0.0] } else { [0.0; 7] }
        });
        let moved = t[2] as usize;
        if moved == 0 {
            return 0;
        }
        let fix = if t[1] > 0.0 { t[0] / t[1] } else { 0.0 };
        // then the momentum change m' (v + dv) - m v, into dv
        let (mass, vel) = (&p.mass, &p.vel);
        self.probes.par_iter_mut().enumerate().for_each(|(i, c)| {
            if moves[i] {
                c.dm -= fix * c.dm.abs();
                c.dv = (vel[i] + c.dv) * (mass[i] + c.dm) - vel[i] * mass[i];
            }
        });
        let t = chunk_sums(&self.probes, &mut self.sums, |i, c| {
            let mut a = [0.0; 7];
            if moves[i] {
                for k in 0..V::DIM {
                    (a[k], a[3 + k]) = (c.dv[k], c.dv[k].abs());
                }
            }
            a
        });
        let mut fix = V::ZERO;
        for k in 0..V::DIM {
            fix[k] = if t[3 + k] > 0.0 { t[k] / t[3 + k] } else { 0.0 };
        }
        let probes = &self.probes[..];
        let (pos, vel, vel_n) = (&mut p.pos[..n], &mut p.vel[..n], &mut p.vel_n[..n]);
        let (rho, rho_n, mass) = (&mut p.rho[..n], &mut p.rho_n[..n], &mut p.mass[..n]);
        let (pr, cs) = (&mut p.p[..n], &mut p.c[..n]);
        pos.par_iter_mut()
            .zip(vel.par_iter_mut().zip(vel_n.par_iter_mut()))
            .zip(rho.par_iter_mut().zip(rho_n.par_iter_mut()))
            .zip(mass.par_iter_mut().zip(pr.par_iter_mut().zip(cs.par_iter_mut())))
            .enumerate()
            .for_each(|(i, (((x, (v, vn)), (r, rn)), (m, (pi, ci))))| {
                if !moves[i] {
                    return;
                }
                let c = probes[i];
                let mut dp = c.dv;
                for k in 0..V::DIM {
                    dp[k] -= fix[k] * dp[k].abs();
                }
                // v' = (m v + dp) / m', written so that dp = dm = 0 leaves v as it was
                let m1 = *m + c.dm;
                (*v, *vn, *m) = (*v + (dp - *v * c.dm) / m1, *vn + (dp - *vn * c.dm) / m1, m1);
                *x += c.shift;
                *r += c.drho;
                *rn += c.drho;
                *pi = eos.pressure(*rn);
                *ci = eos.sound_speed(*rn);
            });
        moved
    }
}

/// sum over `items` of `f(index, item)`, in fixed chunks: the same bits whatever the
/// number of threads. `sums` is a reused buffer.
fn chunk_sums<T: Sync, const N: usize>(
    items: &[T],
    sums: &mut Vec<[f64; N]>,
    f: impl Fn(usize, &T) -> [f64; N] + Sync,
) -> [f64; N] {
    sums.resize(items.len().div_ceil(CHUNK), [0.0; N]);
    sums.par_iter_mut().enumerate().for_each(|(k, s)| {
        *s = [0.0; N];
        let lo = k * CHUNK;
        for (i, it) in items[lo..(lo + CHUNK).min(items.len())].iter().enumerate() {
            let a = f(lo + i, it);
            for q in 0..N {
                s[q] += a[q];
            }
        }
    });
    sums.iter().fold([0.0; N], |mut t, s| {
        for q in 0..N {
            t[q] += s[q];
        }
        t
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use ditch_kernels::Wendland;
    use ditch_math::DVec2;
    use ditch_neighbours::VerletSearch;

    /// An n x n lattice block of spacing 1 and h = 1.3, jittered by up to `jitter` / 2,
    /// with its neighbour list.
    fn lattice(n: usize, jitter: f64) -> (Particles<DVec2>, NeighbourList) {
        let mut p = Particles::default();
        for k in 0..n * n {
            let j = |s: usize| ((k * 7 + s) as f64 * 0.618034).fract() - 0.5;
            let x = DVec2::new((k % n) as f64 + 0.5 + jitter * j(0), (k / n) as f64 + 0.5 + jitter * j(3));
            p.push(x, DVec2::ZERO, 1000.0, 1000.0, 1.3);
        }
        let mut s = VerletSearch::new(0.0);
        s.rebuild(&p.pos, &vec![2.6; n * n]);
        (p, s.list().clone())
    }

    fn passes(p: &Particles<DVec2>, nl: &NeighbourList, planes: &[MirrorPlane]) -> (Vec<Probe<DVec2>>, Vec<bool>) {
        let n = p.n_fluid;
        let (mut vol, mut probes, mut moves) = (Vec::new(), vec![Probe::default(); n], vec![false; n]);
        volumes(p, &mut vol);
        probe::<DVec2, Wendland>(State::of(p, &vol, None), nl, planes, 0.3, 0.8, &mut probes);
        movers(nl, &probes, &mut moves);
        (probes, moves)
    }

    /// Requirement 5: the renormalised Taylor step gives a linear field's value at the
    /// new position exactly, for density, velocity and mass alike.
    #[test]
    fn taylor_step_is_exact_for_linear_fields() {
        let (mut p, nl) = lattice(16, 0.4);
        let (gr, gm) = (DVec2::new(2.0, -3.0), DVec2::new(10.0, 20.0));
        let gv = |x: DVec2| DVec2::new(0.5 * x.x - 0.2 * x.y, 0.1 * x.x + 0.3 * x.y);
        for i in 0..p.n_fluid {
            let x = p.pos[i];
            (p.rho[i], p.vel[i], p.mass[i]) = (1000.0 + gr.dot(x), gv(x), 1000.0 + gm.dot(x));
        }
        let (probes, moves) = passes(&p, &nl, &[]);
        let mut moved = 0;
        for (c, _) in probes.iter().zip(&moves).filter(|(_, m)| **m) {
            let d = c.shift;
            assert!((c.drho - gr.dot(d)).abs() < 1e-10 * gr.length() * d.length() + 1e-15, "{c:?}");
            assert!((c.dm - gm.dot(d)).abs() < 1e-10 * gm.length() * d.length() + 1e-15, "{c:?}");
            assert!((c.dv - gv(d)).length() < 1e-10 * d.length() + 1e-15, "{c:?}");
            moved += (d.length() > 1e-3) as usize;
        }
        assert!(moved > 20, "{moved}");
    }

    /// Particles within a support of a mirror plane are wall, the rim of the block is
    /// free surface (colour or deficient neighbourhood), the interior is neither; wall
    /// and surface particles and those within a support of the surface stay put.
    #[test]
    fn walls_and_the_free_surface_are_found_and_exempt() {
        let (p, nl) = lattice(12, 0.0);
        let floor = [MirrorPlane { axis: 1, position: 0.0, side: 1.0 }];
        let (probes, moves) = passes(&p, &nl, &floor);
        for (i, (c, &moved)) in probes.iter().zip(&moves).enumerate() {
            let x = p.pos[i];
            assert_eq!(c.wall, x.y < 2.6, "{x:?}");
            // no ghosts here: the row on the floor is one-sided too
            let rim = x.x < 1.0 || x.x > 11.0 || x.y > 11.0 || x.y < 1.0;
            assert_eq!(c.surface, rim, "{x:?}: {c:?}");
            let near = x.x < 3.1 || x.x > 8.9 || x.y > 8.9 || x.y < 3.1;
            assert_eq!(moved, !near, "{x:?}");
            assert!(c.grad.length() < 1e-12 || near, "a regular interior has no colour gradient: {c:?}");
        }
    }

    /// Eq. 10 moves a particle pushed towards a neighbour back, down the colour gradient.
    #[test]
    fn a_displaced_particle_moves_back() {
        let (mut p, nl) = lattice(12, 0.0);
        let i = 6 * 12 + 6;
        p.pos[i].x += 0.2;
        let (probes, moves) = passes(&p, &nl, &[]);
        let c = probes[i];
        assert!(moves[i] && c.grad.x > 0.0 && c.shift.x < 0.0 && c.shift.y.abs() < 1e-12, "{c:?}");
        assert!(c.shift.length() < MAX_SHIFT * 1.3);
    }
}
