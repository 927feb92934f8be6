//! The checks every scene value passes, in one place: the scene file's parser and the sweeps
//! of a job ([`super::keys`]) both call these, so a value is valid or not whichever way it
//! arrives. Each returns the checked value or a [`ValueError`] saying what is wrong with it;
//! the caller adds where it came from.

use glam::{Vec3, Vec4};

use crate::shading::material::VertexColor;

/// What is wrong with a scene value, one variant per check; its text is what a user reads
/// after the file, line and key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ValueError {
    /// A colour or intensity with a negative or non-finite component.
    #[error("components must be finite and >= 0 (got {got:?})")]
    NegativeColor {
        /// The value as given.
        got: [f32; 3],
    },
    /// A point or angle triple with a non-finite component.
    #[error("components must be finite (got {got:?})")]
    NotFinite {
        /// The value as given.
        got: [f32; 3],
    },
    /// A direction of length zero.
    #[error("must not be a zero-length vector")]
    ZeroLength,
    /// An exponent below zero or not finite.
    #[error("must be a finite number >= 0 (got {got})")]
    Exponent {
        /// The value as given.
        got: f32,
    },
    /// An angle outside `0..=max` degrees.
    #[error("must be in 0..={max} degrees (got {got})")]
    Degrees {
        /// The value as given.
        got: f32,
        /// The largest angle the key takes.
        max: f32,
    },
    /// A scale with a zero or non-finite component.
    #[error("must be finite and non-zero")]
    Scale,
    /// A background colour with a component outside `0..=1`.
    #[error("components must be in 0..=1")]
    Background,
    /// A `vertex_color` that names no [`VertexColor`].
    #[error("unknown vertex_color `{name}` (known: {})", VertexColor::NAMES.join(", "))]
    VertexColor {
        /// The name as given.
        name: String,
    },
    /// A sample count other than 1 or 4.
    #[error("must be 1 or 4 (got {got})")]
    Samples {
        /// The value as given.
        got: u32,
    },
}

/// `Result` of a check.
pub type Checked<T> = Result<T, ValueError>;

/// A colour or intensity: finite components, none negative.
pub fn rgb(c: [f32; 3]) -> Checked<Vec3> {
    let v = Vec3::from_array(c);
    if !v.is_finite() || v.min_element() < 0.0 {
        return Err(ValueError::NegativeColor { got: c });
    }
    Ok(v)
}

/// A point or an angle triple: finite components.
pub fn point(c: [f32; 3]) -> Checked<Vec3> {
    let v = Vec3::from_array(c);
    if !v.is_finite() {
        return Err(ValueError::NotFinite { got: c });
    }
    Ok(v)
}

/// A direction: finite and not zero; returned unit length.
pub fn direction(c: [f32; 3]) -> Checked<Vec3> {
    let v = point(c)?;
    if v.length_squared() == 0.0 || !v.length_squared().is_finite() {
        return Err(ValueError::ZeroLength);
    }
    Ok(v.normalize())
}

/// The specular exponent `n_s` (or a spot exponent): finite, >= 0.
pub fn exponent(n: f32) -> Checked<f32> {
    if !(n.is_finite() && n >= 0.0) {
        return Err(ValueError::Exponent { got: n });
    }
    Ok(n)
}

/// A spot light's cone half angle, degrees.
pub fn cutoff(degrees: f32) -> Checked<f32> {
    if !(0.0..=90.0).contains(&degrees) {
        return Err(ValueError::Degrees { got: degrees, max: 90.0 });
    }
    Ok(degrees)
}

/// A crease angle, degrees.
pub fn crease_angle(degrees: f32) -> Checked<f32> {
    if !(0.0..=180.0).contains(&degrees) {
        return Err(ValueError::Degrees { got: degrees, max: 180.0 });
    }
    Ok(degrees)
}

/// An object's scale: finite, no component zero (a negative one mirrors).
pub fn scale(c: [f32; 3]) -> Checked<Vec3> {
    let s = Vec3::from_array(c);
    if !s.is_finite() || s.x * s.y * s.z == 0.0 {
        return Err(ValueError::Scale);
    }
    Ok(s)
}

/// The background colour: every component in 0..=1.
pub fn background(c: [f32; 4]) -> Checked<Vec4> {
    let v = Vec4::from_array(c);
    if !v.is_finite() || v.min_element() < 0.0 || v.max_element() > 1.0 {
        return Err(ValueError::Background);
    }
    Ok(v)
}

/// What a material does with vertex colours.
pub fn vertex_color(name: &str) -> Checked<VertexColor> {
    VertexColor::from_name(name).ok_or_else(|| ValueError::VertexColor { name: name.to_string() })
}

/// Samples per pixel: 1 or 4.
pub fn samples(n: u32) -> Checked<u32> {
    if n != 1 && n != 4 {
        return Err(ValueError::Samples { got: n });
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_read_as_before() {
        assert_eq!(cutoff(120.0).unwrap_err().to_string(), "must be in 0..=90 degrees (got 120)");
        assert_eq!(crease_angle(-1.0).unwrap_err().to_string(), "must be in 0..=180 degrees (got -1)");
        assert_eq!(
            rgb([-1.0, 0.0, 0.0]).unwrap_err().to_string(),
            "components must be finite and >= 0 (got [-1.0, 0.0, 0.0])"
        );
        assert_eq!(samples(2).unwrap_err().to_string(), "must be 1 or 4 (got 2)");
    }
}
