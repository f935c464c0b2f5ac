//! Penalty node-to-face contact (Groenenboom & Siemann 2015, section 2.2): slave
//! points (SPH particles) that come closer than the contact thickness to a master
//! face (a wall segment, a body triangle, the outer face of an FE part) are
//! pushed back by a force proportional to the penetration; the equal and
//! opposite force goes to the face's nodes through the closest point's weights.
//!
//! Slaves and masters are plain arrays ([`Slaves`], [`MasterSurface`]): the
//! crate knows no particle and no element, so the fluid and the structure stay
//! independent of each other.
//!
//! Faces are one-sided (outer faces of solids) or two-sided (shell and beam
//! mid-surfaces, with half their thickness added to the reach); optional Coulomb
//! friction.
//!
//! Not for: tied contact (yet), self-contact of structures.
//!
//! ```
//! use ditch_contact::{ContactParams, MasterSurface, Slaves, Contact};
//! use ditch_math::DVec2;
//! // A floor segment from (-1, 0) to (1, 0): its normal points up (+z).
//! let floor = MasterSurface::new(vec![DVec2::new(-1.0, 0.0), DVec2::new(1.0, 0.0)], vec![[0, 1, 0]]);
//! let params = ContactParams { thickness: 0.01, ..ContactParams::default() };
//! let mut contact = Contact::new(params, 100.0);
//! let (pos, vel, mass) = ([DVec2::new(0.0, 0.004)], [DVec2::ZERO], [0.1]);
//! let mut force = [DVec2::ZERO];
//! let mut surf = floor;
//! contact.apply(Slaves { pos: &pos, vel: &vel, mass: &mass }, &mut surf, &mut force);
//! assert!(force[0].y > 0.0);                     // the particle is pushed up
//! assert!((surf.total_force() + force[0]).length() < 1e-12); // and the floor down
//! ```

mod penalty;

pub use penalty::{Contact, ContactParams, MasterSurface, Slaves};
