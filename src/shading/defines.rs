// Constants shared by the Rust code and the GLSL in `glsl/`.
//
// This file is the only source of these numbers: `build.rs` `include!`s it and passes every
// entry of `SHADER_DEFINES` to the GLSL compiler as `-DNAME=VALUE`, and the library uses the
// named constants. Keep it free of anything but `pub const` items.

/// `Frame::flags` bit: add the emissive term `k_e`.
pub const TERM_EMISSIVE: u32 = 1 << 0;
/// `Frame::flags` bit: add the ambient terms `k_a·I_La` and `k_a·I_a,j`.
pub const TERM_AMBIENT: u32 = 1 << 1;
/// `Frame::flags` bit: add the Lambertian term `k_d·I_d,j·(N·L_j)`.
pub const TERM_DIFFUSE: u32 = 1 << 2;
/// `Frame::flags` bit: add the specular term `k_s·I_s,j·S_j`.
pub const TERM_SPECULAR: u32 = 1 << 3;
/// `Frame::flags` bit: Phong `(V·R)^n` instead of Blinn-Phong `(N·H)^n`.
pub const FLAG_SPECULAR_PHONG: u32 = 1 << 4;
/// `Frame::flags` bit: the viewer is at infinity (V is the camera's backward axis).
pub const FLAG_VIEWER_INFINITE: u32 = 1 << 5;
/// `Frame::flags` bit: back faces are lit with the flipped normal.
pub const FLAG_TWO_SIDED: u32 = 1 << 6;
/// `Frame::flags` bit: clamp each channel to [0, 1] (off only for float output).
pub const FLAG_CLAMP: u32 = 1 << 7;
/// `Frame::flags` bit: some draw of the scene uses its mesh's vertex colours (compiles the
/// colour code in; `ObjectPush::vertex_color` then says what each draw's colour replaces).
pub const FLAG_VERTEX_COLORS: u32 = 1 << 8;

/// `ObjectPush::vertex_color`: the draw's mesh has no colours, or its material ignores them.
pub const VERTEX_COLOR_NONE: u32 = 0;
/// `ObjectPush::vertex_color`: the colour `c` replaces `k_d` and `k_a`.
pub const VERTEX_COLOR_DIFFUSE: u32 = 1;
/// `ObjectPush::vertex_color`: the colour `c` replaces `k_e`.
pub const VERTEX_COLOR_EMISSIVE: u32 = 2;

/// `Light::kind` for a directional light.
pub const LIGHT_DIRECTIONAL: u32 = 0;
/// `Light::kind` for a point light.
pub const LIGHT_POINT: u32 = 1;
/// `Light::kind` for a spot light.
pub const LIGHT_SPOT: u32 = 2;

/// Lights whose kind (and whether they have an ambient intensity) is a specialisation
/// constant; any further lights are read in a plain loop.
pub const SPECIALISED_LIGHTS: u32 = 16;

/// Descriptor set 0, binding of the `Frame` uniform buffer.
pub const BINDING_FRAME: u32 = 0;
/// Descriptor set 0, binding of the `Light` storage buffer.
pub const BINDING_LIGHTS: u32 = 1;
/// Descriptor set 0, binding of the draw's `MaterialRow` uniform block (a dynamic offset per
/// draw picks the row).
pub const BINDING_MATERIAL_ROW: u32 = 2;
/// Descriptor set 0, binding of the `LightProduct` storage buffer.
pub const BINDING_LIGHT_PRODUCTS: u32 = 3;

/// Every constant above, by the name the GLSL sees.
#[allow(dead_code)] // read by build.rs, which `include!`s this file
pub const SHADER_DEFINES: &[(&str, u32)] = &[
    ("TERM_EMISSIVE", TERM_EMISSIVE),
    ("TERM_AMBIENT", TERM_AMBIENT),
    ("TERM_DIFFUSE", TERM_DIFFUSE),
    ("TERM_SPECULAR", TERM_SPECULAR),
    ("FLAG_SPECULAR_PHONG", FLAG_SPECULAR_PHONG),
    ("FLAG_VIEWER_INFINITE", FLAG_VIEWER_INFINITE),
    ("FLAG_TWO_SIDED", FLAG_TWO_SIDED),
    ("FLAG_CLAMP", FLAG_CLAMP),
    ("FLAG_VERTEX_COLORS", FLAG_VERTEX_COLORS),
    ("VERTEX_COLOR_NONE", VERTEX_COLOR_NONE),
    ("VERTEX_COLOR_DIFFUSE", VERTEX_COLOR_DIFFUSE),
    ("VERTEX_COLOR_EMISSIVE", VERTEX_COLOR_EMISSIVE),
    ("LIGHT_DIRECTIONAL", LIGHT_DIRECTIONAL),
    ("LIGHT_POINT", LIGHT_POINT),
    ("LIGHT_SPOT", LIGHT_SPOT),
    ("SPECIALISED_LIGHTS", SPECIALISED_LIGHTS),
    ("BINDING_FRAME", BINDING_FRAME),
    ("BINDING_LIGHTS", BINDING_LIGHTS),
    ("BINDING_MATERIAL_ROW", BINDING_MATERIAL_ROW),
    ("BINDING_LIGHT_PRODUCTS", BINDING_LIGHT_PRODUCTS),
];
