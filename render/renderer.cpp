// The renderer's GL side. Every piece of geometry is an instanced mesh (boxes, picture
// canvases, agents) or an environment primitive; overlays are flat ribbons; text is
// stb_easy_font quads in screen space.
#include "render/renderer.h"
#include "render/gl_program.h"

#include <glad/glad.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop

namespace crowd::render {

namespace {

constexpr float kPi = 3.14159265358979f;

// The mesh shaders are compiled once per MODE (see MeshMode): a software rasterizer runs
// every branch of a shader under masks, so one shader with a mode uniform paid for the
// painting's sines, a texture fetch and the far body's outline on every fragment, and its
// discard turned off the early depth test for all of them.
const char* kMeshVs = R"(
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

const char* kMeshFs = R"(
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

const char* kFlatVs = R"(
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec4 aColor;
uniform mat4 uViewProj;
out vec4 vColor;
void main() {
    vColor = aColor;
    gl_Position = uViewProj * vec4(aPos, 1.0);
}
)";

const char* kFlatFs = R"(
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
const char* kTextVs = R"(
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

const char* kTextFs = R"(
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

/// The glyph atlas: stb_easy_font's printable characters (32..126) in cells of kCellW x
/// kCellH px, kAtlasCols to a row; a character's pixels at its cell's top left, y down,
/// exactly where stb_easy_font_print(0, 0) puts its rectangles.
constexpr int kCellW = 8, kCellH = 10, kAtlasCols = 16, kAtlasRows = 6; // glyphs span x 0..7, y 0..9

struct TextVertex {
    float p[3];
    float c[4];
    float uv[2];
};

struct Vertex {
    float p[3];
    float n[3];
    float uv[2];
};

struct Instance {
    float model[16];
    float color[4];
    float color2[4];
    uint32_t id;
};

struct FlatVertex {
    float p[3];
    float c[4];
};

struct Mesh {
    GLuint vao = 0, vbo = 0, ibo = 0, inst = 0;
    GLsizei indices = 0;
    GLsizei instances = 0;
};

/// Per-vertex attributes 0..2 of a Vertex buffer, bound to the current VAO.
void vertexLayout() {
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), (void*)offsetof(Vertex, p));
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), (void*)offsetof(Vertex, n));
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex), (void*)offsetof(Vertex, uv));
    for (GLuint a = 0; a < 3; ++a) glEnableVertexAttribArray(a);
}

/// Per-instance attributes 3..9 of an Instance buffer, bound to the current VAO.
void instanceLayout() {
    for (GLuint c = 0; c < 4; ++c) {
        glVertexAttribPointer(3 + c, 4, GL_FLOAT, GL_FALSE, sizeof(Instance),
                              (void*)(offsetof(Instance, model) + c * 4 * sizeof(float)));
        glEnableVertexAttribArray(3 + c);
        glVertexAttribDivisor(3 + c, 1);
    }
    glVertexAttribPointer(7, 4, GL_FLOAT, GL_FALSE, sizeof(Instance), (void*)offsetof(Instance, color));
    glVertexAttribPointer(8, 4, GL_FLOAT, GL_FALSE, sizeof(Instance), (void*)offsetof(Instance, color2));
    glVertexAttribIPointer(9, 1, GL_UNSIGNED_INT, sizeof(Instance), (void*)offsetof(Instance, id));
    for (GLuint a = 7; a <= 9; ++a) {
        glEnableVertexAttribArray(a);
        glVertexAttribDivisor(a, 1);
    }
}

Mesh makeMesh(const std::vector<Vertex>& v, const std::vector<uint32_t>& idx) {
    Mesh m;
    glGenVertexArrays(1, &m.vao);
    glBindVertexArray(m.vao);
    glGenBuffers(1, &m.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, m.vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(v.size() * sizeof(Vertex)), v.data(), GL_STATIC_DRAW);
    vertexLayout();
    glGenBuffers(1, &m.ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(idx.size() * sizeof(uint32_t)), idx.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &m.inst);
    glBindBuffer(GL_ARRAY_BUFFER, m.inst);
    instanceLayout();
    glBindVertexArray(0);
    m.indices = GLsizei(idx.size());
    return m;
}

void freeMesh(Mesh& m) {
    if (m.vao) glDeleteVertexArrays(1, &m.vao);
    GLuint b[3] = {m.vbo, m.ibo, m.inst};
    glDeleteBuffers(3, b);
    m = Mesh{};
}

/// Adds a quad (a, b, c, d counter-clockwise seen from outside) with normal n.
void quad(std::vector<Vertex>& v, std::vector<uint32_t>& idx, glm::vec3 a, glm::vec3 b, glm::vec3 c,
          glm::vec3 d, glm::vec3 n, float tag = 0) {
    const uint32_t base = uint32_t(v.size());
    const glm::vec3 p[4] = {a, b, c, d};
    const float uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    for (int k = 0; k < 4; ++k)
        v.push_back({{p[k].x, p[k].y, p[k].z}, {n.x, n.y, n.z}, {tag > 0 ? tag : uv[k][0], tag > 0 ? 0 : uv[k][1]}});
    for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) idx.push_back(base + k);
}

/// An axis-aligned box from lo to hi.
void box(std::vector<Vertex>& v, std::vector<uint32_t>& idx, glm::vec3 lo, glm::vec3 hi, float tag = 0) {
    const float x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
    quad(v, idx, {x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}, {1, 0, 0}, tag);
    quad(v, idx, {x0, y1, z0}, {x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {-1, 0, 0}, tag);
    quad(v, idx, {x1, y1, z0}, {x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, {0, 1, 0}, tag);
    quad(v, idx, {x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}, {0, -1, 0}, tag);
    quad(v, idx, {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}, {0, 0, 1}, tag);
    quad(v, idx, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0}, {x0, y0, z0}, {0, 0, -1}, tag);
}

/// A capped cylinder-like frustum around the z axis from z0 (radius r0) to z1 (radius r1).
void frustum(std::vector<Vertex>& v, std::vector<uint32_t>& idx, float z0, float r0, float z1, float r1,
             float tag, int sides = 12, bool cap = true) {
    const uint32_t base = uint32_t(v.size());
    const float slope = (r0 - r1) / (z1 - z0);
    for (int k = 0; k <= sides; ++k) {
        const float a = 2 * kPi * float(k) / float(sides), c = std::cos(a), s = std::sin(a);
        const glm::vec3 n = glm::normalize(glm::vec3(c, s, slope));
        v.push_back({{r0 * c, r0 * s, z0}, {n.x, n.y, n.z}, {tag, 0}});
        v.push_back({{r1 * c, r1 * s, z1}, {n.x, n.y, n.z}, {tag, 0}});
    }
    for (int k = 0; k < sides; ++k) {
        const uint32_t a = base + 2 * k;
        for (uint32_t q : {a, a + 2, a + 3, a, a + 3, a + 1}) idx.push_back(q);
    }
    if (!cap) return;
    // Top cap.
    const uint32_t centre = uint32_t(v.size());
    v.push_back({{0, 0, z1}, {0, 0, 1}, {tag, 0}});
    for (int k = 0; k < sides; ++k) {
        idx.push_back(centre);
        idx.push_back(base + 2 * k + 1);
        idx.push_back(base + 2 * k + 3);
    }
}

/// A UV sphere of radius r at c.
void sphere(std::vector<Vertex>& v, std::vector<uint32_t>& idx, glm::vec3 c, float r, float tag, int rings = 8,
            int sides = 12) {
    const uint32_t base = uint32_t(v.size());
    for (int i = 0; i <= rings; ++i) {
        const float t = kPi * float(i) / float(rings);
        for (int k = 0; k <= sides; ++k) {
            const float a = 2 * kPi * float(k) / float(sides);
            const glm::vec3 n(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t));
            const glm::vec3 p = c + r * n;
            v.push_back({{p.x, p.y, p.z}, {n.x, n.y, n.z}, {tag, 0}});
        }
    }
    for (int i = 0; i < rings; ++i)
        for (int k = 0; k < sides; ++k) {
            const uint32_t a = base + uint32_t(i * (sides + 1) + k), b = a + sides + 1;
            for (uint32_t q : {a, b, b + 1, a, b + 1, a + 1}) idx.push_back(q);
        }
}

