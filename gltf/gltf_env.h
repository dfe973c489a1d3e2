// glTF 2.0 environment files (.gltf with external or data: buffers and images, or .glb)
// loaded into an EnvMesh (sim/scenario/env_mesh.h). It lives outside sim/ (which may not include
// tinygltf, DESIGN §1); the scenario loader calls it through this small header. tinygltf does the parsing; everything it reads
// from disk goes through callbacks that vet the path first.
//
// Trust: a glTF file is untrusted input. Every URI in it must name a file inside the
// folder that holds the glTF file (relative, no `..` escape after normalisation, no
// symlink out, no scheme such as http: or file:); data: URIs are fine. Sizes are capped
// (GltfLimits). Any problem is an error naming the file and what is wrong; nothing is
// half-loaded.
// Thread rule: loadGltfEnv is reentrant (no shared state).
#pragma once

#include <cstddef>
#include <string>

#include "sim/scenario/env_mesh.h"

namespace crowd::gltf {

/// Caps on what one environment file may hold.
struct GltfLimits {
    size_t maxFileBytes = size_t(256) << 20;  ///< The .gltf/.glb and each file it names [B].
    size_t maxTotalBytes = size_t(1) << 30;   ///< Everything read for one load [B].
    size_t maxTriangles = size_t(4) << 20;    ///< Triangles after node instancing.
    int maxTextureSide = 8192;                ///< Width and height of each image [px].
    int maxNodeDepth = 64;                    ///< Depth of the node hierarchy.
};

/// Result of loading: a mesh, or an error ("file: what is wrong").
struct GltfLoad {
    bool ok = false;
    sim::EnvMesh mesh;
    std::string error;
};

/// Loads `path` (.gltf or .glb, decided by its first bytes). `displayName` is used in
/// messages and stored as EnvMesh::sourcePath (empty: `path`). Positions come out in the
/// simulation frame (z up): glTF (x, y, z) -> (x, -z, y), node transforms applied.
GltfLoad loadGltfEnv(const std::string& path, const std::string& displayName = {},
                     const GltfLimits& limits = {});

} // namespace crowd::gltf
