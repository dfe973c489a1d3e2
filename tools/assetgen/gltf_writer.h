// Writes glTF 2.0 files: NAME.gltf (JSON), NAME.bin (one buffer) and one PNG per image,
// all beside each other. Geometry is given in the simulation frame (x east, y north,
// z up, metres) and written y-up as glTF wants: (x, y, z) -> (x, z, -y).
// Output is deterministic: the same calls give the same bytes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tools/assetgen/paint.h"

namespace crowd::assetgen {

/// A 3D point or direction in the simulation frame.
struct V3 {
    float x = 0, y = 0, z = 0;
};

/// Triangles with one material; vertices in the node's local frame (z up).
struct Prim {
    std::vector<float> pos, nrm, uv; ///< 3, 3 and 2 floats per vertex.
    std::vector<uint32_t> idx;
    int material = -1;

    /// A quad a, b, c, d (counter-clockwise seen from its front), uv (0,1) at a .. (1,0) at c,
    /// i.e. the texture's top row along d-c.
    void quad(V3 a, V3 b, V3 c, V3 d);
    /// An axis-aligned box with outward faces; uv 0..1 on each face.
    void box(V3 lo, V3 hi);
};

class GltfWriter {
  public:
    /// An image written as `<base>_<file>.png`; returns its index.
    int addImage(const std::string& file, const Canvas& canvas);
    /// A material; `image` -1 for none. Returns its index.
    int addMaterial(const std::string& name, Rgb color, int image = -1, bool doubleSided = false);
    /// A mesh of several primitives; returns its index.
    int addMesh(const std::string& name, const std::vector<Prim>& prims);
    /// A node at `t` turned `yawDeg` counter-clockwise about z, with an optional mesh
    /// (-1 none) and parent (-1: a root of the scene). Returns its index.
    int addNode(const std::string& name, int mesh, V3 t = {}, float yawDeg = 0, int parent = -1);

    /// Writes <dir>/<base>.gltf, <base>.bin and the PNGs. False and `error` on failure.
    bool write(const std::string& dir, const std::string& base, std::string* error) const;

  private:
    struct Image {
        std::string file;
        std::vector<uint8_t> png;
    };
    struct Material {
        std::string name;
        Rgb color;
        int image;
        bool doubleSided;
    };
    struct Node {
        std::string name;
        int mesh;
        V3 t;
        float yaw;
        std::vector<int> children;
        bool root;
    };
    std::vector<Image> mImages;
    std::vector<Material> mMaterials;
    std::vector<std::pair<std::string, std::vector<Prim>>> mMeshes;
    std::vector<Node> mNodes;
};

} // namespace crowd::assetgen