/// The agent: legs, torso and shoulders in the instance colour, a head, and a nose that
/// points along +x (its heading). Sized for a 0.25 m body radius; instances scale it.
/// `sides`: facets around the body (12 for overviews, 6 for small first-person views,
/// where vertex work is what costs).
void agentMesh(std::vector<Vertex>& v, std::vector<uint32_t>& idx, int sides) {
    frustum(v, idx, 0.0f, 0.14f, 0.80f, 0.18f, 0, sides);   // legs
    frustum(v, idx, 0.80f, 0.20f, 1.30f, 0.25f, 0, sides);  // torso
    frustum(v, idx, 1.30f, 0.25f, 1.42f, 0.10f, 0, sides);  // shoulders
    frustum(v, idx, 1.42f, 0.06f, 1.52f, 0.06f, 1, sides);                   // neck
    sphere(v, idx, {0, 0, 1.62f}, 0.12f, 1, sides >= 8 ? 8 : 4, sides);     // head
    box(v, idx, {0.09f, -0.025f, 1.58f}, {0.17f, 0.025f, 1.64f}, 2); // nose
}

/// The distant agent: an impostor, one quad the vertex shader turns to the eye (MODE 4)
/// and the fragment shader cuts to agentMesh()'s outline and shades as round (mode 4); no
/// nose, which would be under a pixel. Two triangles instead of 130 or more; it is drawn
/// only where an agent is a few pixels tall, where the facets of the meshes cannot be told
/// apart and their vertices are most of the cost.
void agentFarMesh(std::vector<Vertex>& v, std::vector<uint32_t>& idx) {
    v = {{{-1, 0, 0}, {0, -1, 0}, {0, 0}}, {{1, 0, 0}, {0, -1, 0}, {0, 0}},
         {{1, 0, 1}, {0, -1, 0}, {0, 0}}, {{-1, 0, 1}, {0, -1, 0}, {0, 0}}};
    idx = {0, 1, 2, 0, 2, 3};
}

void toArray(const glm::mat4& m, float out[16]) { std::memcpy(out, glm::value_ptr(m), 16 * sizeof(float)); }

void setColor(float out[4], const Color& c) {
    out[0] = c.r;
    out[1] = c.g;
    out[2] = c.b;
    out[3] = c.a;
}

glm::mat4 viewProj(const Camera& c, float aspect) {
    const glm::mat4 view = glm::lookAt(glm::vec3(c.eye[0], c.eye[1], c.eye[2]),
                                       glm::vec3(c.target[0], c.target[1], c.target[2]),
                                       glm::vec3(c.up[0], c.up[1], c.up[2]));
    const float fov = std::clamp(c.fovYDeg, 1.0f, 170.0f) * kPi / 180.0f;
    return glm::perspective(fov, aspect, c.nearZ, c.farZ) * view;
}

/// An uploaded SceneLine: its points are [first, first + count) of one shared array.
struct LineRef {
    uint32_t first = 0, count = 0;
    float width = 0.05f, z = 0.02f; ///< [m]
    bool closed = false;
    Color color;
};

/// Ribbon triangles of the polyline `points` (n of them) of `l`, flat on the plane l.z.
void ribbon(const LineRef& l, const sim::Vec2* points, size_t n, std::vector<FlatVertex>& out) {
    if (n < 2) return;
    const size_t segs = l.closed ? n : n - 1;
    const float h = l.width * 0.5f;
    for (size_t k = 0; k < segs; ++k) {
        const sim::Vec2 a = points[k], b = points[(k + 1) % n];
        float dx = b.x - a.x, dy = b.y - a.y;
        const float len = std::sqrt(dx * dx + dy * dy);
        if (len <= 1e-6f) continue;
        dx /= len;
        dy /= len;
        // Extended by half the width at both ends, so consecutive segments overlap at joints.
        const float ax = a.x - dx * h, ay = a.y - dy * h, bx = b.x + dx * h, by = b.y + dy * h;
        const float nx = -dy * h, ny = dx * h;
        const FlatVertex q[4] = {{{ax + nx, ay + ny, l.z}, {l.color.r, l.color.g, l.color.b, l.color.a}},
                                 {{ax - nx, ay - ny, l.z}, {l.color.r, l.color.g, l.color.b, l.color.a}},
                                 {{bx - nx, by - ny, l.z}, {l.color.r, l.color.g, l.color.b, l.color.a}},
                                 {{bx + nx, by + ny, l.z}, {l.color.r, l.color.g, l.color.b, l.color.a}}};
        for (int i : {0, 1, 2, 0, 2, 3}) out.push_back(q[i]);
    }
}

/// Screen-space rectangle (pixels, y down) as two triangles at z = 0.
void screenRect(std::vector<FlatVertex>& out, float x0, float y0, float x1, float y1, const Color& c) {
    const FlatVertex q[4] = {{{x0, y0, 0}, {c.r, c.g, c.b, c.a}}, {{x1, y0, 0}, {c.r, c.g, c.b, c.a}},
                             {{x1, y1, 0}, {c.r, c.g, c.b, c.a}}, {{x0, y1, 0}, {c.r, c.g, c.b, c.a}}};
    for (int i : {0, 1, 2, 0, 2, 3}) out.push_back(q[i]);
}

} // namespace

