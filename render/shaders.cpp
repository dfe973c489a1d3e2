#include "render/shaders.h"

namespace crowd::render {

// The mesh shaders are compiled once per MODE (see MeshMode): a software rasterizer runs
// every branch of a shader under masks, so one shader with a mode uniform paid for the
// painting's sines, a texture fetch and the far body's outline on every fragment, and its
// discard turned off the early depth test for all of them.
const char* const kMeshVs = R"(
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;
layout(location = 3) in mat4 iModel;
layout(location = 7) in vec4 iColor;
layout(location = 8) in vec4 iColor2;
layout(location = 9) in uint iId;
uniform mat4 uViewProj;
uniform uint uSkipId;
uniform vec3 uEye;          // [m] (MODE 4: the far agent's quad, aPos.x -1..1 across, aPos.z 0..1 up)
out vec3 vNormal;
out vec2 vUv;
out vec4 vColor;
out vec4 vColor2;
flat out uint vId;
void main() {
    vNormal = normalize(mat3(iModel) * aNormal);
    vUv = aUv;
    vec4 world = iModel * vec4(aPos, 1.0);
#if MODE == 4
    {
        // Turned about the vertical to face the eye, and leaning back so that it spans what
        // the body covers seen from above: from the front of the feet to the back of the
        // head. vNormal carries the horizontal direction to the eye; vUv the body
        // coordinates (across in units of 0.25 m, height in m) the fragment shader cuts
        // the outline from.
        vec3 base = iModel[3].xyz;
        float s = length(iModel[0].xyz); // body radius / 0.25
        vec2 d = uEye.xy - base.xy;
        vec3 back = length(d) > 1e-4 ? vec3(normalize(d), 0.0) : vec3(0.0, -1.0, 0.0);
        vec3 right = vec3(-back.y, back.x, 0.0);
        float z = aPos.z * 1.74;
        world = vec4(base + right * (aPos.x * 0.25 * s) + back * (mix(0.15, -0.12, aPos.z) * s)
                     + vec3(0.0, 0.0, z), 1.0);
        vNormal = back;
        vUv = vec2(aPos.x, z);
    }
#endif
    vColor = iColor;
    vColor2 = iColor2;
    vId = iId;
    // The eye of a first-person view is not drawn: every vertex goes outside the clip box.
    gl_Position = (iId == uSkipId && uSkipId != 0u) ? vec4(2.0, 2.0, 2.0, 1.0)
                                                     : uViewProj * world;
}
)";

const char* const kMeshFs = R"(
in vec3 vNormal;
in vec2 vUv;
in vec4 vColor;
in vec4 vColor2;
flat in uint vId;
uniform sampler2D uTexture;
layout(location = 0) out vec4 oColor;
layout(location = 1) out uint oId;
void main() {
    vec4 base = vColor;
#if MODE == 1
        // A procedural canvas: swirling bands of two colours and a bright spot.
        float w = sin(vUv.x * 17.0 + sin(vUv.y * 11.0) * 2.5) * sin(vUv.y * 9.0 + vUv.x * 4.0);
        base = mix(vColor, vColor2, smoothstep(-0.3, 0.6, w));
        float spot = length(vUv - vec2(0.72, 0.72));
        base.rgb = mix(vec3(1.0, 0.95, 0.6), base.rgb, smoothstep(0.06, 0.12, spot));
#elif MODE == 2
        base = vColor * texture(uTexture, vUv);
#elif MODE == 3
        if (vUv.x > 1.5) base = vec4(0.25, 0.12, 0.1, 1.0);        // nose
        else if (vUv.x > 0.5) base = vec4(0.93, 0.78, 0.64, 1.0);  // head
#endif
    vec3 n = normalize(gl_FrontFacing ? vNormal : -vNormal);
#if MODE == 4
    {
        // The outline of agentMesh() at this height (radius r [m]), shaded as the round
        // body it stands for: the normal turns from the eye toward the sides.
        float x = vUv.x * 0.25, z = vUv.y, r;
        bool head = z >= 1.42;
        if (z < 0.80) r = mix(0.14, 0.18, z / 0.80);
        else if (z < 1.30) r = mix(0.20, 0.25, (z - 0.80) / 0.50);
        else if (!head) r = mix(0.25, 0.10, (z - 1.30) / 0.12);
        else if (z < 1.52) r = 0.06;
        else r = sqrt(max(0.0, 0.0144 - (z - 1.62) * (z - 1.62)));
        if (abs(x) > r) discard;
        vec3 back = normalize(vNormal), right = vec3(-back.y, back.x, 0.0);
        float u = x / max(r, 1e-3);
        n = right * u + back * sqrt(max(0.0, 1.0 - u * u));
        if (z >= 1.52) n = normalize(right * x + vec3(0.0, 0.0, z - 1.62) + back * sqrt(max(0.0, 0.0144 - x * x - (z - 1.62) * (z - 1.62))));
        base = head ? vec4(0.93, 0.78, 0.64, 1.0) : vColor;
    }
#endif
    vec3 l = normalize(vec3(0.35, -0.5, 0.8));
    float diffuse = max(dot(n, l), 0.0);
    float hemi = 0.5 + 0.5 * n.z;
    oColor = vec4(base.rgb * (0.35 + 0.2 * hemi + 0.5 * diffuse), 1.0);
    oId = vId;
}
)";

const char* const kFlatVs = R"(
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec4 aColor;
uniform mat4 uViewProj;
out vec4 vColor;
void main() {
    vColor = aColor;
    gl_Position = uViewProj * vec4(aPos, 1.0);
}
)";

const char* const kFlatFs = R"(
in vec4 vColor;
layout(location = 0) out vec4 oColor;
layout(location = 1) out uint oId;
void main() {
    oColor = vColor;
    oId = 0u;
}
)";

// Text: one quad per character, cut from a glyph atlas of stb_easy_font's characters
// (the same pixels as its rectangles, but one primitive per character instead of about five:
// a software rasterizer pays per primitive).
const char* const kTextVs = R"(
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec4 aColor;
layout(location = 2) in vec2 aUv;
uniform mat4 uViewProj;
out vec4 vColor;
out vec2 vUv;
void main() {
    vColor = aColor;
    vUv = aUv;
    gl_Position = uViewProj * vec4(aPos, 1.0);
}
)";

const char* const kTextFs = R"(
in vec4 vColor;
in vec2 vUv;
uniform sampler2D uGlyphs;
layout(location = 0) out vec4 oColor;
layout(location = 1) out uint oId;
void main() {
    float ink = texture(uGlyphs, vUv).r;
    if (ink < 0.5) discard;
    oColor = vColor;
    oId = 0u;
}
)";

} // namespace crowd::render
