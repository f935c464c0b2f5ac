//! Prescribed motions that change in time: a DOF driven along a velocity history
//! (a support that carries a panel into the water and pulls it back out).
//!
//! The central-difference step sets a prescribed DOF's v(n+1/2) (Belytschko, Liu &
//! Moran 2000, Box 6.1), so a history is read at the mid-step time
//! `t(n+1/2) = t(n) + dt/2`: the displacement over the step is then the midpoint rule of
//! the history's integral, second-order accurate where the history is smooth.

use crate::error::FeError;

/// A velocity against time, piecewise linear through its points and held at the end
/// values before the first and after the last.
#[derive(Clone, Debug, PartialEq)]
pub struct VelocityHistory {
    /// Times [s], strictly increasing.
    t: Vec<f64>,
    /// Velocities at those times [m/s or rad/s].
    v: Vec<f64>,
}

impl VelocityHistory {
    /// The history through `points` (time, velocity). Refused: no point, a time or a
    /// velocity that is not finite, times not strictly increasing.
    pub fn new(points: &[(f64, f64)]) -> Result<Self, FeError> {
        if points.is_empty() {
            return Err(FeError::BadHistory("it needs at least one point".into()));
        }
        if let Some((k, p)) = points.iter().enumerate().find(|(_, p)| !(p.0.is_finite() && p.1.is_finite())) {
            return Err(FeError::BadHistory(format!("point {k} ({}, {}) is not finite", p.0, p.1)));
        }
        if let Some(k) = points.windows(2).position(|w| w[1].0 <= w[0].0) {
            let (a, b) = (points[k].0, points[k + 1].0);
            return Err(FeError::BadHistory(format!(
                "times must increase: point {} at t = {b} s follows t = {a} s",
                k + 1
            )));
        }
        Ok(Self { t: points.iter().map(|p| p.0).collect(), v: points.iter().map(|p| p.1).collect() })
    }

    /// The velocity at time `t`.
    pub fn at(&self, t: f64) -> f64 {
        let k = self.t.partition_point(|&tk| tk <= t);
        if k == 0 {
            return self.v[0];
        }
        if k == self.t.len() {
            return self.v[k - 1];
        }
        let s = (t - self.t[k - 1]) / (self.t[k] - self.t[k - 1]);
        self.v[k - 1] + s * (self.v[k] - self.v[k - 1])
    }
}

/// The DOFs driven along histories: (node, DOF, history), in the order prescribed.
#[derive(Clone, Debug, Default)]
pub(crate) struct Motions {
    driven: Vec<(u32, u8, usize)>,
    histories: Vec<VelocityHistory>,
}

impl Motions {
    /// Drive DOF `d` of `node` along `h` (one copy per distinct history).
    pub fn add(&mut self, node: usize, d: usize, h: &VelocityHistory) {
        let k = match self.histories.iter().position(|x| x == h) {
            Some(k) => k,
            None => {
                self.histories.push(h.clone());
                self.histories.len() - 1
            }
        };
        self.driven.retain(|&(n, dd, _)| (n as usize, dd as usize) != (node, d));
        self.driven.push((node as u32, d as u8, k));
    }

    /// Stop driving every DOF of `node`.
    pub fn release(&mut self, node: usize) {
        self.driven.retain(|&(n, _, _)| n as usize != node);
    }