Camera overviewCamera(const sim::Rect& b, float aspect, float elevationDeg) {
    Camera c;
    const float cx = (b.min.x + b.max.x) * 0.5f, cy = (b.min.y + b.max.y) * 0.5f;
    c.fovYDeg = 40;
    const float elevation = std::clamp(elevationDeg, 10.0f, 89.0f) * kPi / 180.0f;
    c.target[0] = cx;
    c.target[1] = cy;
    c.target[2] = 0;
    // The nearest distance at which every corner of the bounds (on the floor and 2 m up)
    // projects inside the frame, found by bisection.
    auto place = [&](float d) {
        c.eye[0] = cx;
        c.eye[1] = cy - d * std::cos(elevation);
        c.eye[2] = d * std::sin(elevation);
        c.nearZ = std::max(0.05f, d * 0.02f);
        c.farZ = d * 4 + 10;
    };
    auto fits = [&](float d) {
        place(d);
        const glm::mat4 vp = viewProj(c, aspect);
        for (float z : {0.0f, 2.0f})
            for (float x : {b.min.x, b.max.x})
                for (float y : {b.min.y, b.max.y}) {
                    const glm::vec4 q = vp * glm::vec4(x, y, z, 1);
                    if (q.w <= 0 || std::fabs(q.x / q.w) > 0.97f || std::fabs(q.y / q.w) > 0.97f) return false;
                }
        return true;
    };
    float lo = 0.5f, hi = 1.0f;
    while (!fits(hi) && hi < 1e6f) hi *= 2;
    for (int k = 0; k < 40; ++k) {
        const float mid = 0.5f * (lo + hi);
        (fits(mid) ? hi : lo) = mid;
    }
    place(hi);
    return c;
}

Camera eyeCamera(sim::Vec2 p, sim::Vec2 h, float eyeHeight, float hfovDeg, float aspect, float range) {
    Camera c;
    const float len = std::sqrt(h.x * h.x + h.y * h.y);
    if (len > 0) h = {h.x / len, h.y / len};
    else h = {1, 0};
    c.eye[0] = p.x;
    c.eye[1] = p.y;
    c.eye[2] = eyeHeight;
    c.target[0] = p.x + h.x;
    c.target[1] = p.y + h.y;
    c.target[2] = eyeHeight;
    const float hf = std::clamp(hfovDeg, 1.0f, 160.0f) * kPi / 180.0f;
    c.fovYDeg = 2 * std::atan(std::tan(hf * 0.5f) / std::max(aspect, 0.01f)) * 180.0f / kPi;
    c.nearZ = 0.05f;
    c.farZ = std::max(range, 1.0f);
    return c;
}

// ---- Framebuffer ----------------------------------------------------------------------

Framebuffer::~Framebuffer() { release(); }

void Framebuffer::release() {
    if (mFbo) glDeleteFramebuffers(1, &mFbo);
    GLuint tex[2] = {mColor, mIds};
    if (mColor || mIds) glDeleteTextures(2, tex);
    if (mDepth) glDeleteRenderbuffers(1, &mDepth);
    if (mPbo) glDeleteBuffers(1, &mPbo);
    mFbo = mColor = mIds = mDepth = mPbo = 0;
    mPboBytes = 0;
    mWidth = mHeight = 0;
}

bool Framebuffer::create(int w, int h, std::string* error, ColorOrder order) {
    release();
    if (w < 1 || h < 1 || w > 8192 || h > 8192) {
        if (error) *error = "framebuffer size " + std::to_string(w) + "x" + std::to_string(h) + " outside 1..8192";
        return false;
    }
    mWidth = w;
    mHeight = h;
    glGenFramebuffers(1, &mFbo);
    glBindFramebuffer(GL_FRAMEBUFFER, mFbo);
    glGenTextures(1, &mColor);
    glBindTexture(GL_TEXTURE_2D, mColor);
    // Mesa keeps a sized GL_RGBA8 as R8G8B8A8 whatever the data format; the unsized
    // GL_RGBA with BGRA data gives B8G8R8A8.
    if (order == kBgra) glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, w, h, 0, GL_BGRA, GL_UNSIGNED_BYTE, nullptr);
    else glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, mColor, 0);
    glGenTextures(1, &mIds);
    glBindTexture(GL_TEXTURE_2D, mIds);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R32UI, w, h, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, mIds, 0);
    glGenRenderbuffers(1, &mDepth);
    glBindRenderbuffer(GL_RENDERBUFFER, mDepth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, mDepth);
    const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(2, bufs);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindTexture(GL_TEXTURE_2D, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        if (error) *error = "offscreen framebuffer incomplete (status 0x" + std::to_string(status) + ")";
        release();
        return false;
    }
    glGenBuffers(1, &mPbo);
    return true;
}

void Framebuffer::bind() const {
    glBindFramebuffer(GL_FRAMEBUFFER, mFbo);
    const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(2, bufs);
}

uint32_t Framebuffer::readId(int x, int y) const {
    if (x < 0 || y < 0 || x >= mWidth || y >= mHeight) return pick::kNone;
    GLuint id = pick::kNone;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, mFbo);
    glReadBuffer(GL_COLOR_ATTACHMENT1);
    glReadPixels(x, y, 1, 1, GL_RED_INTEGER, GL_UNSIGNED_INT, &id);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    return id;
}

void Framebuffer::readColor(int x, int y, int w, int h, Pixels& out) const {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, mFbo);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    std::vector<uint8_t> raw(size_t(w) * h * 3);
    glReadPixels(x, y, w, h, GL_RGB, GL_UNSIGNED_BYTE, raw.data());
    out.width = w;
    out.height = h;
    out.channels = 3;
    out.data.resize(raw.size());
    const size_t row = size_t(w) * 3;
    for (int r = 0; r < h; ++r) std::memcpy(&out.data[size_t(r) * row], &raw[size_t(h - 1 - r) * row], row);
}

void Framebuffer::reservePbo(size_t bytes) const {
    // Storage is kept between reads: reallocating a buffer of megabytes per batch costs
    // more than the read.
    if (bytes <= mPboBytes) return;
    glBufferData(GL_PIXEL_PACK_BUFFER, GLsizeiptr(bytes), nullptr, GL_STREAM_READ);
    mPboBytes = bytes;
}

void Framebuffer::readColorRaw(std::vector<uint8_t>& out, int rows) const {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, mFbo);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    rows = rows < 0 || rows > mHeight ? mHeight : rows;
    out.resize(size_t(mWidth) * rows * 4);
    // Through a pixel-pack buffer: the copy out of the driver happens once, in one map.
    glBindBuffer(GL_PIXEL_PACK_BUFFER, mPbo);
    reservePbo(out.size());
    glReadPixels(0, 0, mWidth, rows, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    if (const void* p = glMapBuffer(GL_PIXEL_PACK_BUFFER, GL_READ_ONLY)) {
        std::memcpy(out.data(), p, out.size());
        glUnmapBuffer(GL_PIXEL_PACK_BUFFER);
    }
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
}

void Framebuffer::readIds(std::vector<uint32_t>& out, int rows) const {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, mFbo);
    glReadBuffer(GL_COLOR_ATTACHMENT1);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    rows = rows < 0 || rows > mHeight ? mHeight : rows;
    out.resize(size_t(mWidth) * rows);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, mPbo);
    reservePbo(out.size() * 4);
    glReadPixels(0, 0, mWidth, rows, GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
    if (const void* p = glMapBuffer(GL_PIXEL_PACK_BUFFER, GL_READ_ONLY)) {
        std::memcpy(out.data(), p, out.size() * 4);
        glUnmapBuffer(GL_PIXEL_PACK_BUFFER);
    }
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
}

// ---- Renderer -------------------------------------------------------------------------

