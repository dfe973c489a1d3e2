#include "tools/assetgen/gltf_writer.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace crowd::assetgen {

using nlohmann::json;

void Prim::quad(V3 a, V3 b, V3 c, V3 d) {
    const uint32_t base = uint32_t(pos.size() / 3);
    // Normal from the two diagonals (robust for slightly non-planar quads).
    const V3 e{c.x - a.x, c.y - a.y, c.z - a.z}, f{d.x - b.x, d.y - b.y, d.z - b.z};
    V3 n{e.y * f.z - e.z * f.y, e.z * f.x - e.x * f.z, e.x * f.y - e.y * f.x};
    const float len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
    if (len > 0)
        n = {n.x / len, n.y / len, n.z / len};
    const V3 vs[4] = {a, b, c, d};
    const float uvs[8] = {0, 1, 1, 1, 1, 0, 0, 0};
    for (int i = 0; i < 4; ++i) {
        pos.insert(pos.end(), {vs[i].x, vs[i].y, vs[i].z});
        nrm.insert(nrm.end(), {n.x, n.y, n.z});
        uv.insert(uv.end(), {uvs[2 * i], uvs[2 * i + 1]});
    }
    idx.insert(idx.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

void Prim::box(V3 l, V3 h) {
    quad({l.x, l.y, h.z}, {h.x, l.y, h.z}, {h.x, h.y, h.z}, {l.x, h.y, h.z}); // top
    quad({l.x, h.y, l.z}, {h.x, h.y, l.z}, {h.x, l.y, l.z}, {l.x, l.y, l.z}); // bottom
    quad({l.x, l.y, l.z}, {h.x, l.y, l.z}, {h.x, l.y, h.z}, {l.x, l.y, h.z}); // south
    quad({h.x, h.y, l.z}, {l.x, h.y, l.z}, {l.x, h.y, h.z}, {h.x, h.y, h.z}); // north
    quad({l.x, h.y, l.z}, {l.x, l.y, l.z}, {l.x, l.y, h.z}, {l.x, h.y, h.z}); // west
    quad({h.x, l.y, l.z}, {h.x, h.y, l.z}, {h.x, h.y, h.z}, {h.x, l.y, h.z}); // east
}

int GltfWriter::addImage(const std::string& file, const Canvas& canvas) {
    mImages.push_back({file, encodePng(canvas)});
    return int(mImages.size()) - 1;
}

int GltfWriter::addMaterial(const std::string& name, Rgb color, int image, bool doubleSided) {
    mMaterials.push_back({name, color, image, doubleSided});
    return int(mMaterials.size()) - 1;
}

int GltfWriter::addMesh(const std::string& name, const std::vector<Prim>& prims) {
    mMeshes.emplace_back(name, prims);
    return int(mMeshes.size()) - 1;
}

int GltfWriter::addNode(const std::string& name, int mesh, V3 t, float yawDeg, int parent) {
    mNodes.push_back({name, mesh, t, yawDeg, {}, parent < 0});
    const int index = int(mNodes.size()) - 1;
    if (parent >= 0)
        mNodes[size_t(parent)].children.push_back(index);
    return index;
}

namespace {

/// Floats rounded to 6 decimals print short and identically everywhere.
double tidy(double v) {
    const double r = std::round(v * 1e6) / 1e6;
    return r == 0 ? 0.0 : r; // no "-0.0"
}

template <class T> void appendRaw(std::vector<uint8_t>& bin, const T& v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    bin.insert(bin.end(), p, p + sizeof(T));
}

bool writeFile(const std::filesystem::path& path, const void* data, size_t size, std::string* error) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(static_cast<const char*>(data), std::streamsize(size));
    out.close();
    if (!out) {
        if (error)
            *error = "cannot write " + path.string();
        return false;
    }
    return true;
}

} // namespace

bool GltfWriter::write(const std::string& dir, const std::string& base, std::string* error) const {
    namespace fs = std::filesystem;
    std::vector<uint8_t> bin;
    json views = json::array(), accessors = json::array(), meshes = json::array();

    // One bufferView per accessor, 4-byte aligned, so every accessor is trivially valid.
    auto addView = [&](size_t offset, size_t length, int target) {
        views.push_back(json{{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}, {"target", target}});
        return int(views.size()) - 1;
    };
    for (const auto& [name, prims] : mMeshes) {
        json jp = json::array();
        for (const Prim& p : prims) {
            const size_t n = p.pos.size() / 3;
            json attrs;
            // POSITION (with the min/max glTF requires), converted to y-up.
            size_t at = bin.size();
            double lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
            for (size_t i = 0; i < n; ++i) {
                const float g[3] = {p.pos[3 * i], p.pos[3 * i + 2], -p.pos[3 * i + 1]};
                for (int k = 0; k < 3; ++k) {
                    const float v = float(tidy(g[k]));
                    appendRaw(bin, v);
                    lo[k] = std::min(lo[k], double(v)), hi[k] = std::max(hi[k], double(v));
                }
            }
            accessors.push_back(json{{"bufferView", addView(at, bin.size() - at, 34962)},
                                     {"componentType", 5126}, {"count", n}, {"type", "VEC3"},
                                     {"min", {lo[0], lo[1], lo[2]}}, {"max", {hi[0], hi[1], hi[2]}}});
            attrs["POSITION"] = int(accessors.size()) - 1;
            at = bin.size();
            for (size_t i = 0; i < n; ++i) {
                const float g[3] = {p.nrm[3 * i], p.nrm[3 * i + 2], -p.nrm[3 * i + 1]};
                for (float v : g)
                    appendRaw(bin, float(tidy(v)));
            }
            accessors.push_back(json{{"bufferView", addView(at, bin.size() - at, 34962)},
                                     {"componentType", 5126}, {"count", n}, {"type", "VEC3"}});
            attrs["NORMAL"] = int(accessors.size()) - 1;
            if (p.material >= 0 && mMaterials[size_t(p.material)].image >= 0) {
                at = bin.size();
                for (float v : p.uv)
                    appendRaw(bin, v);
                accessors.push_back(json{{"bufferView", addView(at, bin.size() - at, 34962)},
                                         {"componentType", 5126}, {"count", n}, {"type", "VEC2"}});
                attrs["TEXCOORD_0"] = int(accessors.size()) - 1;
            }
            at = bin.size();
            for (uint32_t v : p.idx)
                appendRaw(bin, v);
            accessors.push_back(json{{"bufferView", addView(at, bin.size() - at, 34963)},
                                     {"componentType", 5125}, {"count", p.idx.size()}, {"type", "SCALAR"}});
            json prim{{"attributes", attrs}, {"indices", int(accessors.size()) - 1}, {"mode", 4}};
            if (p.material >= 0)
                prim["material"] = p.material;
            jp.push_back(prim);
        }
        meshes.push_back(json{{"name", name}, {"primitives", jp}});
    }

    json images = json::array(), textures = json::array(), materials = json::array();
    for (const Image& im : mImages) {
        images.push_back(json{{"uri", base + "_" + im.file + ".png"}, {"name", im.file}});
        textures.push_back(json{{"source", int(images.size()) - 1}, {"sampler", 0}});
    }
    for (const Material& m : mMaterials) {
        json pbr{{"baseColorFactor", {tidy(m.color.r), tidy(m.color.g), tidy(m.color.b), 1.0}},
                 {"metallicFactor", 0.0},
                 {"roughnessFactor", 0.9}};
        if (m.image >= 0)
            pbr["baseColorTexture"] = json{{"index", m.image}};
        json jm{{"name", m.name}, {"pbrMetallicRoughness", pbr}};
        if (m.doubleSided)
            jm["doubleSided"] = true;
        materials.push_back(jm);
    }
    json nodes = json::array(), roots = json::array();
    for (size_t i = 0; i < mNodes.size(); ++i) {
        const Node& n = mNodes[i];
        json jn{{"name", n.name}};
        if (n.mesh >= 0)
            jn["mesh"] = n.mesh;
        if (n.t.x != 0 || n.t.y != 0 || n.t.z != 0)
            jn["translation"] = {tidy(n.t.x), tidy(n.t.z), tidy(-n.t.y)};
        if (n.yaw != 0) {
            // A turn about our z is a turn about glTF's y (our z maps to its y).
            const double h = double(n.yaw) * 3.14159265358979323846 / 360.0;
            jn["rotation"] = {0.0, tidy(std::sin(h)), 0.0, tidy(std::cos(h))};
        }
        if (!n.children.empty())
            jn["children"] = n.children;
        nodes.push_back(jn);
        if (n.root)
            roots.push_back(int(i));
    }
    json doc{{"asset", {{"version", "2.0"}, {"generator", "crowdsim assetgen"}}},
             {"scene", 0},
             {"scenes", json::array({json{{"name", base}, {"nodes", roots}}})},
             {"nodes", nodes},
             {"meshes", meshes},
             {"accessors", accessors},
             {"bufferViews", views},
             {"buffers", json::array({json{{"uri", base + ".bin"}, {"byteLength", bin.size()}}})}};
    if (!materials.empty())
        doc["materials"] = materials;
    if (!images.empty()) {
        doc["images"] = images;
        doc["textures"] = textures;
        // Linear filtering with mipmaps, repeat: what a viewer should do with paintings and signs.
        doc["samplers"] = json::array({json{{"magFilter", 9729}, {"minFilter", 9987}}});
    }

    std::error_code ec;
    fs::create_directories(dir, ec);
    const fs::path d(dir);
    const std::string text = doc.dump(1) + "\n";
    if (!writeFile(d / (base + ".gltf"), text.data(), text.size(), error) ||
        !writeFile(d / (base + ".bin"), bin.data(), bin.size(), error))
        return false;
    for (const Image& im : mImages) {
        if (im.png.empty()) {
            if (error)
                *error = "could not encode " + im.file;
            return false;
        }
        if (!writeFile(d / (base + "_" + im.file + ".png"), im.png.data(), im.png.size(), error))
            return false;
    }
    return true;
}

} // namespace crowd::assetgen
