//! The checks every scene value passes, in one place: the scene file's parser and the sweeps
//! of a job ([`super::keys`]) both call these, so a value is valid or not whichever way it
//! arrives. Each returns the checked value or what is wrong with it, in words; the caller adds
//! where it came from.

use glam::{Vec3, Vec4};

/// A colour or intensity: finite components, none negative.
pub fn rgb(c: [f32; 3]) -> Result<Vec3, String> {
    let v = Vec3::from_array(c);
    if !v.is_finite() || v.min_element() < 0.0 {
        return Err(format!("components must be finite and >= 0 (got {c:?})"));
    }
    Ok(v)
}

/// A point or an angle triple: finite components.
pub fn point(c: [f32; 3]) -> Result<Vec3, String> {
    let v = Vec3::from_array(c);
    if !v.is_finite() {
        return Err(format!("components must be finite (got {c:?})"));
    }
    Ok(v)
}

/// A direction: finite and not zero; returned unit length.
pub fn direction(c: [f32; 3]) -> Result<Vec3, String> {
    let v = point(c)?;
    if v.length_squared() == 0.0 || !v.length_squared().is_finite() {
        return Err("must not be a zero-length vector".into());
    }
    Ok(v.normalize())
}

/// The specular exponent `n_s` (or a spot exponent): finite, >= 0.
pub fn exponent(n: f32) -> Result<f32, String> {
    if !(n.is_finite() && n >= 0.0) {
        return Err(format!("must be a finite number >= 0 (got {n})"));
    }
    Ok(n)
}

/// A spot light's cone half angle, degrees.
pub fn cutoff(degrees: f32) -> Result<f32, String> {
    if !(0.0..=90.0).contains(&degrees) {
        return Err(format!("must be in 0..=90 degrees (got {degrees})"));
    }
    Ok(degrees)
}

/// A crease angle, degrees.
pub fn crease_angle(degrees: f32) -> Result<f32, String> {
    if !(0.0..=180.0).contains(&degrees) {
        return Err(format!("must be in 0..=180 degrees (got {degrees})"));
    }
    Ok(degrees)
}

/// An object's scale: finite, no component zero (a negative one mirrors).
pub fn scale(c: [f32; 3]) -> Result<Vec3, String> {
    let s = Vec3::from_array(c);
    if !s.is_finite() || s.x * s.y * s.z == 0.0 {
        return Err("must be finite and non-zero".into());
    }
    Ok(s)
}

/// The background colour: every component in 0..=1.
pub fn background(c: [f32; 4]) -> Result<Vec4, String> {
    let v = Vec4::from_array(c);
    if !v.is_finite() || v.min_element() < 0.0 || v.max_element() > 1.0 {
        return Err("components must be in 0..=1".into());
    }
    Ok(v)
}

/// What a material does with vertex colours.
pub fn vertex_color(name: &str) -> Result<crate::shading::material::VertexColor, String> {
    use crate::shading::material::VertexColor;
    VertexColor::from_name(name)
        .ok_or_else(|| format!("unknown vertex_color `{name}` (known: {})", VertexColor::NAMES.join(", ")))
}

/// Samples per pixel: 1 or 4.
pub fn samples(n: u32) -> Result<u32, String> {
    if n != 1 && n != 4 {
        return Err(format!("must be 1 or 4 (got {n})"));
    }
    Ok(n)
}