struct Renderer::Impl {
    // One mesh program per mode: plain, painting, textured, agent body, far agent quad.
    enum MeshMode { kPlain, kPainting, kTextured, kBody, kFarBody, kMeshModes };
    struct MeshProgram {
        GLuint id = 0;
        GLint viewProj = -1, skip = -1, texture = -1, eye = -1;
    };
    MeshProgram mesh[kMeshModes];
    GLuint flatProgram = 0;
    bool ready = false; // every program linked and the meshes built
    GLint flatViewProj = -1;
    Mesh cube, agent, agentLow, agentFar, canvas;
    GLuint visibleInst = 0; // the agents inside the view and near enough for a full mesh
    GLuint flatVao = 0, flatVbo = 0;
    GLuint textProgram = 0, textVao = 0, textVbo = 0, glyphAtlas = 0;
    GLint textViewProj = -1;
    float glyphAdvance[95] = {}; // [px at scale 1], per character from ' '
    std::vector<TextVertex> textVerts; // per draw
    GLuint whiteTexture = 0;
    // Environment mesh, uploaded once per EnvMesh.
    struct EnvPart {
        Mesh mesh;
        int material = -1;
    };
    const sim::EnvMesh* envSource = nullptr;
    std::shared_ptr<const sim::EnvMesh> envKeep;
    std::vector<EnvPart> envParts;
    std::vector<GLuint> envTextures;
    // The uploaded scene.
    std::vector<EnvPlacement> envPlacements;
    std::vector<sim::Vec2> linePoints; // of every uploaded line, back to back
    std::vector<LineRef> lines;
    std::vector<sim::Vec2> keptPoints;   // per line and draw: the points far enough apart
    std::vector<FlatVertex> lineVerts;   // per draw
    std::vector<SceneText> texts;
    std::vector<Instance> scratch;
    std::vector<Instance> agentInst;           // what uploadAgents() put in agent.inst
    std::vector<Instance> nearInst, farInst;   // per draw: agents in view, by detail

    void freeEnv() {
        for (EnvPart& p : envParts) freeMesh(p.mesh);
        envParts.clear();
        if (!envTextures.empty()) glDeleteTextures(GLsizei(envTextures.size()), envTextures.data());
        envTextures.clear();
        envSource = nullptr;
        envKeep.reset();
    }

    void uploadEnv(const std::shared_ptr<const sim::EnvMesh>& env) {
        if (env.get() == envSource) return;
        freeEnv();
        if (!env) return;
        envSource = env.get();
        envKeep = env;
        for (const sim::EnvTexture& t : env->textures) {
            GLuint tex = 0;
            glGenTextures(1, &tex);
            glBindTexture(GL_TEXTURE_2D, tex);
            if (t.width > 0 && t.height > 0 && t.rgba.size() >= size_t(t.width) * t.height * 4)
                glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, t.width, t.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, t.rgba.data());
            glGenerateMipmap(GL_TEXTURE_2D);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
            envTextures.push_back(tex);
        }
        for (const sim::EnvPrimitive& p : env->primitives) {
            const size_t nv = p.positions.size() / 3;
            std::vector<Vertex> v(nv);
            for (size_t k = 0; k < nv; ++k) {
                for (int c = 0; c < 3; ++c) {
                    v[k].p[c] = p.positions[3 * k + c];
                    v[k].n[c] = p.normals.size() == p.positions.size() ? p.normals[3 * k + c] : (c == 2 ? 1.0f : 0.0f);
                }
                v[k].uv[0] = p.uvs.size() >= 2 * nv ? p.uvs[2 * k] : 0;
                v[k].uv[1] = p.uvs.size() >= 2 * nv ? p.uvs[2 * k + 1] : 0;
            }
            std::vector<uint32_t> idx;
            for (uint32_t i : p.indices)
                if (i < nv) idx.push_back(i);
            idx.resize(idx.size() / 3 * 3);
            envParts.push_back({makeMesh(v, idx), p.material});
        }
        glBindTexture(GL_TEXTURE_2D, 0);
    }

    /// lineVerts for the uploaded lines seen through `vp` in a w x h viewport [px]. Points
    /// closer on screen than a few pixels to the previous one kept are dropped: a dialog
    /// ring around each of a thousand agents seen from afar is a few pixels across, and
    /// 18 segments there cost vertex work but draw the same octagon as 8.
    void buildRibbons(const glm::mat4& vp, int w, int h) {
        constexpr float kMinPx = 3; // shortest segment kept [px]
        lineVerts.clear();
        for (const LineRef& l : lines) {
            const sim::Vec2* p = linePoints.data() + l.first;
            const size_t n = l.count;
            keptPoints.clear();
            glm::vec2 last(0);
            bool lastOnScreen = false;
            for (size_t k = 0; k < n; ++k) {
                const glm::vec4 c = vp * glm::vec4(p[k].x, p[k].y, l.z, 1);
                const bool onScreen = c.w > 1e-4f; // in front of the eye: measurable
                const glm::vec2 q = onScreen ? glm::vec2(c.x / c.w * 0.5f * float(w), c.y / c.w * 0.5f * float(h))
                                             : glm::vec2(0);
                const bool end = !l.closed && k + 1 == n;
                if (k == 0 || end || !onScreen || !lastOnScreen || glm::dot(q - last, q - last) >= kMinPx * kMinPx) {
                    keptPoints.push_back(p[k]);
                    last = q;
                    lastOnScreen = onScreen;
                }
            }
            // A ring only pixels across keeps a hexagon's corners.
            if (l.closed && keptPoints.size() < 6 && n > 6) {
                keptPoints.clear();
                for (size_t k = 0; k < 6; ++k) keptPoints.push_back(p[k * n / 6]);
            }
            ribbon(l, keptPoints.data(), keptPoints.size(), lineVerts);
        }
    }

    /// Splits the uploaded agents into those inside the view volume of `vp` (bounding
    /// spheres against its six planes) drawn with the full mesh (nearInst) and those
    /// shorter on screen than `farPixels` drawn with the far mesh (farInst). `h`: viewport
    /// height [px]; farPixels <= 0: no far mesh.
    void sortAgents(const glm::mat4& vp, const Camera& camera, int h, float farPixels) {
        nearInst.clear();
        farInst.clear();
        // Planes of the clip volume (Gribb & Hartmann): row 3 +- row k of vp, each
        // normalised so distances are in metres.
        glm::vec4 planes[6];
        const glm::mat4 t = glm::transpose(vp);
        for (int k = 0; k < 3; ++k) {
            planes[2 * k] = t[3] + t[k];
            planes[2 * k + 1] = t[3] - t[k];
        }
        for (glm::vec4& p : planes) p /= glm::length(glm::vec3(p));
        // Pixels per metre at distance 1 along the view axis.
        const float fov = std::clamp(camera.fovYDeg, 1.0f, 170.0f) * kPi / 180.0f;
        const float focal = float(h) * 0.5f / std::tan(fov * 0.5f);
        const glm::vec3 eye(camera.eye[0], camera.eye[1], camera.eye[2]);
        const glm::vec3 forward = glm::normalize(glm::vec3(camera.target[0], camera.target[1], camera.target[2]) - eye);
        constexpr float kHeight = 1.7f; // agent mesh height [m]
        for (const Instance& in : agentInst) {
            // Model columns: x and y scaled by radius / 0.25, the translation in column 3.
            const float s = std::sqrt(in.model[0] * in.model[0] + in.model[1] * in.model[1]);
            const glm::vec3 c(in.model[12], in.model[13], in.model[14] + kHeight * 0.5f);
            const float radius = std::sqrt(0.25f * s * 0.25f * s + 0.25f * kHeight * kHeight);
            bool inside = true;
            for (const glm::vec4& p : planes)
                if (glm::dot(glm::vec3(p), c) + p.w < -radius) {
                    inside = false;
                    break;
                }
            if (!inside) continue;
            const float depth = glm::dot(c - eye, forward);
            const bool far = farPixels > 0 && depth > 0 && kHeight * focal < farPixels * depth;
            (far ? farInst : nearInst).push_back(in);
        }
    }

    void setInstances(Mesh& m, const std::vector<Instance>& inst) {
        glBindBuffer(GL_ARRAY_BUFFER, m.inst);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(inst.size() * sizeof(Instance)), inst.data(), GL_DYNAMIC_DRAW);
        m.instances = GLsizei(inst.size());
    }
};

