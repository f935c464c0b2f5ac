//! Numerical parameters of the fluid, as read from a case file.

use serde::{Deserialize, Serialize};

/// Density correction applied in the continuity equation every step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Correction {
    /// Plain continuity, eq. 1 of Groenenboom & Siemann (2015).
    None,
    /// Molteni & Colagrossi (2009) density diffusion with coefficient delta.
    MolteniColagrossi {
        /// Diffusion coefficient (0.1 typical).
        delta: f64,
    },
    /// delta-SPH of Antuono et al. (2010): diffusion of the density minus its
    /// renormalised linear part.
    DeltaSph {
        /// Diffusion coefficient (0.1 typical).
        delta: f64,
    },
    /// The Rusanov-flux pressure correction of Groenenboom & Siemann (2015), eq. 7.
    Rusanov {
        /// Strength xi (0.5, the Rusanov flux).
        xi: f64,
    },
}

/// When the Shepard density filter runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Shepard {
    /// Never.
    Off,
    /// At a frequency in Hz of simulated time.
    Hz(f64),
    /// Every N steps.
    Steps(usize),
}

/// Particle regularization during the run, applied after the leap-frog update by
/// [`crate::Fluid::regularize`] (Groenenboom & Siemann 2015, section 3.2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Regularization {
    /// None (the default): a run pays nothing.
    #[default]
    Off,
    /// Colour-gradient shifting, eq. 10 (after Lind et al. 2012), with the Taylor
    /// correction of density, velocity and mass and exact totals of mass and momentum;
    /// particles near walls, symmetry planes and the free surface are exempt. See
    /// [`crate::shifting`].
    Cgs {
        /// alpha of eq. 10: the shift per application is -alpha h^2 grad C. Stable
        /// below about 0.6 (h = 1.2 dx) to 0.73 (h = 1.3 dx); 0.1-0.4 typical.
        alpha: f64,
        /// Apply every this many steps (at steps k * every, k >= 1).
        every: u64,
        /// Colour C = sum_j V_j W_ij below which a particle counts as free surface
        /// (default 0.8: a flat surface has 0.69-0.83 for h = 2-1.2 dx, the interior 1).
        /// A deficient neighbourhood (det of the renormalisation matrix below 0.5) counts
        /// as surface too.
        #[serde(default = "default_surface")]
        surface: f64,
    },
}

fn default_surface() -> f64 {
    0.8
}

/// Fluid numerics with documented defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FluidParams {
    /// Linear artificial viscosity alpha of eq. 3 (default 0.02: low, for water).
    pub alpha: f64,
    /// Quadratic artificial viscosity beta of eq. 3 (default 0).
    pub beta: f64,
    /// eta^2 / h_ij^2 of eq. 4 (default 0.01).
    pub eta2: f64,
    /// Courant number of the time step (default 0.25).
    pub cfl: f64,
    /// Factor of the force criterion sqrt(h / |a|) (default 0.25).
    pub cfl_force: f64,
    /// Density correction (default Rusanov xi = 0.5, the paper's default).
    pub correction: Correction,
    /// Shepard filter schedule (default off).
    pub shepard: Shepard,
    /// Verlet skin as a fraction of h (default 0.4).
    pub skin: f64,
    /// Re-sort particles by cell every this many neighbour rebuilds (default 8).
    pub sort_every: usize,
    /// Allowed density range over rho0; leaving it stops the run (default [0.5, 2]).
    pub rho_range: (f64, f64),
    /// Particle regularization during the run (default off).
    pub regularization: Regularization,
    /// Cavitation (default off): hold the density at the EOS cut-off density when the
    /// pressure is clamped at `p_min`. Below it the pressure no longer changes, so
    /// continuity would stretch a particle toward the density limit; with this the water
    /// opens a void between particles instead (a spray sheet in tension, a wake behind a
    /// fast plate). Off, tension recovers only once the stretched density is made up.
    pub cavitation: bool,
}

impl Default for FluidParams {
    fn default() -> Self {
        Self {
            alpha: 0.02,
            beta: 0.0,
            eta2: 0.01,
            cfl: 0.25,
            cfl_force: 0.25,
            correction: Correction::Rusanov { xi: 0.5 },
            shepard: Shepard::Off,
            skin: 0.4,
            sort_every: 8,
            rho_range: (0.5, 2.0),
            regularization: Regularization::Off,
            cavitation: false,
        }
    }
}
