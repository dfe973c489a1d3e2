// The renderer's vertex formats and meshes in GL buffers: the built-in shapes (box, agent,
// far agent, canvas) and an environment's primitives. Internal to crowd_render
// (renderer.cpp, overlay_lines.cpp, text.cpp); nothing outside render/ includes this.
// Thread rule as Renderer: every call with the GL context current.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

namespace crowd::sim {
struct EnvMesh;
}

namespace crowd::render {

/// A mesh vertex (attributes 0..2 of the mesh program).
struct Vertex {
    float p[3]; ///< [m]
    float n[3];
    float uv[2];
};

/// One instance of a mesh (attributes 3..9 of the mesh program).
struct Instance {
    float model[16];
    float color[4];
    float color2[4];
    uint32_t id; ///< Pick ID (render_scene.h pick::).
};

/// A vertex of the flat program: overlay ribbons [m], the boxes behind texts [px].
struct FlatVertex {
    float p[3];
    float c[4];
};

/// Indexed triangles with an instance buffer, in one VAO. GL names; 0: none.
struct Mesh {
    unsigned vao = 0, vbo = 0, ibo = 0, inst = 0;
    int indices = 0;
    int instances = 0;
};

/// Per-instance attributes 3..9 of an Instance buffer, bound to the current VAO.
void instanceLayout();
/// A mesh of these vertices and triangles (three indices each), with an empty instance buffer.
Mesh makeMesh(const std::vector<Vertex>& v, const std::vector<uint32_t>& idx);
/// Frees its GL objects and empties it.
void freeMesh(Mesh& m);

/// Adds the unit box: x and y in [-0.5, 0.5], z in [0, 1] [m] (instances scale it).
void cubeMesh(std::vector<Vertex>& v, std::vector<uint32_t>& idx);
/// Adds the agent: legs, torso and shoulders in the instance colour, a head, and a nose that
/// points along +x (its heading). Sized for a 0.25 m body radius; instances scale it.
/// `sides`: facets around the body (12 for overviews, 6 for small first-person views,
/// where vertex work is what costs).
void agentMesh(std::vector<Vertex>& v, std::vector<uint32_t>& idx, int sides);
/// Sets the distant agent: an impostor, one quad the vertex shader turns to the eye (MODE 4)
/// and the fragment shader cuts to agentMesh()'s outline and shades as round (mode 4); no
/// nose, which would be under a pixel. Two triangles instead of 130 or more; it is drawn
/// only where an agent is a few pixels tall, where the facets of the meshes cannot be told
/// apart and their vertices are most of the cost.
void agentFarMesh(std::vector<Vertex>& v, std::vector<uint32_t>& idx);
/// Sets the canvas: the plane x = 0 facing +x, y and z in [-0.5, 0.5], u along -y (left to
/// right as seen from the front), v up.
void canvasMesh(std::vector<Vertex>& v, std::vector<uint32_t>& idx);

/// An environment mesh in GL buffers: one Mesh per primitive and its textures, uploaded once
/// per EnvMesh.
struct EnvMeshGpu {
    struct Part {
        Mesh mesh;
        int material = -1;
    };
    const sim::EnvMesh* source = nullptr; ///< What is uploaded; null: nothing.
    std::shared_ptr<const sim::EnvMesh> keep;
    std::vector<Part> parts;
    std::vector<unsigned> textures; ///< GL names, by EnvMesh::textures index.

    /// Uploads `env` unless it is the one uploaded (null: frees it).
    void upload(const std::shared_ptr<const sim::EnvMesh>& env);
    void release();
};

} // namespace crowd::render