Renderer::Renderer() : mImpl(std::make_unique<Impl>()) {}

Renderer::~Renderer() {
    Impl& r = *mImpl;
    if (!r.ready) return;
    freeMesh(r.cube);
    freeMesh(r.agent);
    freeMesh(r.agentLow);
    freeMesh(r.agentFar);
    glDeleteBuffers(1, &r.visibleInst);
    freeMesh(r.canvas);
    r.freeEnv();
    glDeleteVertexArrays(1, &r.flatVao);
    glDeleteBuffers(1, &r.flatVbo);
    glDeleteTextures(1, &r.whiteTexture);
    glDeleteVertexArrays(1, &r.textVao);
    glDeleteBuffers(1, &r.textVbo);
    glDeleteTextures(1, &r.glyphAtlas);
    for (const Impl::MeshProgram& m : r.mesh) glDeleteProgram(m.id);
    glDeleteProgram(r.flatProgram);
    glDeleteProgram(r.textProgram);
}

bool Renderer::init(std::string* error) {
    Impl& r = *mImpl;
    if (r.ready) return true;
    if (!glCreateShader) {
        if (error) *error = "no OpenGL context is current (or the GL loader did not run)";
        return false;
    }
    auto unlink = [&r] {
        for (Impl::MeshProgram& m : r.mesh) glDeleteProgram(m.id), m = {};
        glDeleteProgram(r.flatProgram);
        glDeleteProgram(r.textProgram);
        r.flatProgram = r.textProgram = 0;
    };
    for (int mode = 0; mode < Impl::kMeshModes; ++mode) {
        Impl::MeshProgram& m = r.mesh[mode];
        const std::string define = "#define MODE " + std::to_string(mode) + "\n";
        m.id = linkProgram(kMeshVs, kMeshFs, error, define.c_str());
        if (!m.id) {
            unlink();
            return false;
        }
        m.viewProj = glGetUniformLocation(m.id, "uViewProj");
        m.skip = glGetUniformLocation(m.id, "uSkipId");
        m.texture = glGetUniformLocation(m.id, "uTexture");
        m.eye = glGetUniformLocation(m.id, "uEye");
    }
    r.flatProgram = linkProgram(kFlatVs, kFlatFs, error);
    r.textProgram = r.flatProgram ? linkProgram(kTextVs, kTextFs, error) : 0;
    if (!r.textProgram) {
        unlink();
        return false;
    }
    r.flatViewProj = glGetUniformLocation(r.flatProgram, "uViewProj");
    r.textViewProj = glGetUniformLocation(r.textProgram, "uViewProj");
    glUseProgram(r.textProgram);
    glUniform1i(glGetUniformLocation(r.textProgram, "uGlyphs"), 0);
    glUseProgram(0);

    std::vector<Vertex> v;
    std::vector<uint32_t> idx;
    box(v, idx, {-0.5f, -0.5f, 0}, {0.5f, 0.5f, 1});
    r.cube = makeMesh(v, idx);
    v.clear();
    idx.clear();
    agentMesh(v, idx, 12);
    r.agent = makeMesh(v, idx);
    v.clear();
    idx.clear();
    agentMesh(v, idx, 6);
    r.agentLow = makeMesh(v, idx);
    v.clear();
    idx.clear();
    agentFarMesh(v, idx);
    r.agentFar = makeMesh(v, idx);
    v.clear();
    idx.clear();
    glGenBuffers(1, &r.visibleInst);
    // The canvas: the plane x = 0 facing +x, y and z in [-0.5, 0.5], u along -y (left to
    // right as seen from the front), v up.
    v = {{{0, 0.5f, -0.5f}, {1, 0, 0}, {0, 0}}, {{0, -0.5f, -0.5f}, {1, 0, 0}, {1, 0}},
         {{0, -0.5f, 0.5f}, {1, 0, 0}, {1, 1}}, {{0, 0.5f, 0.5f}, {1, 0, 0}, {0, 1}}};
    idx = {0, 1, 2, 0, 2, 3};
    r.canvas = makeMesh(v, idx);

    glGenVertexArrays(1, &r.flatVao);
    glBindVertexArray(r.flatVao);
    glGenBuffers(1, &r.flatVbo);
    glBindBuffer(GL_ARRAY_BUFFER, r.flatVbo);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(FlatVertex), (void*)offsetof(FlatVertex, p));
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(FlatVertex), (void*)offsetof(FlatVertex, c));
    glEnableVertexAttribArray(0);
    glEnableVertexAttribArray(1);
    glGenVertexArrays(1, &r.textVao);
    glBindVertexArray(r.textVao);
    glGenBuffers(1, &r.textVbo);
    glBindBuffer(GL_ARRAY_BUFFER, r.textVbo);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(TextVertex), (void*)offsetof(TextVertex, p));
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(TextVertex), (void*)offsetof(TextVertex, c));
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(TextVertex), (void*)offsetof(TextVertex, uv));
    for (GLuint a = 0; a < 3; ++a) glEnableVertexAttribArray(a);
    glBindVertexArray(0);

    // The glyph atlas, from stb_easy_font's own rectangles (integer corners, so a cell's
    // pixels are exactly what its rectangles cover; drawn at scale s with nearest sampling,
    // a screen pixel gets ink exactly when its centre is inside a rectangle scaled by s).
    {
        std::vector<uint8_t> atlas(size_t(kAtlasCols * kCellW) * kAtlasRows * kCellH, 0);
        std::vector<char> quads(1 << 14);
        for (int c = 32; c < 127; ++c) {
            char one[2] = {char(c), 0};
            r.glyphAdvance[c - 32] = float(stb_easy_font_width(one));
            const int n = stb_easy_font_print(0, 0, one, nullptr, quads.data(), int(quads.size()));
            const float* q = reinterpret_cast<const float*>(quads.data());
            const int cx = ((c - 32) % kAtlasCols) * kCellW, cy = ((c - 32) / kAtlasCols) * kCellH;
            for (int k = 0; k < n; ++k) {
                // Corners 0 and 2 of the quad (x, y, z, colour per vertex).
                const int x0 = int(std::lround(q[k * 16 + 0])), y0 = int(std::lround(q[k * 16 + 1]));
                const int x1 = int(std::lround(q[k * 16 + 8])), y1 = int(std::lround(q[k * 16 + 9]));
                for (int y = std::max(0, std::min(y0, y1)); y < std::min(kCellH, std::max(y0, y1)); ++y)
                    for (int x = std::max(0, std::min(x0, x1)); x < std::min(kCellW, std::max(x0, x1)); ++x)
                        atlas[size_t(cy + y) * (kAtlasCols * kCellW) + size_t(cx + x)] = 255;
            }
        }
        glGenTextures(1, &r.glyphAtlas);
        glBindTexture(GL_TEXTURE_2D, r.glyphAtlas);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, kAtlasCols * kCellW, kAtlasRows * kCellH, 0, GL_RED, GL_UNSIGNED_BYTE,
                     atlas.data());
        glPixelStorei(GL_UNPACK_ALIGNMENT, 4); // GL's default, for whoever uploads next
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    }

    const uint8_t white[4] = {255, 255, 255, 255};
    glGenTextures(1, &r.whiteTexture);
    glBindTexture(GL_TEXTURE_2D, r.whiteTexture);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, white);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glBindTexture(GL_TEXTURE_2D, 0);
    r.ready = true;
    return true;
}

