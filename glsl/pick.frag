#version 450
// The sample pick (second subpass, 4 samples only): the geometry passes are never averaged.
// Per pixel, the first covered sample in Vulkan's sample order 0, 1, 2, 3 (covered: its
// object ID is not 0) gives the position, normal and IDs; the IDs' third channel becomes the
// number of covered samples (the mask is that over the sample count). A pixel no sample of
// which is covered takes sample 0's cleared zeros.
// Twin: src/reference/tiles.rs (Raster::pick).
layout(input_attachment_index = 0, set = 0, binding = 0) uniform subpassInputMS in_position;
layout(input_attachment_index = 1, set = 0, binding = 1) uniform subpassInputMS in_normal;
layout(input_attachment_index = 2, set = 0, binding = 2) uniform usubpassInputMS in_ids;

layout(location = 0) out vec4 out_position;
layout(location = 1) out vec4 out_normal;
layout(location = 2) out uvec4 out_ids;

const int SAMPLES = 4;

void main() {
    int first = -1;
    uint covered = 0u;
    for (int s = 0; s < SAMPLES; ++s) {
        if (subpassLoad(in_ids, s).x != 0u) {
            covered += 1u;
            if (first < 0) {
                first = s;
            }
        }
    }
    int s = max(first, 0);
    out_position = subpassLoad(in_position, s);
    out_normal = subpassLoad(in_normal, s);
    out_ids = uvec4(subpassLoad(in_ids, s).xy, covered, 0u);
}
