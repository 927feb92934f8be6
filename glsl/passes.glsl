// The render passes' fragment outputs, compiled in by variant (build.rs): PASS_GEOMETRY adds
// the position, normal and ID attachments, PASS_TERMS the three term attachments. Locations are
// attachment slots: src/attachments.rs (PassAttachment) is the twin. Every output written is
// exactly what the frame reads back: unclamped, linear.

#ifdef PASS_GEOMETRY
layout(location = 1) out vec4 out_position;  // xyz: world position
layout(location = 2) out vec4 out_normal;    // xyz: shading normal as lit (after the two-sided flip)
layout(location = 3) out uvec4 out_ids;      // object_id, material_id (1-based), 1 per covered sample, COVERED_MARK

// Where a fragment was drawn (src/attachments.rs, COVERED_MARK): the single-sample IDs are
// cleared with the colour's clear value, whose alpha never has these bits.
const uint COVERED_MARK = 0xFFFFFFFFu;

void write_geometry(vec3 p_world, vec3 n) {
    out_position = vec4(p_world, 0.0);
    out_normal = vec4(n, 0.0);
    out_ids = uvec4(object.object_id, object.material_id, 1u, COVERED_MARK);
}
#endif

#ifdef PASS_TERMS
// The four terms' twelve channels, four to an attachment (src/attachments.rs, term_word).
layout(location = 4) out vec4 out_terms0;  // emissive rgb, ambient r
layout(location = 5) out vec4 out_terms1;  // ambient gb, diffuse rg
layout(location = 6) out vec4 out_terms2;  // diffuse b, specular rgb

void write_terms(vec3 emissive, vec3 ambient, vec3 diffuse, vec3 specular) {
    out_terms0 = vec4(emissive, ambient.r);
    out_terms1 = vec4(ambient.gb, diffuse.rg);
    out_terms2 = vec4(diffuse.b, specular);
}
#endif
