#include "render/meshes.h"

#include <glad/gl.h>

#include <cmath>

#include <glm/glm.hpp>

#include "render/projection.h"
#include "sim/scenario/env_mesh.h"

namespace crowd::render {

namespace {

/// Per-vertex attributes 0..2 of a Vertex buffer, bound to the current VAO.
void vertexLayout() {
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), (void*)offsetof(Vertex, p));
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), (void*)offsetof(Vertex, n));
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex), (void*)offsetof(Vertex, uv));
    for (GLuint a = 0; a < 3; ++a) glEnableVertexAttribArray(a);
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

} // namespace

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

void cubeMesh(std::vector<Vertex>& v, std::vector<uint32_t>& idx) {
    box(v, idx, {-0.5f, -0.5f, 0}, {0.5f, 0.5f, 1});
}

void agentMesh(std::vector<Vertex>& v, std::vector<uint32_t>& idx, int sides) {
    frustum(v, idx, 0.0f, 0.14f, 0.80f, 0.18f, 0, sides);   // legs
    frustum(v, idx, 0.80f, 0.20f, 1.30f, 0.25f, 0, sides);  // torso
    frustum(v, idx, 1.30f, 0.25f, 1.42f, 0.10f, 0, sides);  // shoulders
    frustum(v, idx, 1.42f, 0.06f, 1.52f, 0.06f, 1, sides);                   // neck
    sphere(v, idx, {0, 0, 1.62f}, 0.12f, 1, sides >= 8 ? 8 : 4, sides);     // head
    box(v, idx, {0.09f, -0.025f, 1.58f}, {0.17f, 0.025f, 1.64f}, 2); // nose
}

void agentFarMesh(std::vector<Vertex>& v, std::vector<uint32_t>& idx) {
    v = {{{-1, 0, 0}, {0, -1, 0}, {0, 0}}, {{1, 0, 0}, {0, -1, 0}, {0, 0}},
         {{1, 0, 1}, {0, -1, 0}, {0, 0}}, {{-1, 0, 1}, {0, -1, 0}, {0, 0}}};
    idx = {0, 1, 2, 0, 2, 3};
}

void canvasMesh(std::vector<Vertex>& v, std::vector<uint32_t>& idx) {
    v = {{{0, 0.5f, -0.5f}, {1, 0, 0}, {0, 0}}, {{0, -0.5f, -0.5f}, {1, 0, 0}, {1, 0}},
         {{0, -0.5f, 0.5f}, {1, 0, 0}, {1, 1}}, {{0, 0.5f, 0.5f}, {1, 0, 0}, {0, 1}}};
    idx = {0, 1, 2, 0, 2, 3};
}

void EnvMeshGpu::release() {
    for (Part& p : parts) freeMesh(p.mesh);
    parts.clear();
    if (!textures.empty()) glDeleteTextures(GLsizei(textures.size()), textures.data());
    textures.clear();
    source = nullptr;
    keep.reset();
}

void EnvMeshGpu::upload(const std::shared_ptr<const sim::EnvMesh>& env) {
    if (env.get() == source) return;
    release();
    if (!env) return;
    source = env.get();
    keep = env;
    for (const sim::EnvTexture& t : env->textures) {
        GLuint tex = 0;
        glGenTextures(1, &tex);
        glBindTexture(GL_TEXTURE_2D, tex);
        if (t.width > 0 && t.height > 0 && t.rgba.size() >= size_t(t.width) * t.height * 4)
            glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, t.width, t.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, t.rgba.data());
        glGenerateMipmap(GL_TEXTURE_2D);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        textures.push_back(tex);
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
        parts.push_back({makeMesh(v, idx), p.material});
    }
    glBindTexture(GL_TEXTURE_2D, 0);
}

} // namespace crowd::render
