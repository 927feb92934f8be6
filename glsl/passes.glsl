// The render passes' fragment outputs, compiled in by variant (build.rs): PASS_GEOMETRY adds
// the position, normal and ID attachments, PASS_TERMS the four term attachments. Locations are
// attachment slots: src/attachments.rs (PassAttachment) is the twin. Every output written is
// exactly what the frame reads back: unclamped, linear.

#ifdef PASS_GEOMETRY
layout(location = 1) out vec4 out_position;  // xyz: world position
layout(location = 2) out vec4 out_normal;    // xyz: shading normal as lit (after the two-sided flip)
layout(location = 3) out uvec4 out_ids;      // object_id, material_id (1-based), 1 per covered sample

void write_geometry(vec3 p_world, vec3 n) {
    out_position = vec4(p_world, 0.0);
    out_normal = vec4(n, 0.0);
    out_ids = uvec4(object.object_id, object.material_id, 1u, 0u);
}
#endif

#ifdef PASS_TERMS
layout(location = 4) out vec4 out_emissive;
layout(location = 5) out vec4 out_ambient;
layout(location = 6) out vec4 out_diffuse;
layout(location = 7) out vec4 out_specular;

void write_terms(vec3 emissive, vec3 ambient, vec3 diffuse, vec3 specular) {
    out_emissive = vec4(emissive, 0.0);
    out_ambient = vec4(ambient, 0.0);
    out_diffuse = vec4(diffuse, 0.0);
    out_specular = vec4(specular, 0.0);
}
#endif
