#version 450
// The sample pick (second subpass, 4 samples only): the geometry passes are never averaged.
// Per pixel, the first covered sample in Vulkan's sample order 0, 1, 2, 3 (covered: its ID
// word is not 0; the attachments are cleared to zeros) gives the position, normal and IDs, its
// ID word's bits 29-30 becoming the number of covered samples less one (src/frame/attachments.rs,
// id_word; the mask is that count over the sample count). A pixel no sample of which is
// covered takes sample 0's cleared zeros.
// Twin: src/reference/tiles.rs (Raster::pass_texels).
layout(input_attachment_index = 0, set = 0, binding = 0) uniform usubpassInputMS in_position_id;
layout(input_attachment_index = 1, set = 0, binding = 1) uniform usubpassInputMS in_normal_material;

layout(location = 0) out uvec4 out_position_id;
layout(location = 1) out uvec4 out_normal_material;

const int SAMPLES = 4;

void main() {
    int first = -1;
    uint covered = 0u;
    for (int s = 0; s < SAMPLES; ++s) {
        if (subpassLoad(in_position_id, s).w != 0u) {
            covered += 1u;
            if (first < 0) {
                first = s;
            }
        }
    }
    int s = max(first, 0);
    uvec4 position_id = subpassLoad(in_position_id, s);
    if (covered > 0u) {
        position_id.w |= (covered - 1u) << 29;
    }
    out_position_id = position_id;
    out_normal_material = subpassLoad(in_normal_material, s);
}
