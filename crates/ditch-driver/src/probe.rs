//! History columns: a [`Row`] takes each column's name, unit and value together, from
//! the parts ([`crate::Part::record`]) and from probes of the whole scene ([`Probe`]):
//! pressure gauges ([`Gauge`]) and the fluid's totals ([`FluidTotals`]). A recorder
//! fills one row at its first sample with the names and units (its header) and then
//! only the values, so the header and the values cannot part ways and nothing is
//! allocated for a row of values.

use std::fmt;

use ditch_kernels::Kernel;
use ditch_math::Vector;

use crate::scene::Scene;

/// One history row being filled.
#[derive(Clone, Debug, Default)]
pub struct Row {
    values: Vec<f64>,
    header: Option<Vec<(String, String)>>,
}

impl Row {
    /// A row that also keeps each column's name and unit.
    pub fn with_header() -> Self {
        Self { values: Vec::new(), header: Some(Vec::new()) }
    }

    /// A row of values only (its names are not formatted).
    pub fn values_only() -> Self {
        Self::default()
    }

    /// Append column `name` [`unit`] with `value`. Pass the name as `format_args!(...)`:
    /// it is formatted only for a row that keeps its header.
    pub fn put(&mut self, name: fmt::Arguments<'_>, unit: &str, value: f64) {
        if let Some(h) = &mut self.header {
            h.push((name.to_string(), unit.to_string()));
        }
        self.values.push(value);
    }

    /// Start the row over (the header too, if it keeps one).
    pub fn clear(&mut self) {
        self.values.clear();
        if let Some(h) = &mut self.header {
            h.clear();
        }
    }

    /// The values, in column order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The (name, unit) of each column, if the row keeps them.
    pub fn header(&self) -> Option<&[(String, String)]> {
        self.header.as_deref()
    }
}

/// The units of a dimension's history columns: per unit width in 2D.
#[derive(Clone, Copy, Debug)]
pub struct Units {
    /// Force.
    pub force: &'static str,
    /// Impulse and momentum.
    pub impulse: &'static str,
    /// Energy and work.
    pub energy: &'static str,
    /// Mass.
    pub mass: &'static str,
    /// Wetted extent: a length in 2D, an area in 3D.
    pub wetted: &'static str,
    /// Axis names of the components.
    pub axes: &'static [&'static str],
}

impl Units {
    /// The units in dimension `V`.
    pub fn of<V: Vector>() -> Self {
        if V::DIM == 2 {
            Self { force: "N/m", impulse: "N s/m", energy: "J/m", mass: "kg/m", wetted: "m", axes: &["x", "z"] }
        } else {
            Self { force: "N", impulse: "N s", energy: "J", mass: "kg", wetted: "m^2", axes: &["x", "y", "z"] }
        }
    }

    /// Columns `{prefix}{axis}` of vector `v`, one per component.
    pub fn put_vector<V: Vector>(&self, row: &mut Row, prefix: fmt::Arguments<'_>, unit: &str, v: V) {
        for (a, axis) in self.axes.iter().enumerate() {
            row.put(format_args!("{prefix}{axis}"), unit, v[a]);
        }
    }
}

/// A history probe of the whole scene.
pub trait Probe<V: Vector, K: Kernel>: Send + Sync {
    /// Its columns: name, unit and value of each, together.
    fn record(&self, scene: &Scene<V, K>, row: &mut Row);
}

/// A pressure gauge at a point, fixed or riding on a node of a part. It interpolates
/// the fluid pressure (Shepard) at its point; a gauge with a `window` > 0 on a part
/// that can say ([`crate::Part::contact_pressure`]) reads instead the contact pressure
/// over that face size.
#[derive(Clone, Debug)]
pub struct Gauge<V> {
    /// Name, used in history headers (`{name}_p`).
    pub name: String,
    /// Position at the start [m].
    pub point: V,
    /// The part and node it rides on (it moves with the node).
    pub on: Option<(usize, usize)>,
    /// Face size of a contact-pressure gauge [m] (diameter in 3D); 0 interpolates.
    pub window: f64,
}

impl<V: Vector> Gauge<V> {
    /// Its position now.
    pub fn position<K: Kernel>(&self, scene: &Scene<V, K>) -> V {
        match self.on {
            Some((p, n)) => self.point + scene.parts[p].node_displacement(n),
            None => self.point,
        }
    }

    /// The pressure it reads now [Pa]: the Shepard-interpolated fluid pressure at its
    /// point (0 where dry), or the contact pressure on its part when it has a window.
    pub fn pressure<K: Kernel>(&self, scene: &Scene<V, K>) -> f64 {
        let x = self.position(scene);
        let contact = match self.on {
            Some((p, _)) if self.window > 0.0 => scene.parts[p].contact_pressure(x, self.window),
            _ => None,
        };
        contact.unwrap_or_else(|| scene.fluid.sample(x, 0.1).map_or(0.0, |s| s.p))
    }
}

impl<V: Vector, K: Kernel> Probe<V, K> for Gauge<V> {
    fn record(&self, scene: &Scene<V, K>, row: &mut Row) {
        row.put(format_args!("{}_p", self.name), "Pa", self.pressure(scene));
    }
}

/// The fluid's totals: mass, mean density, kinetic and potential energy, momentum, and
/// the foremost and highest particle (a surge front, a free-surface level).
#[derive(Clone, Copy, Debug, Default)]
pub struct FluidTotals;

impl<V: Vector, K: Kernel> Probe<V, K> for FluidTotals {
    fn record(&self, scene: &Scene<V, K>, row: &mut Row) {
        let u = Units::of::<V>();
        let p = &scene.fluid.parts;
        let n = p.n_fluid;
        let g = -scene.fluid.gravity.vertical();
        row.put(format_args!("mass"), u.mass, p.total_mass());
        row.put(format_args!("rho_mean"), "kg/m^3", p.rho_n[..n].iter().sum::<f64>() / n as f64);
        row.put(format_args!("kinetic"), u.energy, p.kinetic_energy());
        row.put(format_args!("potential"), u.energy, p.potential_energy(g));
        // sum m v at the half step, where the leap-frog and the FE nodes keep theirs
        let momentum = (0..n).fold(V::ZERO, |m, i| m + p.vel[i] * p.mass[i]);
        u.put_vector(row, format_args!("momentum_"), u.impulse, momentum);
        let x_max = p.pos[..n].iter().map(|x| x[0]).fold(f64::NEG_INFINITY, f64::max);
        row.put(format_args!("x_max"), "m", x_max);
        let z_max = p.pos[..n].iter().map(|x| x.vertical()).fold(f64::NEG_INFINITY, f64::max);
        row.put(format_args!("z_max"), "m", z_max);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_keeps_names_only_when_asked() {
        let (mut h, mut v) = (Row::with_header(), Row::values_only());
        for row in [&mut h, &mut v] {
            row.put(format_args!("{}_p", "g1"), "Pa", 1.5);
            Units::of::<ditch_math::DVec2>().put_vector(row, format_args!("plate_F"), "N/m", ditch_math::DVec2::X);
        }
        assert_eq!(h.values(), v.values());
        assert_eq!(h.values(), &[1.5, 1.0, 0.0]);
        let names: Vec<&str> = h.header().unwrap().iter().map(|c| c.0.as_str()).collect();
        assert_eq!(names, ["g1_p", "plate_Fx", "plate_Fz"]);
        assert!(v.header().is_none());
    }
}