void Renderer::upload(const RenderScene& scene) {
    Impl& r = *mImpl;
    std::vector<Instance>& inst = r.scratch;

    // Boxes and picture frames share the cube mesh.
    inst.clear();
    for (const SceneBox& b : scene.boxes) {
        Instance i{};
        glm::mat4 m = glm::translate(glm::mat4(1), glm::vec3(b.center.x, b.center.y, b.bottom));
        m = glm::rotate(m, b.rotation, glm::vec3(0, 0, 1));
        m = glm::scale(m, glm::vec3(b.size.x, b.size.y, b.height));
        toArray(m, i.model);
        setColor(i.color, b.color);
        setColor(i.color2, b.color);
        i.id = b.id;
        inst.push_back(i);
    }
    std::vector<glm::mat4> pictureFrames;
    for (const ScenePicture& p : scene.pictures) {
        glm::mat4 m = glm::translate(glm::mat4(1), glm::vec3(p.position.x, p.position.y, p.elevation));
        m = glm::rotate(m, p.facing, glm::vec3(0, 0, 1));
        // Tilt backwards: the front (+x) turns toward +z.
        m = glm::rotate(m, -p.tilt, glm::vec3(0, 1, 0));
        pictureFrames.push_back(m);
        Instance i{};
        const glm::mat4 frame = glm::scale(glm::translate(m, glm::vec3(-0.025f, 0, -p.height * 0.5f - 0.06f)),
                                           glm::vec3(0.05f, p.width + 0.12f, p.height + 0.12f));
        toArray(frame, i.model);
        setColor(i.color, {0.45f, 0.32f, 0.12f, 1});
        setColor(i.color2, {0.45f, 0.32f, 0.12f, 1});
        i.id = p.id;
        inst.push_back(i);
    }
    r.setInstances(r.cube, inst);

    inst.clear();
    for (size_t k = 0; k < scene.pictures.size(); ++k) {
        const ScenePicture& p = scene.pictures[k];
        Instance i{};
        const glm::mat4 m = glm::scale(glm::translate(pictureFrames[k], glm::vec3(0.002f, 0, 0)),
                                       glm::vec3(1, p.width, p.height));
        toArray(m, i.model);
        setColor(i.color, p.canvas);
        setColor(i.color2, p.accent);
        i.id = p.id;
        inst.push_back(i);
    }
    r.setInstances(r.canvas, inst);

    uploadAgents(scene.agents);

    r.uploadEnv(scene.env);

    r.envPlacements = scene.envPlacements;
    // Lines are turned into ribbons per draw, with their points thinned out by screen size.
    r.linePoints.clear();
    r.lines.clear();
    for (const SceneLine& l : scene.lines) {
        if (l.points.size() < 2) continue;
        r.lines.push_back({uint32_t(r.linePoints.size()), uint32_t(l.points.size()), l.width, l.z, l.closed, l.color});
        r.linePoints.insert(r.linePoints.end(), l.points.begin(), l.points.end());
    }
    r.texts = scene.texts;
}

void Renderer::uploadAgents(const std::vector<SceneAgent>& agents) {
    Impl& r = *mImpl;
    std::vector<Instance>& inst = r.scratch;
    inst.clear();
    for (const SceneAgent& a : agents) {
        Instance i{};
        glm::mat4 m = glm::translate(glm::mat4(1), glm::vec3(a.position.x, a.position.y, 0));
        m = glm::rotate(m, std::atan2(a.heading.y, a.heading.x), glm::vec3(0, 0, 1));
        const float s = a.radius / 0.25f;
        m = glm::scale(m, glm::vec3(s, s, 1));
        toArray(m, i.model);
        setColor(i.color, a.color);
        setColor(i.color2, a.color);
        i.id = pick::kAgent + uint32_t(a.index);
        inst.push_back(i);
    }
    r.setInstances(r.agent, inst);
    r.agentInst = inst;
    // The low-detail mesh draws the same instances.
    glBindVertexArray(r.agentLow.vao);
    glBindBuffer(GL_ARRAY_BUFFER, r.agent.inst);
    instanceLayout();
    glBindVertexArray(0);
    r.agentLow.instances = r.agent.instances;
}

void Renderer::clearAll(const Color& sky, int w, int h) {
    glDisable(GL_SCISSOR_TEST);
    glViewport(0, 0, w, h);
    const float c[4] = {sky.r, sky.g, sky.b, 1};
    const GLuint none[4] = {0, 0, 0, 0};
    glDepthMask(GL_TRUE);
    glClearBufferfv(GL_COLOR, 0, c);
    glClearBufferuiv(GL_COLOR, 1, none);
    glClear(GL_DEPTH_BUFFER_BIT);
}

