//! [`FillError`]: why a fill could not be made, naming the field and its value.

/// Why [`crate::fill`] refused a specification or could not fill it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FillError {
    /// A value out of its range; `field` is its path in the [`crate::FillSpec`].
    #[error("{field} = {value}: {reason}")]
    Invalid {
        /// Path of the field, e.g. `size.h_max`.
        field: String,
        /// The value as written.
        value: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A point or direction with the wrong number of components.
    #[error("{field} has {got} components, expected {expected} (the fill is {expected}D)")]
    Dimension {
        /// Path of the field.
        field: String,
        /// Components given.
        got: usize,
        /// Components expected.
        expected: usize,
    },
    /// A domain surface that is not closed, so it encloses no volume.
    #[error("{field}: the surface is not closed ({detail})")]
    OpenSurface {
        /// Path of the field.
        field: String,
        /// Which edge or node is not shared by exactly two faces.
        detail: String,
    },
    /// The fill would need more particles than `max_particles` allows.
    #[error("max_particles = {limit}: the size field needs about {needed} particles in this domain")]
    TooManyParticles {
        /// Particles the size field asks for.
        needed: usize,
        /// The limit set.
        limit: usize,
    },
    /// No particle fits in the domain at the requested size.
    #[error("domain: no particle fits (volume {volume}, size field h >= {h_min})")]
    Empty {
        /// Domain volume.
        volume: f64,
        /// Smallest h of the size field.
        h_min: f64,
    },
}

impl FillError {
    /// A [`FillError::Invalid`].
    pub(crate) fn invalid(field: impl Into<String>, value: impl std::fmt::Display, reason: impl Into<String>) -> Self {
        Self::Invalid { field: field.into(), value: value.to_string(), reason: reason.into() }
    }
}

/// A point or direction of the case file as a vector of dimension `V::DIM`.
pub(crate) fn vector<V: ditch_math::Vector>(field: &str, c: &[f64]) -> Result<V, FillError> {
    if c.len() != V::DIM {
        return Err(FillError::Dimension { field: field.into(), got: c.len(), expected: V::DIM });
    }
    if let Some(x) = c.iter().find(|x| !x.is_finite()) {
        return Err(FillError::invalid(field, x, "coordinates must be finite"));
    }
    Ok(V::from_slice(c))
}

/// `x` must be positive and finite.
pub(crate) fn positive(field: &str, x: f64) -> Result<f64, FillError> {
    if x > 0.0 && x.is_finite() { Ok(x) } else { Err(FillError::invalid(field, x, "must be positive and finite")) }
}