    /// Write the histories' values at time `t` into the prescribed velocities.
    pub fn apply(&self, t: f64, vpres: &mut [[f64; 6]]) {
        for &(n, d, k) in &self.driven {
            vpres[n as usize][d as usize] = self.histories[k].at(t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_interpolates_and_holds_its_ends() {
        let h = VelocityHistory::new(&[(0.001, -10.0), (0.002, 5.0), (0.004, 5.0)]).unwrap();
        assert_eq!(h.at(-1.0), -10.0);
        assert_eq!(h.at(0.001), -10.0);
        assert!((h.at(0.0015) + 2.5).abs() < 1e-12);
        assert_eq!(h.at(0.003), 5.0);
        assert_eq!(h.at(1.0), 5.0);
        assert_eq!(VelocityHistory::new(&[(0.0, 3.0)]).unwrap().at(7.0), 3.0);
    }

    #[test]
    fn bad_histories_are_refused_with_the_point() {
        assert!(VelocityHistory::new(&[]).is_err());
        let e = VelocityHistory::new(&[(0.0, 1.0), (0.002, 2.0), (0.001, 3.0)]).unwrap_err().to_string();
        assert!(e.contains("point 2") && e.contains("0.001"), "{e}");
        let e = VelocityHistory::new(&[(0.0, f64::NAN)]).unwrap_err().to_string();
        assert!(e.contains("point 0"), "{e}");
    }

    /// A free plate carried by its clamped edges along a history, at step `safety`
    /// times the stable step to t = 3 ms: the displacement error of an edge node against
    /// the history's integral, its bound, and the energy balance (the supports' work is
    /// booked as external work) relative to the initial kinetic energy.
    fn carried_plate(safety: f64) -> (f64, f64, f64) {
        use crate::{dof, mesh::PlateMesh};
        let mesh = PlateMesh { nx: 4, ny: 4, lx: 0.2, ly: 0.2, ..Default::default() };
        let mut m = mesh.builder(0.001, 3, "al2024_t3_elastic").unwrap().build().unwrap();
        let h = VelocityHistory::new(&[(0.0, -10.0), (0.001, -10.0), (0.002, 5.0)]).unwrap();
        for n in mesh.edge_nodes() {
            m.fix(n, dof::ALL & !dof::Z);
            m.prescribe_history(n, 2, &h).unwrap();
        }
        let dt = safety * m.stable_dt();
        while m.time() < 0.003 - 1e-12 {
            m.step(dt.min(0.003 - m.time())).unwrap();
        }
        // -10 m/s for 1 ms, the ramp to 5 m/s averages -2.5 m/s over 1 ms, then 5 m/s for 1 ms;
        // the midpoint rule is exact but on the two steps across a kink, dt^2 |jump| / 8 each
        let exact = -0.010 - 0.0025 + 0.005;
        let edge = mesh.edge_nodes()[0];
        assert_eq!(m.velocity(edge).z, 5.0);
        let e = m.energies();
        let err = (m.displacement(edge).z - exact).abs();
        (err, 2.0 * dt * dt * 15.0 / 0.001 / 8.0, e.balance().abs() / e.initial_kinetic)
    }

    /// The driven nodes move by the history's integral, and the energy balance closes at
    /// second order in the step (the plate starts at rest inside edges that jump to 10 m/s).
    #[test]
    fn a_plate_carried_along_a_history_moves_by_its_integral() {
        let (coarse, fine) = (carried_plate(0.5), carried_plate(0.25));
        for (err, bound, _) in [coarse, fine] {
            assert!(err <= bound, "{err:e} over {bound:e}");
        }
        assert!(fine.2 < 2e-3 && coarse.2 > 3.0 * fine.2, "balance {:e} -> {:e}", coarse.2, fine.2);
    }

    #[test]
    fn a_dof_driven_twice_keeps_the_last_history() {
        let mut m = Motions::default();
        let (a, b) = (VelocityHistory::new(&[(0.0, 1.0)]).unwrap(), VelocityHistory::new(&[(0.0, 2.0)]).unwrap());
        m.add(3, 2, &a);
        m.add(4, 2, &a);
        m.add(3, 2, &b);
        let mut vp = vec![[0.0; 6]; 5];
        m.apply(0.0, &mut vp);
        assert_eq!((vp[3][2], vp[4][2], m.histories.len()), (2.0, 1.0, 2));
        m.release(3);
        assert_eq!(m.driven.len(), 1);
    }
}