void Renderer::drawUploaded(const Camera& camera, int x, int y, int w, int h, const DrawOptions& o) {
    Impl& r = *mImpl;
    if (!r.ready || w <= 0 || h <= 0) return;
    glViewport(x, y, w, h);
    glEnable(GL_SCISSOR_TEST);
    glScissor(x, y, w, h);
    if (o.clear) {
        const float sky[4] = {o.sky.r, o.sky.g, o.sky.b, 1};
        const GLuint none[4] = {0, 0, 0, 0};
        glClearBufferfv(GL_COLOR, 0, sky);
        glClearBufferuiv(GL_COLOR, 1, none);
        glClear(GL_DEPTH_BUFFER_BIT);
    }
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    glDisable(GL_CULL_FACE);
    const glm::mat4 vp = viewProj(camera, float(w) / float(h));

    // Binds the program of `mode` with this view's uniforms.
    auto use = [&](int mode) {
        const Impl::MeshProgram& m = r.mesh[mode];
        glUseProgram(m.id);
        glUniformMatrix4fv(m.viewProj, 1, GL_FALSE, glm::value_ptr(vp));
        glUniform1ui(m.skip, o.skipAgent >= 0 ? pick::kAgent + uint32_t(o.skipAgent) : 0u);
        if (m.texture >= 0) glUniform1i(m.texture, 0);
        if (m.eye >= 0) glUniform3fv(m.eye, 1, camera.eye);
    };
    glActiveTexture(GL_TEXTURE0);
    auto drawMesh = [&](const Mesh& m, int mode) {
        if (m.instances == 0) return;
        use(mode);
        glBindVertexArray(m.vao);
        glDrawElementsInstanced(GL_TRIANGLES, m.indices, GL_UNSIGNED_INT, nullptr, m.instances);
    };
    drawMesh(r.cube, Impl::kPlain);
    drawMesh(r.canvas, Impl::kPainting);
    const Mesh& agentMesh = o.lowDetail ? r.agentLow : r.agent;
    // Agents are closed meshes seen from outside: their back faces are always hidden, and
    // not rasterizing them halves the work of the most numerous triangles in the scene.
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    if (o.agentCount < 0) {
        r.sortAgents(vp, camera, h, o.farLodPixels);
        // The agents in view, near ones from their own buffer (the uploaded one stays
        // whole for range draws), far ones as the coarse body.
        if (!r.nearInst.empty()) {
            glBindVertexArray(agentMesh.vao);
            glBindBuffer(GL_ARRAY_BUFFER, r.visibleInst);
            glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(r.nearInst.size() * sizeof(Instance)), r.nearInst.data(),
                         GL_STREAM_DRAW);
            instanceLayout();
            use(Impl::kBody);
            glDrawElementsInstanced(GL_TRIANGLES, agentMesh.indices, GL_UNSIGNED_INT, nullptr,
                                    GLsizei(r.nearInst.size()));
            glBindBuffer(GL_ARRAY_BUFFER, r.agent.inst);
            instanceLayout(); // back to the whole buffer
        }
        r.setInstances(r.agentFar, r.farInst);
        drawMesh(r.agentFar, Impl::kFarBody);
    } else if (o.agentCount > 0 && o.agentFirst >= 0 && o.agentFirst + o.agentCount <= r.agent.instances) {
        // GL 3.3 has no base instance: point the instance attributes at the range instead.
        glBindVertexArray(agentMesh.vao);
        glBindBuffer(GL_ARRAY_BUFFER, r.agent.inst);
        const size_t base = size_t(o.agentFirst) * sizeof(Instance);
        for (GLuint c = 0; c < 4; ++c)
            glVertexAttribPointer(3 + c, 4, GL_FLOAT, GL_FALSE, sizeof(Instance),
                                  (void*)(base + offsetof(Instance, model) + c * 4 * sizeof(float)));
        glVertexAttribPointer(7, 4, GL_FLOAT, GL_FALSE, sizeof(Instance), (void*)(base + offsetof(Instance, color)));
        glVertexAttribPointer(8, 4, GL_FLOAT, GL_FALSE, sizeof(Instance), (void*)(base + offsetof(Instance, color2)));
        glVertexAttribIPointer(9, 1, GL_UNSIGNED_INT, sizeof(Instance), (void*)(base + offsetof(Instance, id)));
        use(Impl::kBody);
        glDrawElementsInstanced(GL_TRIANGLES, agentMesh.indices, GL_UNSIGNED_INT, nullptr, o.agentCount);
        instanceLayout(); // back to the whole buffer
    }
    glDisable(GL_CULL_FACE);
    if (r.envSource) {
        // Environment primitives are drawn one instance each, with the instance attributes
        // as constants: identity transform, material colour, the primitive's pick ID.
        const sim::EnvMesh& env = *r.envSource;
        use(Impl::kTextured);
        for (size_t k = 0; k < r.envParts.size(); ++k) {
            Impl::EnvPart& part = r.envParts[k];
            const sim::EnvMaterial* mat =
                part.material >= 0 && part.material < int(env.materials.size()) ? &env.materials[part.material] : nullptr;
            glBindVertexArray(part.mesh.vao);
            for (GLuint c = 0; c < 4; ++c) glDisableVertexAttribArray(3 + c);
            for (GLuint a = 7; a <= 9; ++a) glDisableVertexAttribArray(a);
            const EnvPlacement place = k < r.envPlacements.size() ? r.envPlacements[k] : EnvPlacement{};
            for (GLuint c = 0; c < 4; ++c) glVertexAttrib4fv(3 + c, place.model + 4 * c);
            const float* bc = mat ? mat->baseColor : nullptr;
            glVertexAttrib4f(7, bc ? bc[0] : 0.7f, bc ? bc[1] : 0.7f, bc ? bc[2] : 0.7f, 1);
            glVertexAttribI1ui(9, k < r.envPlacements.size() ? place.id : pick::kEnv + uint32_t(k));
            const int tex = mat ? mat->texture : -1;
            glBindTexture(GL_TEXTURE_2D, tex >= 0 && tex < int(r.envTextures.size()) ? r.envTextures[tex] : r.whiteTexture);
            glDrawElements(GL_TRIANGLES, part.mesh.indices, GL_UNSIGNED_INT, nullptr);
        }
        glBindTexture(GL_TEXTURE_2D, 0);
    }

    glBindVertexArray(r.flatVao);
    glBindBuffer(GL_ARRAY_BUFFER, r.flatVbo);
    glUseProgram(r.flatProgram);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    if (o.overlays) r.buildRibbons(vp, w, h);
    if (o.overlays && !r.lineVerts.empty()) {
        glUniformMatrix4fv(r.flatViewProj, 1, GL_FALSE, glm::value_ptr(vp));
        glDepthMask(GL_FALSE);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(r.lineVerts.size() * sizeof(FlatVertex)), r.lineVerts.data(), GL_STREAM_DRAW);
        glDrawArrays(GL_TRIANGLES, 0, GLsizei(r.lineVerts.size()));
        glDepthMask(GL_TRUE);
    }
    if (o.text && !r.texts.empty()) {
        // Screen space, pixels with y down, on top of everything.
        std::vector<FlatVertex> bg;
        std::vector<TextVertex>& fg = r.textVerts;
        fg.clear();
        const float s = std::max(0.5f, o.textScale);
        constexpr float kAtlasW = float(kAtlasCols * kCellW), kAtlasH = float(kAtlasRows * kCellH);
        struct Box {
            float x0, y0, x1, y1;
        };
        std::vector<Box> kept; // declutterText: the boxes drawn so far [px]
        std::string text;      // per text, reused
        for (const SceneText& t : r.texts) {
            const glm::vec4 c = vp * glm::vec4(t.x, t.y, t.z, 1);
            if (c.w <= 0.01f) continue;
            const float sx = (c.x / c.w * 0.5f + 0.5f) * float(w), sy = (0.5f - c.y / c.w * 0.5f) * float(h);
            if (sx < -w || sx > 2 * w || sy < -h || sy > 2 * h) continue;
            // Decluttered, only texts whose anchor is in view: one kept inside the frame from
            // outside it would take the place of one that belongs there.
            if (o.declutterText && (sx < 0 || sx > float(w) || sy < 0 || sy > float(h))) continue;
            // One line of stb_easy_font's printable ASCII: a line break becomes a space, a
            // UTF-8 character (its lead byte and continuation bytes) one '?'.
            text.clear();
            for (const char ch : t.text) {
                const unsigned char u = static_cast<unsigned char>(ch);
                if (u >= 0x80 && u < 0xC0) continue; // continuation byte
                text.push_back(u >= 0x80 ? '?' : u == '\n' || u == '\t' ? ' ' : u < 32 || u > 126 ? '?' : ch);
            }
            float width = 0;
            for (const char ch : text) width += r.glyphAdvance[ch - 32];
            const float tw = width * s;
            const float th = 7.0f * s;
            const float pad = 2.0f * s;
            float x0 = sx - tw * 0.5f, y0 = sy - th - (t.bubble ? 4 * s : 0);
            // Kept inside the frame so names near the edge stay readable.
            x0 = std::clamp(x0, pad, std::max(pad, float(w) - tw - pad));
            if (o.declutterText) {
                const Box box{x0 - pad, y0 - pad, x0 + tw + pad, y0 + th + pad + (t.bubble ? 4 * s : 0)};
                if (std::any_of(kept.begin(), kept.end(), [&](const Box& k) {
                        return box.x0 < k.x1 && k.x0 < box.x1 && box.y0 < k.y1 && k.y0 < box.y1;
                    }))
                    continue;
                kept.push_back(box);
            }
            if (t.bubble) {
                screenRect(bg, x0 - pad, y0 - pad, x0 + tw + pad, y0 + th + pad, {1, 1, 1, 0.92f});
                // The tail points down at the speaker.
                const FlatVertex tail[3] = {{{sx - 3 * s, y0 + th + pad, 0}, {1, 1, 1, 0.92f}},
                                            {{sx + 3 * s, y0 + th + pad, 0}, {1, 1, 1, 0.92f}},
                                            {{sx, y0 + th + pad + 4 * s, 0}, {1, 1, 1, 0.92f}}};
                bg.insert(bg.end(), tail, tail + 3);
            } else {
                screenRect(bg, x0 - pad * 0.5f, y0 - pad * 0.5f, x0 + tw + pad * 0.5f, y0 + th + pad * 0.5f,
                           {0, 0, 0, 0.45f});
            }
            const Color tc = t.bubble ? t.color : Color{1, 1, 1, 1};
            float pen = x0;
            for (const char ch : text) {
                const int g = ch - 32;
                if (ch != ' ') {
                    const float u0 = float((g % kAtlasCols) * kCellW) / kAtlasW, v0 = float((g / kAtlasCols) * kCellH) / kAtlasH;
                    const float u1 = u0 + float(kCellW) / kAtlasW, v1 = v0 + float(kCellH) / kAtlasH;
                    const float qx1 = pen + float(kCellW) * s, qy1 = y0 + float(kCellH) * s;
                    const TextVertex v[4] = {{{pen, y0, 0}, {tc.r, tc.g, tc.b, 1}, {u0, v0}},
                                             {{qx1, y0, 0}, {tc.r, tc.g, tc.b, 1}, {u1, v0}},
                                             {{qx1, qy1, 0}, {tc.r, tc.g, tc.b, 1}, {u1, v1}},
                                             {{pen, qy1, 0}, {tc.r, tc.g, tc.b, 1}, {u0, v1}}};
                    for (int i : {0, 1, 2, 0, 2, 3}) fg.push_back(v[i]);
                }
                pen += r.glyphAdvance[g] * s;
            }
        }
        const glm::mat4 ortho = glm::ortho(0.0f, float(w), float(h), 0.0f, -1.0f, 1.0f);
        glUniformMatrix4fv(r.flatViewProj, 1, GL_FALSE, glm::value_ptr(ortho));
        glDisable(GL_DEPTH_TEST);
        if (!bg.empty()) {
            glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(bg.size() * sizeof(FlatVertex)), bg.data(), GL_STREAM_DRAW);
            glDrawArrays(GL_TRIANGLES, 0, GLsizei(bg.size()));
        }
        if (!fg.empty()) {
            glUseProgram(r.textProgram);
            glUniformMatrix4fv(r.textViewProj, 1, GL_FALSE, glm::value_ptr(ortho));
            glBindVertexArray(r.textVao);
            glBindBuffer(GL_ARRAY_BUFFER, r.textVbo);
            glActiveTexture(GL_TEXTURE0);
            glBindTexture(GL_TEXTURE_2D, r.glyphAtlas);
            glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(fg.size() * sizeof(TextVertex)), fg.data(), GL_STREAM_DRAW);
            glDrawArrays(GL_TRIANGLES, 0, GLsizei(fg.size()));
            glBindTexture(GL_TEXTURE_2D, 0);
        }
        glEnable(GL_DEPTH_TEST);
    }
    glDisable(GL_BLEND);
    glDisable(GL_SCISSOR_TEST);
    glBindVertexArray(0);
    glUseProgram(0);
}

