// An environment's triangles, materials and textures as plain CPU data (DESIGN §5, §9):
// what a glTF environment file becomes once loaded. The navmesh takes its walkable
// triangles, the renderer draws it. No GL and no glTF types here.
//
// Frame: the simulation's — x east, y north, z up, metres (glTF's y-up files are turned
// z-up when loaded: (x, y, z)_gltf -> (x, -z, y)).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace crowd::sim {

/// An RGBA8 texture, rows from the top.
struct EnvTexture {
    std::string name;
    int width = 0, height = 0;  ///< [px] [Limit: 1..8192]
    std::vector<uint8_t> rgba;  ///< width * height * 4 bytes.
};

/// glTF's metallic-roughness material reduced to what we draw.
struct EnvMaterial {
    std::string name;
    float baseColor[4] = {1, 1, 1, 1}; ///< Linear RGBA factor. [Limit: 0..1]
    int texture = -1;                  ///< Base-colour texture index into EnvMesh::textures, -1 none.
    bool doubleSided = false;
};

/// One drawable piece: indexed triangles in world coordinates (node transforms applied).
struct EnvPrimitive {
    std::string node;               ///< Name of the glTF node it came from. A node named like a
                                    ///< scene object (SceneObject::name) belongs to that object
                                    ///< and is drawn where the object's current state puts it.
    std::vector<float> positions;   ///< x, y, z per vertex [m].
    std::vector<float> normals;     ///< x, y, z per vertex, unit; empty: flat shading.
    std::vector<float> uvs;         ///< u, v per vertex; empty without a texture.
    std::vector<uint32_t> indices;  ///< Three per triangle.
    int material = -1;              ///< Index into EnvMesh::materials, -1 default grey.
    bool walkable = false;          ///< Part of the floor the navmesh is built from (node name
                                    ///< or its mesh name starts with "floor"); the rest are
                                    ///< walls, furniture and decoration.
};

/// A whole environment.
struct EnvMesh {
    std::string sourcePath; ///< File it was loaded from, relative to the scenario's folder.
    std::vector<EnvPrimitive> primitives;
    std::vector<EnvMaterial> materials;
    std::vector<EnvTexture> textures;
};

} // namespace crowd::sim
