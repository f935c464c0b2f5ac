//! Conditions on the fluid's domain, applied after each step: periodic axes whose faces
//! may follow a part, damping zones ([`ditch_domain::Domain`]), or any other
//! [`DomainCondition`].

use ditch_domain::Domain;
use ditch_math::Vector;
use ditch_particles::Particles;

use crate::probe::Row;

/// What a translating domain follows: node `node` of part `part` (any node of a rigid
/// body).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Follow {
    /// Part index in the scene.
    pub part: usize,
    /// Node of its surface.
    pub node: usize,
}

/// A condition on the fluid's domain.
pub trait DomainCondition<V: Vector>: Send + Sync {
    /// After the fluid's step `dt`: act on its particles. `follow` is the displacement
    /// since the start of what the scene's [`Follow`] names, if it names one.
    fn apply(&mut self, parts: &mut Particles<V>, dt: f64, follow: Option<V>);
    /// Before [`DomainCondition::apply`]: the particles (by id) the parts hold in place
    /// (tied to a far field), which a condition must not move.
    fn hold(&mut self, _ids: &[u32]) {}
    /// Its history columns, if it has any.
    fn record(&self, _row: &mut Row) {}
    /// The translating window, (axis, lo, hi) now, if it moves one.
    fn window(&self) -> Option<(usize, f64, f64)> {
        None
    }
}

impl<V: Vector> DomainCondition<V> for Domain<V> {
    /// The translating faces are moved to the followed displacement along their axis,
    /// then the particles are wrapped and damped.
    fn apply(&mut self, parts: &mut Particles<V>, dt: f64, follow: Option<V>) {
        if let Some(u) = follow {
            let axis = self.periodic.iter().find(|a| a.translating).map_or(0, |a| a.axis);
            self.translate(u[axis] - self.shift());
        }
        Domain::apply(self, parts, dt);
    }

    fn hold(&mut self, ids: &[u32]) {
        Domain::hold(self, ids);
    }

    fn window(&self) -> Option<(usize, f64, f64)> {
        let a = self.periodic.iter().find(|a| a.translating)?;
        Some((a.axis, a.lo + self.shift(), a.hi + self.shift()))
    }

    /// `domain_shift` (how far the translating faces moved) and `wrapped` (particles
    /// wrapped across a periodic face so far).
    fn record(&self, row: &mut Row) {
        row.put(format_args!("domain_shift"), "m", self.shift());
        row.put(format_args!("wrapped"), "-", self.n_wrapped() as f64);
    }
}