void Renderer::draw(const RenderScene& scene, const Camera& camera, int x, int y, int w, int h,
                    const DrawOptions& o) {
    upload(scene);
    drawUploaded(camera, x, y, w, h, o);
}

bool renderToPixels(Renderer& renderer, const RenderScene& scene, const Camera& camera, int w, int h,
                    const DrawOptions& o, Pixels& out, std::string* error) {
    if (!renderer.init(error)) return false;
    Framebuffer fb;
    if (!fb.create(w, h, error)) return false;
    fb.bind();
    renderer.draw(scene, camera, 0, 0, w, h, o);
    fb.readColor(0, 0, w, h, out);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return true;
}

bool projectToWindow(const Camera& c, int w, int h, const float point[3], float* px, float* py) {
    const glm::vec4 q = viewProj(c, float(w) / float(std::max(h, 1))) * glm::vec4(point[0], point[1], point[2], 1);
    if (q.w <= 1e-6f) return false;
    *px = (q.x / q.w * 0.5f + 0.5f) * float(w);
    *py = (1.0f - (q.y / q.w * 0.5f + 0.5f)) * float(h);
    return true;
}

bool floorUnderPixel(const Camera& c, int w, int h, float px, float py, sim::Vec2* out) {
    const glm::mat4 inv = glm::inverse(viewProj(c, float(w) / float(std::max(h, 1))));
    const float nx = px / float(std::max(w, 1)) * 2 - 1, ny = 1 - py / float(std::max(h, 1)) * 2;
    glm::vec4 a = inv * glm::vec4(nx, ny, -1, 1), b = inv * glm::vec4(nx, ny, 1, 1);
    a /= a.w, b /= b.w;
    const float dz = b.z - a.z;
    if (std::abs(dz) < 1e-9f) return false;
    const float t = -a.z / dz;
    if (t < 0) return false;
    *out = {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
    return true;
}

} // namespace crowd::render
