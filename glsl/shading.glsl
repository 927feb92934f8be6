// The shading equation, per RGB channel:
//
//   I = k_e + k_a·I_La + Σ_j f_att,j · f_spot,j · [ k_a·I_a,j + B_j·( k_d·I_d,j·(N·L_j) + k_s·I_s,j·S_j ) ]
//
// Twin: src/shading/mod.rs. Same functions, same term names, same order of operations (the CPU
// reference is held to this file bit for bit on lavapipe, so an edit here is an edit there).
// All vectors are in world space; n, v are unit vectors.
//
// A vertex colour c replaces coefficients per point (vertex_color, VERTEX_COLOR_*): k_d and k_a
// (the material's row then holds the products with k_d = k_a = 1, the intensities themselves,
// and c multiplies them here), or k_e. Compiled in only with FLAG_VERTEX_COLORS.

// x^e for x >= 0, with 0^0 = 1 (GLSL leaves pow(0, 0) undefined).
float power(float x, float e) {
    return e == 0.0 ? 1.0 : pow(x, e);
}

// f_att: 1/(a + b·d + c·d²) for point and spot lights, 1 for directional lights.
float attenuation(Light light, uint kind, float d) {
    if (kind == LIGHT_DIRECTIONAL) {
        return 1.0;
    }
    vec3 k = light.attenuation;
    // Written in the Horner form NIR would factor `a + b·d + c·d²` into anyway, so that this
    // file and its twin read the same.
    return 1.0 / (k.x + d * (k.y + k.z * d));
}

// f_spot: max(-L·D, 0)^e inside the cone, 0 outside; 1 for other lights.
float spot(Light light, uint kind, vec3 l) {
    if (kind != LIGHT_SPOT) {
        return 1.0;
    }
    float cos_angle = dot(-l, light.direction);
    if (cos_angle < light.cos_cutoff) {
        return 0.0;
    }
    return power(max(cos_angle, 0.0), light.exponent);
}

// S_j: Blinn-Phong max(N·H, 0)^n_s, or Phong max(V·R, 0)^n_s with R = 2(N·L)N - L.
float specular_factor(vec3 n, vec3 l, vec3 v, float n_dot_l, float shininess) {
    if (has_flag(FLAG_SPECULAR_PHONG)) {
        vec3 r = (2.0 * n_dot_l) * n - l;
        float v_dot_r = dot(v, r);
        return power(max(v_dot_r, 0.0), shininess);
    }
    vec3 h = normalize(l + v);
    float n_dot_h = dot(n, h);
    return power(max(n_dot_h, 0.0), shininess);
}

// V: towards the viewer, from the point (local) or the camera's backward axis (infinite).
vec3 view_vector(vec3 p) {
    if (has_flag(FLAG_VIEWER_INFINITE)) {
        return frame.view_back.xyz;
    }
    return normalize(frame.eye.xyz - p);
}

// Light j's parts before they are summed: f = f_att·f_spot and the bracket's three terms.
struct LightParts {
    float f;
    vec3 ambient;   // k_a·I_a,j
    vec3 diffuse;   // B_j·k_d·I_d,j·(N·L_j)
    vec3 specular;  // B_j·k_s·I_s,j·S_j
};

// Light j's parts, with the products k·I of the material and this light in `k`. `kind`, and
// `ambient` (false: I_a,j = 0, so k.ambient is zero and need not be read), are passed apart so
// that they can be constants.
LightParts light_parts(Light light, uint kind, bool ambient, LightProduct k, float shininess, vec3 p, vec3 n, vec3 v) {
    vec3 l;
    float d = 0.0;
    if (kind == LIGHT_DIRECTIONAL) {
        l = -light.direction;
    } else {
        vec3 to_light = light.position - p;
        d = length(to_light);
        l = to_light / d;
    }
    float n_dot_l = dot(n, l);
    vec3 light_ambient = has_flag(TERM_AMBIENT) && ambient ? k.ambient : vec3(0.0);
    vec3 diffuse = vec3(0.0);
    vec3 specular = vec3(0.0);
    if (n_dot_l > 0.0) { // B_j
        if (has_flag(TERM_DIFFUSE)) {
            diffuse = k.diffuse * n_dot_l;
        }
        if (has_flag(TERM_SPECULAR)) {
            specular = k.specular * specular_factor(n, l, v, n_dot_l, shininess);
        }
    }
    float f = attenuation(light, kind, d) * spot(light, kind, l);
    return LightParts(f, light_ambient, diffuse, specular);
}

