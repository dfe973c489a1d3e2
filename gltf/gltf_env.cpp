#include "gltf/gltf_env.h"

// POSIX before tinygltf: it includes its JSON under `visibility push(hidden)`, and a
// libc function first declared there would link as a hidden, undefined symbol.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

// tinygltf is included here only. Debian's build takes nlohmann json and stb from the
// system; images are decoded by our own callback (limits first), so tinygltf's stb
// paths are switched off.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>

#include <stb_image.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <system_error>

namespace crowd::gltf {

using namespace crowd::sim;

namespace {

namespace fs = std::filesystem;

/// What the file callbacks need: the folder every URI must stay in, and the first
/// refusal, so the error names the real cause rather than tinygltf's "File not found".
struct LoadContext {
    fs::path root;      ///< Canonical folder of the glTF file.
    std::string rootText; ///< root as a string with a trailing '/'.
    const GltfLimits* limits = nullptr;
    size_t bytesRead = 0;
    std::string refusal;
};

void refuse(LoadContext& ctx, const std::string& why) {
    if (ctx.refusal.empty())
        ctx.refusal = why;
}

/// The vetted absolute path for a path tinygltf built as root + "/" + uri, or empty.
std::string vet(LoadContext& ctx, const std::string& joined) {
    if (joined.compare(0, ctx.rootText.size(), ctx.rootText) != 0) {
        // tinygltf's fallback to the working directory ("./uri"): never.
        return {};
    }
    const std::string uri = joined.substr(ctx.rootText.size());
    const std::string shown = "URI \"" + uri + "\"";
    if (uri.empty()) {
        refuse(ctx, "an empty URI");
        return {};
    }
    if (uri.find(':') != std::string::npos) {
        refuse(ctx, shown + " has a scheme or drive (such as http:, file: or C:); only "
                            "relative paths and data: URIs are allowed");
        return {};
    }
    if (uri.front() == '/' || uri.front() == '\\') {
        refuse(ctx, shown + " is an absolute path; use a path relative to the glTF file");
        return {};
    }
    if (uri.find('\\') != std::string::npos || uri.find('\0') != std::string::npos) {
        refuse(ctx, shown + " contains a backslash or NUL; use '/' between folders");
        return {};
    }
    const fs::path rel = fs::path(uri).lexically_normal();
    if (rel.empty() || *rel.begin() == "..") {
        refuse(ctx, shown + " leaves the glTF file's folder (..); keep its files beside it");
        return {};
    }
    std::error_code ec;
    const fs::path full = fs::weakly_canonical(ctx.root / rel, ec);
    if (ec) {
        refuse(ctx, shown + ": " + ec.message());
        return {};
    }
    // Symlinks are resolved by weakly_canonical: the target too must be inside.
    const fs::path inside = full.lexically_relative(ctx.root);
    if (inside.empty() || *inside.begin() == "..") {
        refuse(ctx, shown + " resolves (through a link) outside the glTF file's folder");
        return {};
    }
    return full.string();
}

bool fileExists(const std::string& path, void* user) {
    auto& ctx = *static_cast<LoadContext*>(user);
    const std::string full = vet(ctx, path);
    if (full.empty())
        return false;
    std::error_code ec;
    if (!fs::is_regular_file(full, ec)) {
        refuse(ctx, "file \"" + path.substr(ctx.rootText.size()) + "\" not found");
        return false;
    }
    return true;
}

std::string expandFilePath(const std::string& path, void*) {
    return path; // never the shell expansion tinygltf does by default
}

/// Reads a whole file of at most `limit` bytes. The checks are made on the opened file,
/// not on its name: a name vetted as a regular file could be swapped for a FIFO or a
/// device before the open (which would then block, or read forever).
bool readFile(const std::string& path, size_t limit, std::vector<unsigned char>& out,
              std::string& why) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        why = std::string("cannot open it for reading: ") + std::strerror(errno);
        return false;
    }
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        why = "not a regular file";
        return false;
    }
    if (st.st_size < 0 || uint64_t(st.st_size) > limit) {
        why = std::to_string(st.st_size) + " bytes, more than the limit of " + std::to_string(limit);
        return false;
    }
    out.resize(static_cast<size_t>(st.st_size));
    size_t got = 0;
    while (got < out.size()) {
        const ssize_t n = ::read(fd, out.data() + got, out.size() - got);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            // A file that shrank while read is as bad as one cut short.
            why = n < 0 ? std::string("read error: ") + std::strerror(errno) : "it shrank while being read";
            return false;
        }
        got += size_t(n);
    }
    return true;
}

bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                   void* user) {
    auto& ctx = *static_cast<LoadContext*>(user);
    const std::string full = vet(ctx, path);
    if (full.empty())
        return false;
    std::string why;
    const size_t left = ctx.limits->maxTotalBytes - std::min(ctx.bytesRead, ctx.limits->maxTotalBytes);
    if (!readFile(full, std::min(ctx.limits->maxFileBytes, left), *out, why)) {
        refuse(ctx, "\"" + path.substr(ctx.rootText.size()) + "\": " + why);
        if (err)
            *err += why;
        return false;
    }
    ctx.bytesRead += out->size();
    return true;
}

bool writeWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err)
        *err += "writing is not allowed while loading";
    return false;
}

/// Decodes a PNG or JPEG to RGBA8 after checking its size against the limits.
bool loadImage(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
               const unsigned char* bytes, int size, void* user) {
    auto& ctx = *static_cast<LoadContext*>(user);
    const std::string what = "image " + std::to_string(index) +
                             (image->name.empty() ? "" : " \"" + image->name + "\"");
    int w = 0, h = 0, comp = 0;
    if (!stbi_info_from_memory(bytes, size, &w, &h, &comp)) {
        refuse(ctx, what + " is not a PNG or JPEG stb_image can read (" +
                        std::string(stbi_failure_reason() ? stbi_failure_reason() : "unknown") + ")");
        if (err)
            *err += ctx.refusal;
        return false;
    }
    const int side = ctx.limits->maxTextureSide;
    if (w < 1 || h < 1 || w > side || h > side) {
        refuse(ctx, what + " is " + std::to_string(w) + "x" + std::to_string(h) +
                        " px; each side must be 1.." + std::to_string(side));
        if (err)
            *err += ctx.refusal;
        return false;
    }
    unsigned char* px = stbi_load_from_memory(bytes, size, &w, &h, &comp, 4);
    if (!px) {
        refuse(ctx, what + " could not be decoded (" +
                        std::string(stbi_failure_reason() ? stbi_failure_reason() : "unknown") + ")");
        if (err)
            *err += ctx.refusal;
        return false;
    }
    image->width = w;
    image->height = h;
    image->component = 4;
    image->bits = 8;
    image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    image->image.assign(px, px + size_t(w) * size_t(h) * 4);
    stbi_image_free(px);
    return true;
}

/// Column-major 4x4 as in glTF.
using Mat4 = std::array<double, 16>;

Mat4 identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

Mat4 mul(const Mat4& a, const Mat4& b) {
    Mat4 r{};
    for (int c = 0; c < 4; ++c)
        for (int rr = 0; rr < 4; ++rr) {
            double s = 0;
            for (int k = 0; k < 4; ++k)
                s += a[k * 4 + rr] * b[c * 4 + k];
            r[c * 4 + rr] = s;
        }
    return r;
}

class Loader {
  public:
    Loader(const tinygltf::Model& model, const GltfLimits& limits, EnvMesh& out)
        : mModel(model), mLimits(limits), mOut(out) {}

    /// Empty on success, else what is wrong.
    std::string run() {
        if (!mModel.extensionsRequired.empty())
            return "requires the extension " + mModel.extensionsRequired.front() +
                   ", which this loader does not support";
        std::vector<int> roots;
        if (!mModel.scenes.empty()) {
            const int s = mModel.defaultScene >= 0 ? mModel.defaultScene : 0;
            if (s >= int(mModel.scenes.size()))
                return "scene " + std::to_string(s) + " does not exist";
            roots = mModel.scenes[size_t(s)].nodes;
        } else {
            // No scene: every node that is nobody's child.
            std::vector<bool> child(mModel.nodes.size(), false);
            for (const tinygltf::Node& n : mModel.nodes)
                for (int c : n.children)
                    if (c >= 0 && c < int(child.size()))
                        child[size_t(c)] = true;
            for (size_t i = 0; i < child.size(); ++i)
                if (!child[i])
                    roots.push_back(int(i));
        }
        mVisited.assign(mModel.nodes.size(), false);
        // glTF is y-up; the simulation is z-up: (x, y, z) -> (x, -z, y).
        const Mat4 yUpToZUp = {1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1};
        for (int r : roots)
            if (std::string e = node(r, yUpToZUp, 0, {}); !e.empty())
                return e;
        // An environment without a triangle would load as an empty world, and the error
        // would surface later as "no walkable area", far from its cause.
        if (mOut.primitives.empty())
            return "its scene draws no triangles (no mesh of its nodes has a triangle primitive)";
        return {};
    }

