#extension GL_EXT_control_flow_attributes : require

// The data every pipeline sees: specialisation constants, one uniform block, two storage
// buffers and the push constants. Twin: src/gpu_types.rs (#[repr(C)] structs with the same
// fields, in the same order, and `ShaderConstants`).
// The constants (TERM_*, FLAG_*, LIGHT_*, BINDING_*) come from src/shader_defines.rs via -D.
//
// Space: all lighting happens in world space. Clip space is Vulkan's (y down, z in 0..1).

layout(set = 0, binding = BINDING_FRAME, std140) uniform Frame {
    mat4 view_proj;      // world -> clip
    vec4 eye;            // xyz: eye position (world)
    vec4 view_back;      // xyz: unit vector towards the viewer, used when FLAG_VIEWER_INFINITE
    vec4 ambient;        // rgb: global ambient intensity I_La
} frame;

struct Light {
    vec3 position;       // point and spot
    uint kind;           // LIGHT_*
    vec3 direction;      // unit vector, the way the light travels (directional and spot)
    float cos_cutoff;    // spot: cosine of the cone's half angle
    vec3 ambient;        // I_a,j
    float exponent;      // spot exponent e
    vec3 diffuse;        // I_d,j
    float pad0;
    vec3 specular;       // I_s,j
    float pad1;
    vec3 attenuation;    // a, b, c of 1/(a + b·d + c·d²)
    float pad2;
};

struct Material {
    vec3 emissive;       // k_e
    float shininess;     // n_s
    vec3 ambient;        // k_a
    float pad0;
    vec3 diffuse;        // k_d
    float pad1;
    vec3 specular;       // k_s
    float pad2;
};

layout(set = 0, binding = BINDING_LIGHTS, std430) readonly buffer Lights {
    Light lights[];
};

layout(set = 0, binding = BINDING_MATERIALS, std430) readonly buffer Materials {
    Material materials[];
};

layout(push_constant, std430) uniform Object {
    mat4 model;          // object -> world
    mat3 normal_matrix;  // inverse transpose of model's upper 3x3
    uint material;       // index into materials[]
} object;

// Fixed when a pipeline is created. lavapipe executes both sides of every branch, so a
// scene's options and light kinds are compiled in: each pipeline keeps only the code its scene
// needs (measured: Phong frames 2.4x -> about 1.55x the unlit baseline on the bunny).
layout(constant_id = 0) const uint FLAGS = 0u;        // TERM_* | FLAG_*
layout(constant_id = 1) const uint LIGHT_COUNT = 0u;  // length of lights[]
layout(constant_id = 2) const uint LIGHT_KINDS = 0u;  // LIGHT_* of lights 0..15, 2 bits each

bool has_flag(uint flag) {
    return (FLAGS & flag) != 0u;
}
