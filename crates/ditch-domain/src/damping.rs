//! Damping zones: particles brought back smoothly to their undisturbed state.

use serde::{Deserialize, Serialize};

/// A slab `start..end` across `axis` in which particles are relaxed toward their
/// initial state: position (every component but the periodic axes), velocity and density
/// (the undisturbed hydrostatic state they started in), as the damping zone of
/// Groenenboom & Siemann (2015, section 3.4) that makes re-entering water undisturbed.
///
/// The strength ramps smoothly from 0 at `start` to 1 at `end` with the smoothstep
/// s = xi^2 (3 - 2 xi), so the zone adds no step to the flow; in it a state q relaxes as
/// dq/dt = -s (q - q0) / tau, integrated exactly over each step
/// (q += (1 - exp(-s dt / tau)) (q0 - q)), so the result does not depend on the step.
/// Coordinates along a translating axis are relative to the domain's t = 0 position and
/// move with it. Water that came in through a periodic face is restored whatever its
/// height, as the paper has it: wake and spray rejoin the rows (initial positions off the
/// periodic axes) they left; kept at its height, the wake's spray stopped in the zone
/// fell back as a heap ahead of the structure. Spray that reached the zone from inside
/// (thrown ahead of the structure; above the highest initial particle) is relaxed in
/// velocity and density only: it has no row to rejoin there, and pulled down it would be
/// pushed into the water the flow then receives.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingZone {
    /// Axis across the zone.
    pub axis: usize,
    /// Where damping begins (strength 0) [m].
    pub start: f64,
    /// Where it is complete (strength 1, usually the domain face) [m].
    pub end: f64,
    /// Relaxation time tau at full strength [s]: small against the time water takes to
    /// cross the zone.
    pub relaxation_time: f64,
    /// What is restored (default all of the initial state).
    #[serde(default)]
    pub restore: Restore,
}

/// The part of the initial state a damping zone restores.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Restore {
    /// Position (but along periodic axes), velocity and density: water re-entering a
    /// translating domain comes back undisturbed.
    #[default]
    All,
    /// Velocity only: a wave absorber at a side or the bottom, which leaves the level
    /// and the hydrostatic state to the flow.
    Velocity,
}

impl DampingZone {
    /// Strength in 0..=1 at coordinate `x` along the axis (shifted by the domain's translation).
    #[inline]
    pub fn strength(&self, x: f64, shift: f64) -> f64 {
        let xi = ((x - shift - self.start) / (self.end - self.start)).clamp(0.0, 1.0);
        xi * xi * (3.0 - 2.0 * xi)
    }

    /// Fraction of the way back to the initial state covered in a step `dt` at strength `s`.
    #[inline]
    pub fn blend(&self, s: f64, dt: f64) -> f64 {
        if s <= 0.0 { 0.0 } else { 1.0 - (-s * dt / self.relaxation_time).exp() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_is_smooth_and_bounded() {
        let z = DampingZone { axis: 0, start: 1.0, end: 0.0, relaxation_time: 1e-3, restore: Restore::All };
        assert_eq!(z.strength(1.5, 0.0), 0.0);
        assert_eq!(z.strength(-0.5, 0.0), 1.0);
        assert!((z.strength(0.5, 0.0) - 0.5).abs() < 1e-15);
        assert!((z.strength(1.5, 1.0) - 0.5).abs() < 1e-15, "moves with the shift");
        // two half steps blend as much as one full step
        let (a, b) = (z.blend(0.7, 1e-4), z.blend(0.7, 2e-4));
        assert!((1.0 - (1.0 - a) * (1.0 - a) - b).abs() < 1e-14);
    }
}
