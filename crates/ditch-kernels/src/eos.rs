//! Equations of state: pressure and sound speed from density.

use serde::{Deserialize, Serialize};

/// Pressure and sound speed as functions of density.
pub trait EquationOfState: Send + Sync {
    /// Pressure at density `rho`, after the cut-off (minimum) pressure.
    fn pressure(&self, rho: f64) -> f64;
    /// Sound speed c = sqrt(dp/drho) at density `rho`.
    fn sound_speed(&self, rho: f64) -> f64;
    /// Density at which the EOS (before the cut-off) gives pressure `p`.
    fn density(&self, p: f64) -> f64;
    /// Reference density.
    fn rho0(&self) -> f64;
    /// Reference sound speed.
    fn c0(&self) -> f64;
}

/// The Murnaghan/Tait equation of Groenenboom & Siemann (2015), eq. 6:
/// p = p0 + c0^2 rho0 / gamma ((rho / rho0)^gamma - 1), floored at `p_min`;
/// c^2 = dp/drho = c0^2 (rho / rho0)^(gamma - 1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tait {
    /// Reference density rho0 [kg/m^3].
    pub rho0: f64,
    /// Reference (numerical) sound speed c0 [m/s].
    pub c0: f64,
    /// Adiabatic exponent gamma (7 for water).
    pub gamma: f64,
    /// Background pressure p0 [Pa]; 0 for free surfaces.
    pub p0: f64,
    /// Cut-off (minimum) pressure [Pa], a simple cavitation model; -inf for none.
    pub p_min: f64,
}

impl Tait {
    /// Water: rho0 = 1000, gamma = 7, p0 = 0, no cut-off, with the given c0.
    pub fn water(c0: f64) -> Self {
        Self { rho0: 1000.0, c0, gamma: 7.0, p0: 0.0, p_min: f64::NEG_INFINITY }
    }
}

impl EquationOfState for Tait {
    #[inline]
    fn pressure(&self, rho: f64) -> f64 {
        let b = self.c0 * self.c0 * self.rho0 / self.gamma;
        (self.p0 + b * ((rho / self.rho0).powf(self.gamma) - 1.0)).max(self.p_min)
    }
    #[inline]
    fn sound_speed(&self, rho: f64) -> f64 {
        self.c0 * (rho / self.rho0).powf(0.5 * (self.gamma - 1.0))
    }
    fn density(&self, p: f64) -> f64 {
        let b = self.c0 * self.c0 * self.rho0 / self.gamma;
        self.rho0 * ((p - self.p0) / b + 1.0).powf(1.0 / self.gamma)
    }
    fn rho0(&self) -> f64 {
        self.rho0
    }
    fn c0(&self) -> f64 {
        self.c0
    }
}

/// The linear (acoustic) equation p = p0 + c0^2 (rho - rho0), floored at `p_min`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Linear {
    /// Reference density [kg/m^3].
    pub rho0: f64,
    /// Sound speed [m/s].
    pub c0: f64,
    /// Background pressure [Pa].
    pub p0: f64,
    /// Cut-off (minimum) pressure [Pa].
    pub p_min: f64,
}

impl EquationOfState for Linear {
    #[inline]
    fn pressure(&self, rho: f64) -> f64 {
        (self.p0 + self.c0 * self.c0 * (rho - self.rho0)).max(self.p_min)
    }
    #[inline]
    fn sound_speed(&self, _rho: f64) -> f64 {
        self.c0
    }
    fn density(&self, p: f64) -> f64 {
        self.rho0 + (p - self.p0) / (self.c0 * self.c0)
    }
    fn rho0(&self) -> f64 {
        self.rho0
    }
    fn c0(&self) -> f64 {
        self.c0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tait_sound_speed_is_the_pressure_slope() {
        let eos = Tait::water(40.0);
        for rho in [950.0, 1000.0, 1010.0, 1100.0] {
            let e = 1e-4;
            let dpdrho = (eos.pressure(rho + e) - eos.pressure(rho - e)) / (2.0 * e);
            assert!((dpdrho.sqrt() - eos.sound_speed(rho)).abs() < 1e-6);
            assert!((eos.density(eos.pressure(rho)) - rho).abs() < 1e-9);
        }
    }

    #[test]
    fn cut_off_floors_the_pressure() {
        let eos = Tait { p_min: -1e3, ..Tait::water(40.0) };
        assert_eq!(eos.pressure(900.0), -1e3);
        assert!(eos.pressure(999.99) > -1e3);
        let lin = Linear { rho0: 1000.0, c0: 10.0, p0: 0.0, p_min: 0.0 };
        assert_eq!(lin.pressure(990.0), 0.0);
        assert_eq!(lin.pressure(1001.0), 100.0);
    }
}
