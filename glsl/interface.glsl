#extension GL_EXT_control_flow_attributes : require

// The data every pipeline sees: specialisation constants, two uniform blocks, two storage
// buffers and the push constants. Twin: src/draw/gpu_types.rs (#[repr(C)] structs with the same
// fields, in the same order, and `ShaderConstants`).
// The constants (TERM_*, FLAG_*, LIGHT_*, SPECIALISED_LIGHTS, BINDING_*) come from src/shading/defines.rs via -D.
//
// Space: all lighting happens in world space. Clip space is Vulkan's (y down, z in 0..1).

// Where a light is and how it falls off. Its intensities reach the shaders only multiplied by
// a material's coefficients, in `light_products[]`.
struct Light {
    vec3 position;       // point and spot
    uint kind;           // LIGHT_*
    vec3 direction;      // unit vector, the way the light travels (directional and spot)
    float cos_cutoff;    // spot: cosine of the cone's half angle
    vec3 attenuation;    // a, b, c of 1/(a + b·d + c·d²)
    float exponent;      // spot exponent e
};

// A material's light-independent part (OpenGL's gl_FrontLightModelProduct).
struct Material {
    vec3 scene_color;    // k_e + k_a·I_La, each only if its term is on
    float shininess;     // n_s
    vec3 diffuse;        // k_d, read only by the unlit benchmark baseline
    float pad0;
    vec3 emissive;       // k_e if its term is on, for the term passes
    float pad1;
    vec3 scene_ambient;  // k_a·I_La if its term is on, for the term passes
    float pad2;
};

// One material's coefficients times one light's intensities (OpenGL's gl_FrontLightProduct).
// Computed once on the CPU: a fragment then reads 9 numbers per light instead of 18 (lavapipe
// fetches each buffer value lane by lane, so this is most of a light's cost there).
struct LightProduct {
    vec3 ambient;        // k_a·I_a,j
    float pad0;
    vec3 diffuse;        // k_d·I_d,j
    float pad1;
    vec3 specular;       // k_s·I_s,j
    float pad2;
};

// Where each value is read from is a matter of speed on lavapipe (llvmpipe 22.3 and 25.0), not
// of results: it loads a storage buffer lane by lane, one branch per lane and component, but a
// uniform block at an offset known when the shader is compiled once, for all lanes. So the
// light geometry and products of the specialised lights (of which a fragment reads about 20
// numbers) come from uniform blocks at constant offsets: the frame's copy of the first
// SPECIALISED_LIGHTS lights, and the draw's material row, bound with a dynamic offset per
// draw. The storage buffers are read only for lights past those.
layout(set = 0, binding = BINDING_FRAME, std140) uniform Frame {
    mat4 view_proj;      // world -> clip
    vec4 eye;            // xyz: eye position (world)
    vec4 view_back;      // xyz: unit vector towards the viewer, used when FLAG_VIEWER_INFINITE
    Light lights[SPECIALISED_LIGHTS]; // lights[0..SPECIALISED_LIGHTS] (the rest zeros)
} frame;

// The draw's row of materials: the material, and its products with the specialised lights.
layout(set = 0, binding = BINDING_MATERIAL_ROW, std140) uniform MaterialRow {
    Material material;
    LightProduct products[SPECIALISED_LIGHTS]; // light_products[row·LIGHT_COUNT + j] (the rest zeros)
} row;

layout(set = 0, binding = BINDING_LIGHTS, std430) readonly buffer Lights {
    Light lights[];
};

// Material row i's product with light j is element i·LIGHT_COUNT + j.
layout(set = 0, binding = BINDING_LIGHT_PRODUCTS, std430) readonly buffer LightProducts {
    LightProduct light_products[];
};

layout(push_constant, std430) uniform Object {
    mat4 model;          // object -> world
    mat3 normal_matrix;  // inverse transpose of model's upper 3x3
    uint material;       // material row shaded with (`row` is bound at it)
    uint object_id;      // 1-based index of the scene's object, for the object_id pass
    uint material_id;    // 1-based index of the scene's material, for the material_id pass
    uint vertex_color;   // VERTEX_COLOR_*: what the vertex colour replaces
} object;

// Fixed when a pipeline is created. lavapipe executes both sides of every branch, so a
// scene's options and light kinds are compiled in: each pipeline keeps only the code and the
// loads its scene needs (measured: Phong frames 2.4x -> about 1.55x the unlit baseline on the
// bunny; with the light products, about 1.33x).
layout(constant_id = 0) const uint FLAGS = 0u;        // TERM_* | FLAG_*
layout(constant_id = 1) const uint LIGHT_COUNT = 0u;  // length of lights[]
layout(constant_id = 2) const uint LIGHT_KINDS = 0u;  // LIGHT_* of the first SPECIALISED_LIGHTS lights, 2 bits each
layout(constant_id = 3) const uint LIGHT_AMBIENT = 0u; // bit j: light j (< SPECIALISED_LIGHTS) has I_a,j != 0

bool has_flag(uint flag) {
    return (FLAGS & flag) != 0u;
}
