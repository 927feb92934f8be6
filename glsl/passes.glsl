// The render passes' fragment outputs, compiled in by variant (build.rs): PASS_GEOMETRY adds
// the two geometry attachments (position, normal, IDs), PASS_TERMS the three term attachments. Locations are
// attachment slots: src/frame/attachments.rs (PassAttachment) is the twin. Every output written is
// exactly what the frame reads back: unclamped, linear.

#ifdef PASS_GEOMETRY
// Eight 32-bit words, two to an attachment (src/frame/attachments.rs: PositionId, NormalMaterial).
layout(location = 1) out uvec4 out_position_id;      // world position's bits, the ID word
layout(location = 2) out uvec4 out_normal_material;  // shading normal's bits (as lit, after the two-sided flip), material_id

// The ID word (src/frame/attachments.rs, id_word): bit 31 drawn, bits 29-30 the covered samples less
// one (0 here; the 4-sample pick sets them), bits 0-28 the 1-based object ID.
const uint ID_COVERED = 0x80000000u;

void write_geometry(vec3 p_world, vec3 n) {
    out_position_id = uvec4(floatBitsToUint(p_world), ID_COVERED | object.object_id);
    out_normal_material = uvec4(floatBitsToUint(n), object.material_id);
}
#endif

#ifdef PASS_TERMS
// The four terms' twelve channels, four to an attachment (src/frame/attachments.rs, term_word).
layout(location = 3) out vec4 out_terms0;  // emissive rgb, ambient r
layout(location = 4) out vec4 out_terms1;  // ambient gb, diffuse rg
layout(location = 5) out vec4 out_terms2;  // diffuse b, specular rgb

void write_terms(vec3 emissive, vec3 ambient, vec3 diffuse, vec3 specular) {
    out_terms0 = vec4(emissive, ambient.r);
    out_terms1 = vec4(ambient.gb, diffuse.rg);
    out_terms2 = vec4(diffuse.b, specular);
}
#endif
