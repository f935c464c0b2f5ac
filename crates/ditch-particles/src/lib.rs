//! The particle store of ditch: structure of arrays, one entry per particle.
//!
//! Fluid particles come first (`0..n_fluid`); mirrored ghost particles, when a
//! scene has symmetry planes or ghost walls, follow them and copy the fields of
//! their source particle. Arrays are reordered together by [`Particles::permute`]
//! (the cell sort for memory locality), which keeps the stable `id`.
//!
//! Not for: neighbour search or physics (ditch-neighbours, ditch-sph).
//!
//! ```
//! use ditch_particles::Particles;
//! use ditch_math::DVec2;
//! let mut p = Particles::<DVec2>::default();
//! p.push(DVec2::new(0.0, 0.1), DVec2::ZERO, 1000.0, 0.01, 0.013);
//! p.push(DVec2::new(0.0, 0.0), DVec2::ZERO, 1000.0, 0.01, 0.013);
//! p.permute(&[1, 0]);
//! assert_eq!(p.id, vec![1, 0]);
//! assert_eq!(p.total_mass(), 0.02);
//! ```

use ditch_math::Vector;

/// Particle fields as parallel arrays. Velocity and density are kept at the
/// half step of the leap-frog scheme; `vel_n` and `rho_n` hold their values
/// predicted at the full step, where rates and output are evaluated.
#[derive(Clone, Debug, Default)]
pub struct Particles<V> {
    /// Position x [m].
    pub pos: Vec<V>,
    /// Velocity at the half step v(n-1/2) [m/s].
    pub vel: Vec<V>,
    /// Velocity at the full step v(n) [m/s].
    pub vel_n: Vec<V>,
    /// Acceleration dv/dt from the last rate evaluation [m/s^2].
    pub acc: Vec<V>,
    /// Density at the half step [kg/m^3].
    pub rho: Vec<f64>,
    /// Density at the full step [kg/m^3].
    pub rho_n: Vec<f64>,
    /// Density rate drho/dt [kg/m^3/s].
    pub drho: Vec<f64>,
    /// Pressure from the equation of state at `rho_n` [Pa].
    pub p: Vec<f64>,
    /// Sound speed at `rho_n` [m/s].
    pub c: Vec<f64>,
    /// Mass [kg] (per unit width in 2D).
    pub mass: Vec<f64>,
    /// Smoothing length h [m].
    pub h: Vec<f64>,
    /// Stable identity, unchanged by reordering.
    pub id: Vec<u32>,
    /// Number of fluid particles; entries beyond are ghosts.
    pub n_fluid: usize,
    // reorder scratch, swapped with the fields so that a re-sort allocates nothing once warm
    tmp_v: Vec<V>,
    tmp_f: Vec<f64>,
    tmp_u: Vec<u32>,
}

impl<V: Vector> Particles<V> {
    /// Add a fluid particle at rest in state (`rho`, `mass`, `h`); returns its index.
    /// Call before any ghosts exist.
    pub fn push(&mut self, x: V, v: V, rho: f64, mass: f64, h: f64) -> usize {
        assert_eq!(self.n_fluid, self.pos.len(), "push fluid particles before ghosts");
        let i = self.pos.len();
        self.pos.push(x);
        self.vel.push(v);
        self.vel_n.push(v);
        self.acc.push(V::ZERO);
        self.rho.push(rho);
        self.rho_n.push(rho);
        self.drho.push(0.0);
        self.p.push(0.0);
        self.c.push(0.0);
        self.mass.push(mass);
        self.h.push(h);
        self.id.push(i as u32);
        self.n_fluid += 1;
        i
    }

