// Morph targets (glTF `weights`), inserted into a vertex shader built with MORPH, before
// its inputs: each target's POSITION and NORMAL deltas live in an RGBA32F texture
// (target m's positions in rows [2m * rows, (2m + 1) * rows), its normals in the next
// `rows` rows, u_morph_width vertices a row); up to 32 targets with non-zero weights are
// summed (u_morph_index names them), before skinning, as glTF and three.js do.
uniform sampler2D u_morphs;
uniform int u_morph_count;
uniform int u_morph_index[32];
uniform float u_morph_weights[32];
uniform int u_morph_width;
uniform int u_morph_rows;

vec3 morph_delta(int kind) {
    vec3 d = vec3(0.0);
    int v = gl_VertexID;
    for (int k = 0; k < u_morph_count; ++k) {
        int row = (2 * u_morph_index[k] + kind) * u_morph_rows + v / u_morph_width;
        d += u_morph_weights[k] * texelFetch(u_morphs, ivec2(v % u_morph_width, row), 0).xyz;
    }
    return d;
}