  private:
    std::string node(int index, const Mat4& parent, int depth, const std::string& parentName) {
        if (index < 0 || index >= int(mModel.nodes.size()))
            return "node " + std::to_string(index) + " does not exist";
        if (mVisited[size_t(index)])
            return "node " + std::to_string(index) +
                   " is reached twice (a cycle or a shared child); glTF nodes form a tree";
        if (depth > mLimits.maxNodeDepth)
            return "the node hierarchy is deeper than " + std::to_string(mLimits.maxNodeDepth);
        mVisited[size_t(index)] = true;
        const tinygltf::Node& n = mModel.nodes[size_t(index)];
        const std::string where = "node " + std::to_string(index) +
                                  (n.name.empty() ? "" : " \"" + n.name + "\"");
        Mat4 local = identity();
        if (!n.matrix.empty()) {
            if (n.matrix.size() != 16)
                return where + ": matrix must have 16 numbers";
            std::copy(n.matrix.begin(), n.matrix.end(), local.begin());
        } else {
            Mat4 t = identity(), r = identity(), s = identity();
            if (!n.translation.empty()) {
                if (n.translation.size() != 3)
                    return where + ": translation must have 3 numbers";
                t[12] = n.translation[0], t[13] = n.translation[1], t[14] = n.translation[2];
            }
            if (!n.rotation.empty()) {
                if (n.rotation.size() != 4)
                    return where + ": rotation must be a quaternion of 4 numbers";
                double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
                const double len = std::sqrt(x * x + y * y + z * z + w * w);
                if (!(len > 1e-9) || !std::isfinite(len))
                    return where + ": rotation quaternion has zero or non-finite length";
                x /= len, y /= len, z /= len, w /= len;
                r = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0,
                     2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0,
                     2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0,
                     0, 0, 0, 1};
            }
            if (!n.scale.empty()) {
                if (n.scale.size() != 3)
                    return where + ": scale must have 3 numbers";
                s[0] = n.scale[0], s[5] = n.scale[1], s[10] = n.scale[2];
            }
            local = mul(t, mul(r, s));
        }
        for (double v : local)
            if (!std::isfinite(v))
                return where + ": transform has a non-finite number";
        const Mat4 world = mul(parent, local);
        const std::string name = n.name.empty() ? parentName : n.name;
        if (n.mesh >= 0) {
            if (n.mesh >= int(mModel.meshes.size()))
                return where + ": mesh " + std::to_string(n.mesh) + " does not exist";
            if (std::string e = mesh(size_t(n.mesh), world, name, where); !e.empty())
                return e;
        }
        for (int c : n.children)
            if (std::string e = node(c, world, depth + 1, name); !e.empty())
                return e;
        return {};
    }

    /// A checked view of an accessor's elements.
    struct View {
        const unsigned char* data = nullptr;
        size_t count = 0, stride = 0;
        int componentType = 0, components = 0;
        bool normalized = false;
    };

    std::string accessor(int index, const std::string& what, View& v) {
        const std::string where = what + " (accessor " + std::to_string(index) + ")";
        if (index < 0 || index >= int(mModel.accessors.size()))
            return where + " does not exist";
        const tinygltf::Accessor& a = mModel.accessors[size_t(index)];
        if (a.sparse.isSparse)
            return where + " is sparse, which this loader does not support";
        if (a.bufferView < 0 || a.bufferView >= int(mModel.bufferViews.size()))
            return where + " has no valid bufferView";
        const tinygltf::BufferView& bv = mModel.bufferViews[size_t(a.bufferView)];
        if (bv.buffer < 0 || bv.buffer >= int(mModel.buffers.size()))
            return where + ": its bufferView names no valid buffer";
        const std::vector<unsigned char>& buf = mModel.buffers[size_t(bv.buffer)].data;
        const int compSize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
        const int comps = tinygltf::GetNumComponentsInType(uint32_t(a.type));
        if (compSize <= 0 || comps <= 0)
            return where + " has an unknown component type or type";
        const size_t elem = size_t(compSize) * size_t(comps);
        const size_t stride = bv.byteStride ? bv.byteStride : elem;
        if (stride < elem || stride > 252)
            return where + ": byteStride " + std::to_string(bv.byteStride) + " is invalid";
        // Overflow-safe: every term is checked against the buffer size first.
        if (bv.byteOffset > buf.size() || bv.byteLength > buf.size() - bv.byteOffset)
            return where + ": its bufferView runs past the end of buffer " +
                   std::to_string(bv.buffer) + " (" + std::to_string(buf.size()) + " bytes)";
        if (a.byteOffset > bv.byteLength)
            return where + ": byteOffset is past the end of its bufferView";
        const size_t avail = bv.byteLength - a.byteOffset;
        if (a.count > 0 && (a.count - 1 > (avail - std::min(avail, elem)) / stride || avail < elem))
            return where + ": " + std::to_string(a.count) + " elements do not fit in its bufferView";
        v.data = buf.data() + bv.byteOffset + a.byteOffset;
        v.count = a.count;
        v.stride = stride;
        v.componentType = a.componentType;
        v.components = comps;
        v.normalized = a.normalized;
        return {};
    }

    static float component(const View& v, size_t i, int c) {
        const unsigned char* p = v.data + i * v.stride;
        switch (v.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float f;
            std::memcpy(&f, p + 4 * c, 4);
            return f;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return p[c] / 255.0f;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t u;
            std::memcpy(&u, p + 2 * c, 2);
            return u / 65535.0f;
        }
        default:
            return 0;
        }
    }

    std::string mesh(size_t meshIndex, const Mat4& m, const std::string& nodeName,
                     const std::string& nodeWhere) {
        const tinygltf::Mesh& me = mModel.meshes[meshIndex];
        auto startsWithFloor = [](const std::string& s) {
            if (s.size() < 5)
                return false;
            std::string head = s.substr(0, 5);
            std::transform(head.begin(), head.end(), head.begin(),
                           [](unsigned char ch) { return char(std::tolower(ch)); });
            return head == "floor";
        };
        const bool walkable = startsWithFloor(nodeName) || startsWithFloor(me.name);
        // Normals: inverse transpose of the upper 3x3; a mirroring transform flips winding.
        const double a = m[0], b = m[4], c = m[8], d = m[1], e = m[5], f = m[9], g = m[2],
                     h = m[6], k = m[10];
        const double det = a * (e * k - f * h) - b * (d * k - f * g) + c * (d * h - e * g);
        if (!(std::fabs(det) > 1e-12))
            return nodeWhere + ": its transform is degenerate (zero scale)";
        const double inv[9] = {(e * k - f * h) / det, -(d * k - f * g) / det, (d * h - e * g) / det,
                               -(b * k - c * h) / det, (a * k - c * g) / det, -(a * h - b * g) / det,
                               (b * f - c * e) / det, -(a * f - c * d) / det, (a * e - b * d) / det};
        // inv[] holds the cofactor matrix / det laid out row by row = (M^-1)^T.
        for (size_t pi = 0; pi < me.primitives.size(); ++pi) {
            const tinygltf::Primitive& pr = me.primitives[pi];
            const std::string where = "mesh " + std::to_string(meshIndex) +
                                      (me.name.empty() ? "" : " \"" + me.name + "\"") +
                                      " primitive " + std::to_string(pi);
            if (pr.mode != TINYGLTF_MODE_TRIANGLES && pr.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                pr.mode != TINYGLTF_MODE_TRIANGLE_FAN && pr.mode != -1)
                continue; // points and lines carry no surface
            auto pos = pr.attributes.find("POSITION");
            if (pos == pr.attributes.end())
                return where + " has no POSITION attribute";
            View pv;
            if (std::string err = accessor(pos->second, where + " POSITION", pv); !err.empty())
                return err;
            if (pv.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || pv.components != 3)
                return where + " POSITION must be VEC3 of FLOAT";
            EnvPrimitive out;
            out.node = nodeName;
            out.walkable = walkable;
            out.positions.reserve(pv.count * 3);
            for (size_t i = 0; i < pv.count; ++i) {
                const double x = component(pv, i, 0), y = component(pv, i, 1), z = component(pv, i, 2);
                if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
                    return where + " POSITION " + std::to_string(i) + " is not finite";
                for (int r = 0; r < 3; ++r) {
                    const double w = m[r] * x + m[4 + r] * y + m[8 + r] * z + m[12 + r];
                    if (!std::isfinite(w) || std::fabs(w) > 1e6)
                        return where + " vertex " + std::to_string(i) +
                               " lies beyond 1e6 m once transformed";
                    out.positions.push_back(float(w));
                }
            }
            if (auto nrm = pr.attributes.find("NORMAL"); nrm != pr.attributes.end()) {
                View nv;
                if (std::string err = accessor(nrm->second, where + " NORMAL", nv); !err.empty())
                    return err;
                if (nv.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || nv.components != 3 ||
                    nv.count != pv.count)
                    return where + " NORMAL must be VEC3 of FLOAT, one per vertex";
                out.normals.reserve(nv.count * 3);
                for (size_t i = 0; i < nv.count; ++i) {
                    const double x = component(nv, i, 0), y = component(nv, i, 1), z = component(nv, i, 2);
                    double t[3];
                    for (int r = 0; r < 3; ++r)
                        t[r] = inv[r * 3 + 0] * x + inv[r * 3 + 1] * y + inv[r * 3 + 2] * z;
                    double len = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
                    if (!(len > 1e-12) || !std::isfinite(len))
                        t[0] = 0, t[1] = 0, t[2] = 1, len = 1; // a bad normal shades flat-up
                    for (double tv : t)
                        out.normals.push_back(float(tv / len));
                }
            }
            int texCoord = 0;
            if (pr.material >= 0) {
                if (pr.material >= int(mModel.materials.size()))
                    return where + ": material " + std::to_string(pr.material) + " does not exist";
                out.material = material(pr.material, &texCoord);
                if (out.material < 0)
                    return mMaterialError;
            }
            const bool textured = out.material >= 0 && mOut.materials[size_t(out.material)].texture >= 0;
            if (auto uv = pr.attributes.find("TEXCOORD_" + std::to_string(texCoord));
                textured && uv != pr.attributes.end()) {
                View uvv;
                if (std::string err = accessor(uv->second, where + " TEXCOORD", uvv); !err.empty())
                    return err;
                const bool okType = uvv.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                                    ((uvv.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                      uvv.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) &&
                                     uvv.normalized);
                if (!okType || uvv.components != 2 || uvv.count != pv.count)
                    return where + " TEXCOORD must be VEC2 (float or normalized), one per vertex";
                out.uvs.reserve(uvv.count * 2);
                for (size_t i = 0; i < uvv.count; ++i) {
                    const float u = component(uvv, i, 0), v = component(uvv, i, 1);
                    out.uvs.push_back(std::isfinite(u) ? u : 0.0f);
                    out.uvs.push_back(std::isfinite(v) ? v : 0.0f);
                }
            }
            std::vector<uint32_t> idx;
            if (pr.indices >= 0) {
                View iv;
                if (std::string err = accessor(pr.indices, where + " indices", iv); !err.empty())
                    return err;
                if (iv.components != 1)
                    return where + " indices must be SCALAR";
                idx.reserve(iv.count);
                for (size_t i = 0; i < iv.count; ++i) {
                    const unsigned char* p = iv.data + i * iv.stride;
                    uint32_t x = 0;
                    if (iv.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE)
                        x = p[0];
                    else if (iv.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
                        uint16_t u;
                        std::memcpy(&u, p, 2);
                        x = u;
                    } else if (iv.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
                        std::memcpy(&x, p, 4);
                    else
                        return where + " indices must be unsigned byte, short or int";
                    if (x >= pv.count)
                        return where + " index " + std::to_string(i) + " is " + std::to_string(x) +
                               ", past the " + std::to_string(pv.count) + " vertices";
                    idx.push_back(x);
                }
            } else {
                idx.resize(pv.count);
                for (size_t i = 0; i < pv.count; ++i)
                    idx[i] = uint32_t(i);
            }
            const bool flip = det < 0;
            auto tri = [&](uint32_t i0, uint32_t i1, uint32_t i2) {
                if (flip)
                    std::swap(i1, i2);
                out.indices.insert(out.indices.end(), {i0, i1, i2});
            };
            if (pr.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
                for (size_t i = 2; i < idx.size(); ++i) {
                    if (i % 2 == 0)
                        tri(idx[i - 2], idx[i - 1], idx[i]);
                    else
                        tri(idx[i - 1], idx[i - 2], idx[i]);
                }
            } else if (pr.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
                for (size_t i = 2; i < idx.size(); ++i)
                    tri(idx[0], idx[i - 1], idx[i]);
            } else {
                if (idx.size() % 3 != 0)
                    return where + " has " + std::to_string(idx.size()) +
                           " indices, not a multiple of 3";
                for (size_t i = 0; i + 2 < idx.size(); i += 3)
                    tri(idx[i], idx[i + 1], idx[i + 2]);
            }
            mTriangles += out.indices.size() / 3;
            if (mTriangles > mLimits.maxTriangles)
                return "more than " + std::to_string(mLimits.maxTriangles) + " triangles";
            if (!out.indices.empty())
                mOut.primitives.push_back(std::move(out));
        }
        return {};
    }

    /// EnvMesh material index for a glTF material (added once), or -1 with mMaterialError.
    int material(int index, int* texCoord) {
        const tinygltf::Material& mat = mModel.materials[size_t(index)];
        const auto& pbr = mat.pbrMetallicRoughness;
        *texCoord = pbr.baseColorTexture.index >= 0 ? pbr.baseColorTexture.texCoord : 0;
        if (auto it = mMaterials.find(index); it != mMaterials.end())
            return it->second;
        const std::string where = "material " + std::to_string(index) +
                                  (mat.name.empty() ? "" : " \"" + mat.name + "\"");
        EnvMaterial em;
        em.name = mat.name;
        em.doubleSided = mat.doubleSided;
        if (pbr.baseColorFactor.size() == 4)
            for (int i = 0; i < 4; ++i) {
                const double v = pbr.baseColorFactor[size_t(i)];
                em.baseColor[i] = std::isfinite(v) ? float(std::clamp(v, 0.0, 1.0)) : 1.0f;
            }
        if (int t = pbr.baseColorTexture.index; t >= 0) {
            if (t >= int(mModel.textures.size())) {
                mMaterialError = where + ": base colour texture " + std::to_string(t) + " does not exist";
                return -1;
            }
            const int src = mModel.textures[size_t(t)].source;
            if (src < 0 || src >= int(mModel.images.size())) {
                mMaterialError = where + ": texture " + std::to_string(t) + " has no valid image";
                return -1;
            }
            em.texture = texture(src);
            if (em.texture < 0) {
                mMaterialError = where + ": " + mMaterialError;
                return -1;
            }
        }
        mOut.materials.push_back(std::move(em));
        const int out = int(mOut.materials.size()) - 1;
        mMaterials[index] = out;
        return out;
    }

    int texture(int image) {
        if (auto it = mTextures.find(image); it != mTextures.end())
            return it->second;
        const tinygltf::Image& im = mModel.images[size_t(image)];
        const std::string what = "image " + std::to_string(image) +
                                 (im.uri.empty() || im.uri.rfind("data:", 0) == 0 ? "" : " \"" + im.uri + "\"");
        // tinygltf only warns when an external image is missing; here it is an error.
        if (im.image.empty() || im.component != 4 || im.bits != 8 ||
            im.image.size() != size_t(im.width) * size_t(im.height) * 4) {
            mMaterialError = what + " could not be loaded (missing or unreadable file)";
            return -1;
        }
        EnvTexture t;
        t.name = im.name.empty() ? im.uri : im.name;
        if (t.name.rfind("data:", 0) == 0)
            t.name = "image " + std::to_string(image);
        t.width = im.width;
        t.height = im.height;
        t.rgba = im.image;
        mOut.textures.push_back(std::move(t));
        const int out = int(mOut.textures.size()) - 1;
        mTextures[image] = out;
        return out;
    }

    const tinygltf::Model& mModel;
    const GltfLimits& mLimits;
    EnvMesh& mOut;
    std::vector<bool> mVisited;
    std::map<int, int> mMaterials, mTextures;
    std::string mMaterialError;
    size_t mTriangles = 0;
};