    /// Total number of entries, fluid and ghost.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Drop all ghosts, keeping the fluid particles.
    pub fn truncate_ghosts(&mut self) {
        let n = self.n_fluid;
        self.pos.truncate(n);
        self.vel.truncate(n);
        self.vel_n.truncate(n);
        self.acc.truncate(n);
        self.rho.truncate(n);
        self.rho_n.truncate(n);
        self.drho.truncate(n);
        self.p.truncate(n);
        self.c.truncate(n);
        self.mass.truncate(n);
        self.h.truncate(n);
        self.id.truncate(n);
    }

    /// Append a ghost copying the state of fluid particle `src` at position `x`
    /// with velocity `v` (the mirrored ones).
    pub fn push_ghost(&mut self, src: usize, x: V, v: V) {
        self.pos.push(x);
        self.vel.push(v);
        self.vel_n.push(v);
        self.acc.push(V::ZERO);
        self.rho.push(self.rho[src]);
        self.rho_n.push(self.rho_n[src]);
        self.drho.push(0.0);
        self.p.push(self.p[src]);
        self.c.push(self.c[src]);
        self.mass.push(self.mass[src]);
        self.h.push(self.h[src]);
        self.id.push(self.id[src]);
    }

    /// Reorder the fluid particles: entry k becomes old entry `perm[k]`.
    /// `perm` covers `0..n_fluid`; ghosts must have been dropped first.
    pub fn permute(&mut self, perm: &[u32]) {
        assert_eq!(perm.len(), self.n_fluid);
        assert_eq!(self.len(), self.n_fluid, "drop ghosts before permuting");
        fn apply<T: Copy>(perm: &[u32], a: &mut Vec<T>, tmp: &mut Vec<T>) {
            tmp.clear();
            tmp.extend(perm.iter().map(|&k| a[k as usize]));
            std::mem::swap(a, tmp);
        }
        let (tv, tf, tu) = (&mut self.tmp_v, &mut self.tmp_f, &mut self.tmp_u);
        apply(perm, &mut self.pos, tv);
        apply(perm, &mut self.vel, tv);
        apply(perm, &mut self.vel_n, tv);
        apply(perm, &mut self.acc, tv);
        apply(perm, &mut self.rho, tf);
        apply(perm, &mut self.rho_n, tf);
        apply(perm, &mut self.drho, tf);
        apply(perm, &mut self.p, tf);
        apply(perm, &mut self.c, tf);
        apply(perm, &mut self.mass, tf);
        apply(perm, &mut self.h, tf);
        apply(perm, &mut self.id, tu);
    }

    /// Sum of fluid masses [kg].
    pub fn total_mass(&self) -> f64 {
        self.mass[..self.n_fluid].iter().sum()
    }

    /// Kinetic energy of the fluid at the full step [J].
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.n_fluid).map(|i| 0.5 * self.mass[i] * self.vel_n[i].norm2()).sum()
    }

    /// Potential energy m g z of the fluid for gravity `g` along -vertical [J].
    pub fn potential_energy(&self, g: f64) -> f64 {
        (0..self.n_fluid).map(|i| self.mass[i] * g * self.pos[i].vertical()).sum()
    }

    /// Linear momentum of the fluid at the full step.
    pub fn momentum(&self) -> V {
        let mut m = V::ZERO;
        for i in 0..self.n_fluid {
            m += self.vel_n[i] * self.mass[i];
        }
        m
    }
}

/// The README's examples, compiled and run as doc-tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

#[cfg(test)]
mod tests {
    use super::*;
    use ditch_math::DVec3;

    #[test]
    fn ghosts_copy_their_source_and_go_away() {
        let mut p = Particles::<DVec3>::default();
        p.push(DVec3::X, DVec3::Y, 1001.0, 2.0, 0.1);
        p.push_ghost(0, -DVec3::X, DVec3::Y);
        assert_eq!((p.len(), p.n_fluid, p.rho[1], p.id[1]), (2, 1, 1001.0, 0));
        assert_eq!(p.total_mass(), 2.0);
        p.truncate_ghosts();
        assert_eq!(p.len(), 1);
    }
}