// The products of light j's row with the vertex colour in: k_d·I_d,j = c·I_d,j and
// k_a·I_a,j = c·I_a,j where the colour replaces them (the row holds I_d,j and I_a,j).
LightProduct with_vertex_color(LightProduct k, uint vertex_color, vec3 c) {
    if (has_flag(FLAG_VERTEX_COLORS) && vertex_color == VERTEX_COLOR_DIFFUSE) {
        k.ambient = c * k.ambient;
        k.diffuse = c * k.diffuse;
    }
    return k;
}

// Each term's sum over the lights, for the term passes: k_e; k_a·I_La + Σ f·k_a·I_a,j;
// Σ f·diffuse_j; Σ f·specular_j.
struct Terms {
    vec3 emissive;
    vec3 ambient;
    vec3 diffuse;
    vec3 specular;
};

// Adds light j to the colour (f·[ambient + (diffuse + specular)]) and to each term's sum.
void add_light(inout vec3 color, inout Terms terms, LightParts j) {
    color += j.f * (j.ambient + (j.diffuse + j.specular));
    terms.ambient += j.f * j.ambient;
    terms.diffuse += j.f * j.diffuse;
    terms.specular += j.f * j.specular;
}

// The unclamped intensity I of material `material` at point p with unit normal n and unit view
// vector v, with the vertex colour c used as `vertex_color` says, and each term's part of it
// in `terms` (unused outside the term passes, where the compiler drops it).
vec3 shade_terms(uint material, uint vertex_color, vec3 c, vec3 p, vec3 n, vec3 v, out Terms terms) {
    Material m = row.material;
    vec3 color = m.scene_color; // k_e + k_a·I_La
    terms = Terms(m.emissive, m.scene_ambient, vec3(0.0), vec3(0.0));
    if (has_flag(FLAG_VERTEX_COLORS)) {
        if (vertex_color == VERTEX_COLOR_DIFFUSE) {
            // k_a = c: the row's scene_ambient is 1·I_La.
            terms.ambient = c * m.scene_ambient;
            color = m.emissive + terms.ambient;
        } else if (vertex_color == VERTEX_COLOR_EMISSIVE) {
            // k_e = c.
            terms.emissive = has_flag(TERM_EMISSIVE) ? c : vec3(0.0);
            color = terms.emissive + m.scene_ambient;
        }
    }
    // The first SPECIALISED_LIGHTS (src/shading/defines.rs) unrolled, each reading its light and
    // product from a uniform block at a constant offset with its kind known; any further ones
    // from the storage buffers in a plain loop. Either way summed in order, j = 0, 1, 2, ...
    [[unroll]] for (uint j = 0u; j < uint(SPECIALISED_LIGHTS); ++j) {
        if (j < LIGHT_COUNT) {
            uint kind = (LIGHT_KINDS >> (2u * j)) & 3u;
            bool ambient = ((LIGHT_AMBIENT >> j) & 1u) != 0u;
            LightProduct k = with_vertex_color(row.products[j], vertex_color, c);
            add_light(color, terms, light_parts(frame.lights[j], kind, ambient, k, m.shininess, p, n, v));
        }
    }
    uint products = material * LIGHT_COUNT;
    for (uint j = uint(SPECIALISED_LIGHTS); j < LIGHT_COUNT; ++j) {
        LightProduct k = with_vertex_color(light_products[products + j], vertex_color, c);
        LightParts parts = light_parts(lights[j], lights[j].kind, true, k, m.shininess, p, n, v);
        add_light(color, terms, parts);
    }
    return color;
}

// The unclamped intensity I (see shade_terms).
vec3 shade(uint material, uint vertex_color, vec3 c, vec3 p, vec3 n, vec3 v) {
    Terms unused;
    return shade_terms(material, vertex_color, c, p, n, v, unused);
}

// The final clamp to [0, 1], skipped for unclamped float output.
vec3 saturate(vec3 color) {
    return has_flag(FLAG_CLAMP) ? clamp(color, 0.0, 1.0) : color;
}