std::string firstLine(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
        s.pop_back();
    if (auto nl = s.find('\n'); nl != std::string::npos)
        s = s.substr(0, nl) + " (...)";
    return s;
}

} // namespace

GltfLoad loadGltfEnv(const std::string& path, const std::string& displayName,
                     const GltfLimits& limits) {
    GltfLoad result;
    const std::string shown = displayName.empty() ? path : displayName;
    auto fail = [&](const std::string& what) {
        result = GltfLoad{};
        result.error = shown + ": " + what;
        return result;
    };
    std::error_code ec;
    if (!fs::is_regular_file(path, ec))
        return fail("file not found (or not a regular file)");
    LoadContext ctx;
    ctx.limits = &limits;
    ctx.root = fs::weakly_canonical(fs::path(path).parent_path().empty() ? fs::path(".")
                                                                          : fs::path(path).parent_path(),
                                    ec);
    if (ec)
        return fail("cannot resolve its folder: " + ec.message());
    ctx.rootText = ctx.root.string();
    if (ctx.rootText.empty() || ctx.rootText.back() != '/')
        ctx.rootText += '/';

    std::vector<unsigned char> bytes;
    std::string why;
    if (!readFile(path, limits.maxFileBytes, bytes, why))
        return fail(why);
    ctx.bytesRead = bytes.size();
    if (bytes.empty())
        return fail("the file is empty");

    tinygltf::TinyGLTF gltf;
    tinygltf::FsCallbacks cb{};
    cb.FileExists = fileExists;
    cb.ExpandFilePath = expandFilePath;
    cb.ReadWholeFile = readWholeFile;
    cb.WriteWholeFile = writeWholeFile;
    cb.user_data = &ctx;
    gltf.SetFsCallbacks(cb);
    gltf.SetImageLoader(loadImage, &ctx);

    tinygltf::Model model;
    std::string err, warn;
    bool ok = false;
    // The root folder is passed without its trailing '/'; tinygltf adds one.
    const std::string base = ctx.rootText.substr(0, ctx.rootText.size() - 1);
    const bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    if (bytes.size() > 0xffffffffu)
        return fail("too large");
    if (glb && bytes.size() >= 12) {
        // tinygltf takes any version and a header length up to the file's size; a file
        // whose header disagrees with it was cut or altered, and version 1 is a
        // different format.
        uint32_t version, length;
        std::memcpy(&version, bytes.data() + 4, 4);
        std::memcpy(&length, bytes.data() + 8, 4);
        if (version != 2)
            return fail("not a valid .glb: version " + std::to_string(version) + ", only 2 is supported");
        if (length != bytes.size())
            return fail("not a valid .glb: its header says " + std::to_string(length) + " bytes, the file has " +
                        std::to_string(bytes.size()) + " (cut short or altered)");
    }
    try {
        if (glb)
            ok = gltf.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                           static_cast<unsigned>(bytes.size()), base);
        else
            ok = gltf.LoadASCIIFromString(&model, &err, &warn,
                                          reinterpret_cast<const char*>(bytes.data()),
                                          static_cast<unsigned>(bytes.size()), base);
    } catch (const std::exception& e) {
        return fail(std::string("cannot parse: ") + e.what());
    }
    if (!ctx.refusal.empty())
        return fail(ctx.refusal);
    if (!ok)
        return fail(std::string(glb ? "not a valid .glb: " : "not a valid glTF 2.0 file: ") +
                    (err.empty() ? "unknown error" : firstLine(err)));

    Loader loader(model, limits, result.mesh);
    if (std::string e = loader.run(); !e.empty())
        return fail(e);
    if (!ctx.refusal.empty())
        return fail(ctx.refusal);
    result.mesh.sourcePath = shown;
    result.ok = true;
    return result;
}

} // namespace crowd::gltf
