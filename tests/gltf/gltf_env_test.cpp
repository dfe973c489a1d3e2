// gltf/gltf_env: glTF 2.0 environments into EnvMesh; confinement of URIs; hostile files.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>
#include <stb_image_write.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "gltf/gltf_env.h"

using namespace crowd;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// A fresh folder under the system temp dir, removed at the end of the test.
struct TempDir {
    fs::path path;
    explicit TempDir(const std::string& name) {
        path = fs::temp_directory_path() / ("crowd_gltf_test_" + name);
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    std::string file(const std::string& rel) const { return (path / rel).string(); }
};

void writeBytes(const std::string& path, const std::vector<unsigned char>& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

void writeText(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

template <class T> void append(std::vector<unsigned char>& b, const T& v) {
    const auto* p = reinterpret_cast<const unsigned char*>(&v);
    b.insert(b.end(), p, p + sizeof(T));
}

/// A 2 m x 2 m quad in glTF's y-up frame (lying on y = 0, from x 0..2, z 0..-2) with
/// normals, uvs and 16-bit indices, as one buffer; returns the buffer bytes and fills
/// the glTF JSON (buffer uri left for the caller).
std::vector<unsigned char> quadBuffer(json& g) {
    std::vector<unsigned char> b;
    const float pos[4][3] = {{0, 0, 0}, {2, 0, 0}, {2, 0, -2}, {0, 0, -2}};
    for (auto& p : pos)
        for (float f : p)
            append(b, f);
    for (int i = 0; i < 4; ++i) {
        append(b, 0.0f), append(b, 1.0f), append(b, 0.0f);
    }
    const float uv[4][2] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
    for (auto& p : uv)
        append(b, p[0]), append(b, p[1]);
    const uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
    for (uint16_t i : idx)
        append(b, i);
    g = json{{"asset", {{"version", "2.0"}}},
             {"scene", 0},
             {"scenes", json::array({json{{"nodes", {0}}}})},
             {"nodes", json::array({json{{"name", "floor main"}, {"mesh", 0}}})},
             {"meshes", json::array({json{{"name", "quad"},
                                          {"primitives", json::array({json{
                                               {"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}},
                                               {"indices", 3}}})}}})},
             {"buffers", json::array({json{{"byteLength", b.size()}}})},
             {"bufferViews", json::array({json{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                                          json{{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 48}},
                                          json{{"buffer", 0}, {"byteOffset", 96}, {"byteLength", 32}},
                                          json{{"buffer", 0}, {"byteOffset", 128}, {"byteLength", 12}}})},
             {"accessors", json::array({json{{"bufferView", 0}, {"componentType", 5126}, {"count", 4},
                                             {"type", "VEC3"}, {"min", {0, 0, -2}}, {"max", {2, 0, 0}}},
                                        json{{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
                                        json{{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
                                        json{{"bufferView", 3}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}})}};
    return b;
}

/// Writes model.gltf + model.bin into `dir`; `edit` may change the JSON first.
template <class Edit> std::string writeQuad(const TempDir& dir, Edit edit) {
    json g;
    const auto bin = quadBuffer(g);
    g["buffers"][0]["uri"] = "model.bin";
    writeBytes(dir.file("model.bin"), bin);
    edit(g);
    writeText(dir.file("model.gltf"), g.dump());
    return dir.file("model.gltf");
}
std::string writeQuad(const TempDir& dir) {
    return writeQuad(dir, [](json&) {});
}

std::vector<unsigned char> png(int w, int h, const std::vector<unsigned char>& rgba) {
    std::vector<unsigned char> out;
    stbi_write_png_to_func(
        [](void* ctx, void* data, int size) {
            auto* o = static_cast<std::vector<unsigned char>*>(ctx);
            o->insert(o->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
        },
        &out, w, h, 4, rgba.data(), w * 4);
    return out;
}

/// A .glb holding `g` (its buffer 0 without uri) and `bin`.
std::vector<unsigned char> glb(json g, std::vector<unsigned char> bin) {
    g["buffers"][0].erase("uri");
    std::string text = g.dump();
    while (text.size() % 4)
        text += ' ';
    while (bin.size() % 4)
        bin.push_back(0);
    std::vector<unsigned char> out;
    append(out, uint32_t(0x46546C67));
    append(out, uint32_t(2));
    append(out, uint32_t(12 + 8 + text.size() + 8 + bin.size()));
    append(out, uint32_t(text.size()));
    append(out, uint32_t(0x4E4F534A));
    out.insert(out.end(), text.begin(), text.end());
    append(out, uint32_t(bin.size()));
    append(out, uint32_t(0x004E4942));
    out.insert(out.end(), bin.begin(), bin.end());
    return out;
}

std::string base64(const std::vector<unsigned char>& in) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        const uint32_t v = (uint32_t(in[i]) << 16) | (uint32_t(in[i + 1]) << 8) | in[i + 2];
        for (int s = 18; s >= 0; s -= 6)
            out += k[(v >> s) & 63];
    }
    if (i + 1 == in.size()) {
        const uint32_t v = uint32_t(in[i]) << 16;
        out += k[(v >> 18) & 63], out += k[(v >> 12) & 63], out += "==";
    } else if (i + 2 == in.size()) {
        const uint32_t v = (uint32_t(in[i]) << 16) | (uint32_t(in[i + 1]) << 8);
        out += k[(v >> 18) & 63], out += k[(v >> 12) & 63], out += k[(v >> 6) & 63], out += '=';
    }
    return out;
}

/// Loads and expects failure whose message names the file and contains `needle`.
void expectError(const std::string& path, const std::string& needle, const gltf::GltfLimits& lim = {}) {
    const gltf::GltfLoad r = gltf::loadGltfEnv(path, "env.gltf", lim);
    INFO(needle);
    INFO(r.error);
    CHECK_FALSE(r.ok);
    CHECK(r.error.rfind("env.gltf: ", 0) == 0);
    CHECK(r.error.find(needle) != std::string::npos);
    CHECK(r.mesh.primitives.empty());
}

void checkQuadZUp(const sim::EnvMesh& m) {
    REQUIRE(m.primitives.size() == 1);
    const sim::EnvPrimitive& p = m.primitives[0];
    REQUIRE(p.positions.size() == 12);
    // glTF (2, 0, -2) is 2 m east and 2 m north on the floor: (2, 2, 0).
    CHECK(p.positions[6] == doctest::Approx(2));
    CHECK(p.positions[7] == doctest::Approx(2));
    CHECK(p.positions[8] == doctest::Approx(0));
    // glTF's +y normal is our +z.
    REQUIRE(p.normals.size() == 12);
    CHECK(p.normals[2] == doctest::Approx(1));
    CHECK(p.indices == std::vector<uint32_t>{0, 1, 2, 0, 2, 3});
    CHECK(p.walkable);
    CHECK(p.node == "floor main");
}

} // namespace

TEST_SUITE("gltf") {

TEST_CASE("a .gltf with an external .bin loads into the simulation's z-up frame") {
    TempDir dir("basic");
    const gltf::GltfLoad r = gltf::loadGltfEnv(writeQuad(dir), "env.gltf");
    INFO(r.error);
    REQUIRE(r.ok);
    CHECK(r.mesh.sourcePath == "env.gltf");
    checkQuadZUp(r.mesh);
    CHECK(r.mesh.primitives[0].material == -1);
    CHECK(r.mesh.primitives[0].uvs.empty()); // no texture, no uvs
}

TEST_CASE("the same model as .glb and with a data: URI buffer gives the same mesh") {
    TempDir dir("glb");
    json g;
    const auto bin = quadBuffer(g);
    writeBytes(dir.file("model.glb"), glb(g, bin));
    const gltf::GltfLoad a = gltf::loadGltfEnv(dir.file("model.glb"), "env.gltf");
    INFO(a.error);
    REQUIRE(a.ok);
    checkQuadZUp(a.mesh);

    g["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(bin);
    writeText(dir.file("inline.gltf"), g.dump());
    const gltf::GltfLoad b = gltf::loadGltfEnv(dir.file("inline.gltf"), "env.gltf");
    INFO(b.error);
    REQUIRE(b.ok);
    CHECK(b.mesh.primitives[0].positions == a.mesh.primitives[0].positions);
}

TEST_CASE("node transforms compose down the hierarchy; a mirror flips the winding") {
    TempDir dir("nodes");
    const std::string path = writeQuad(dir, [](json& g) {
        // parent: 10 m along glTF x, turned 90° about glTF y; child: scaled 2x, named "table".
        g["scenes"][0]["nodes"] = {1};
        g["nodes"][0] = json{{"name", "table"}, {"mesh", 0}, {"scale", {2, 1, 2}}};
        const double s = std::sqrt(0.5);
        g["nodes"].push_back(json{{"name", "room"}, {"translation", {10, 0, 0}},
                                  {"rotation", {0, s, 0, s}}, {"children", {0}}});
        g["nodes"].push_back(json{{"name", "mirror"}, {"mesh", 0}, {"scale", {-1, 1, 1}}});
        g["scenes"][0]["nodes"].push_back(2);
    });
    const gltf::GltfLoad r = gltf::loadGltfEnv(path, "env.gltf");
    INFO(r.error);
    REQUIRE(r.ok);
    REQUIRE(r.mesh.primitives.size() == 2);
    const auto& p = r.mesh.primitives[0].positions;
    // Vertex 1, glTF (2,0,0): scaled (4,0,0); rotated +90° about y: (0,0,-4); moved (10,0,-4);
    // z-up: (10, 4, 0).
    CHECK(p[3] == doctest::Approx(10));
    CHECK(p[4] == doctest::Approx(4));
    CHECK(p[5] == doctest::Approx(0).epsilon(1e-5));
    CHECK(r.mesh.primitives[0].node == "table");
    CHECK_FALSE(r.mesh.primitives[0].walkable); // neither "table" nor "quad" starts with floor
    CHECK(r.mesh.primitives[1].indices == std::vector<uint32_t>{0, 2, 1, 0, 3, 2});
    CHECK(r.mesh.primitives[1].normals[2] == doctest::Approx(1));
}

TEST_CASE("materials keep the base colour factor and the base-colour texture") {
    TempDir dir("material");
    const std::vector<unsigned char> rgba = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 9, 9, 9, 128};
    writeBytes(dir.file("tex.png"), png(2, 2, rgba));
    const std::string path = writeQuad(dir, [](json& g) {
        g["images"] = json::array({json{{"uri", "tex.png"}}});
        g["textures"] = json::array({json{{"source", 0}}});
        g["materials"] = json::array(
            {json{{"name", "canvas"},
                  {"doubleSided", true},
                  {"pbrMetallicRoughness",
                   {{"baseColorFactor", {0.5, 0.25, 1, 1}}, {"baseColorTexture", {{"index", 0}}}}}}});
        g["meshes"][0]["primitives"][0]["material"] = 0;
    });
    const gltf::GltfLoad r = gltf::loadGltfEnv(path, "env.gltf");
    INFO(r.error);
    REQUIRE(r.ok);
    REQUIRE(r.mesh.materials.size() == 1);
    const sim::EnvMaterial& m = r.mesh.materials[0];
    CHECK(m.name == "canvas");
    CHECK(m.doubleSided);
    CHECK(m.baseColor[0] == doctest::Approx(0.5));
    CHECK(m.baseColor[1] == doctest::Approx(0.25));
    REQUIRE(m.texture == 0);
    REQUIRE(r.mesh.textures.size() == 1);
    CHECK(r.mesh.textures[0].width == 2);
    CHECK(r.mesh.textures[0].height == 2);
    CHECK(r.mesh.textures[0].rgba == rgba); // rows from the top, as written
    CHECK(r.mesh.primitives[0].uvs.size() == 8);
    CHECK(r.mesh.primitives[0].material == 0);
}

TEST_CASE("URIs are confined to the glTF file's folder") {
    TempDir dir("confine");
    fs::create_directories(dir.path / "env");
    fs::create_directories(dir.path / "env" / "sub");
    json g;
    const auto bin = quadBuffer(g);
    writeBytes(dir.file("secret.bin"), bin); // outside env/
    writeBytes(dir.file("env/sub/model.bin"), bin);
    const std::string path = dir.file("env/model.gltf");
    auto with = [&](const std::string& uri) {
        json h = g;
        h["buffers"][0]["uri"] = uri;
        writeText(path, h.dump());
        return path;
    };
    // Inside, even through a folder and back: fine.
    {
        const gltf::GltfLoad ok = gltf::loadGltfEnv(with("sub/../sub/model.bin"), "env.gltf");
        INFO(ok.error);
        CHECK(ok.ok);
    }
    expectError(with("../secret.bin"), "leaves the glTF file's folder");
    expectError(with("sub/../../secret.bin"), "leaves the glTF file's folder");
    expectError(with("%2e%2e/secret.bin"), "leaves the glTF file's folder");
    expectError(with(dir.file("secret.bin")), "absolute path");
    expectError(with("http://example.com/model.bin"), "scheme");
    expectError(with("file:///etc/passwd"), "scheme");
    expectError(with("sub\\model.bin"), "backslash");
    expectError(with("missing.bin"), "not found");
    fs::create_symlink(dir.path / "secret.bin", dir.path / "env" / "link.bin");
    expectError(with("link.bin"), "outside the glTF file's folder");
    // Images are vetted the same way.
    writeBytes(dir.file("env/sub/model.bin"), bin);
    json h = g;
    h["buffers"][0]["uri"] = "sub/model.bin";
    h["images"] = json::array({json{{"uri", "../secret.png"}}});
    writeText(path, h.dump());
    expectError(path, "leaves the glTF file's folder");
}

TEST_CASE("bad, truncated and hostile files are clear errors") {
    TempDir dir("hostile");
    expectError(dir.file("nothing.gltf"), "not found");
    writeText(dir.file("empty.gltf"), "");
    expectError(dir.file("empty.gltf"), "empty");
    writeText(dir.file("garbage.gltf"), "{\"asset\": [1, 2");
    expectError(dir.file("garbage.gltf"), "not a valid glTF");
    writeText(dir.file("deep.gltf"), std::string(100000, '[') + std::string(100000, ']'));
    expectError(dir.file("deep.gltf"), "not a valid glTF");

    // A .bin shorter than its byteLength.
    {
        const std::string p = writeQuad(dir);
        std::vector<unsigned char> half(70, 0);
        writeBytes(dir.file("model.bin"), half);
        expectError(p, "not a valid glTF");
    }
    // A truncated .glb.
    {
        json g;
        auto bytes = glb(g, quadBuffer(g));
        bytes.resize(bytes.size() / 2);
        writeBytes(dir.file("cut.glb"), bytes);
        expectError(dir.file("cut.glb"), "not a valid .glb");
    }
    // Accessors that reach past their views, indices past the vertices, bad types.
    expectError(writeQuad(dir, [](json& g) { g["accessors"][0]["count"] = 4000000000u; }),
                "do not fit");
    expectError(writeQuad(dir, [](json& g) { g["bufferViews"][0]["byteLength"] = 100000; }),
                "runs past the end");
    expectError(writeQuad(dir, [](json& g) { g["bufferViews"][3]["byteOffset"] = 96; }),
                "is 16256, past the 4 vertices");
    expectError(writeQuad(dir, [](json& g) { g["accessors"][0]["componentType"] = 5123; }),
                "POSITION must be VEC3 of FLOAT");
    expectError(writeQuad(dir, [](json& g) { g["meshes"][0]["primitives"][0]["attributes"].erase("POSITION"); }),
                "no POSITION");
    expectError(writeQuad(dir, [](json& g) { g["accessors"][0]["bufferView"] = 17; }),
                "no valid bufferView");
    expectError(writeQuad(dir, [](json& g) { g["nodes"][0]["mesh"] = 5; }), "does not exist");
    // A node cycle, and a hierarchy deeper than allowed.
    expectError(writeQuad(dir, [](json& g) { g["nodes"][0]["children"] = {0}; }), "reached twice");
    {
        gltf::GltfLimits lim;
        lim.maxNodeDepth = 3;
        expectError(writeQuad(dir, [](json& g) {
                        for (int i = 1; i <= 5; ++i)
                            g["nodes"].push_back(json{{"children", {i - 1}}});
                        g["scenes"][0]["nodes"] = {5};
                    }),
                    "deeper than 3", lim);
    }
    expectError(writeQuad(dir, [](json& g) { g["nodes"][0]["scale"] = {0, 0, 0}; }), "degenerate");
    expectError(writeQuad(dir, [](json& g) { g["extensionsRequired"] = {"KHR_draco_mesh_compression"}; g["extensionsUsed"] = {"KHR_draco_mesh_compression"}; }),
                "KHR_draco_mesh_compression");
    // An image that is not an image, and one larger than the limit.
    {
        writeText(dir.file("fake.png"), "not a png at all");
        auto textured = [](json& g) {
            g["images"] = json::array({json{{"uri", "fake.png"}}});
            g["textures"] = json::array({json{{"source", 0}}});
            g["materials"] = json::array({json{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
            g["meshes"][0]["primitives"][0]["material"] = 0;
        };
        expectError(writeQuad(dir, textured), "image 0");
        writeBytes(dir.file("fake.png"), png(4, 4, std::vector<unsigned char>(64, 200)));
        gltf::GltfLimits lim;
        lim.maxTextureSide = 2;
        expectError(writeQuad(dir, textured), "4x4 px", lim);
        const gltf::GltfLoad ok = gltf::loadGltfEnv(writeQuad(dir, textured), "env.gltf");
        INFO(ok.error);
        CHECK(ok.ok);
    }
    // Size limits: the file itself, the files it names, and the triangle count.
    {
        gltf::GltfLimits lim;
        lim.maxFileBytes = 100;
        expectError(writeQuad(dir), "more than the limit", lim);
        lim = {};
        lim.maxTriangles = 1;
        expectError(writeQuad(dir), "more than 1 triangles", lim);
    }
}

} // TEST_SUITE

TEST_SUITE("gltf") {

TEST_CASE("damaged .glb files (bytes flipped, cut anywhere) load or fail cleanly, never crash") {
    TempDir dir("mutate");
    json g;
    auto bin = quadBuffer(g);
    const auto texture = png(2, 2, std::vector<unsigned char>(16, 128));
    // The texture as a second bufferView, referenced by an image.
    while (bin.size() % 4)
        bin.push_back(0);
    const size_t at = bin.size();
    bin.insert(bin.end(), texture.begin(), texture.end());
    g["buffers"][0]["byteLength"] = bin.size();
    g["bufferViews"].push_back(json{{"buffer", 0}, {"byteOffset", at}, {"byteLength", texture.size()}});
    g["images"] = json::array({json{{"bufferView", 4}, {"mimeType", "image/png"}}});
    g["textures"] = json::array({json{{"source", 0}}});
    g["materials"] = json::array({json{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    g["meshes"][0]["primitives"][0]["material"] = 0;
    const std::vector<unsigned char> good = glb(g, bin);
    const std::string path = dir.file("m.glb");
    writeBytes(path, good);
    {
        const gltf::GltfLoad r = gltf::loadGltfEnv(path, "m.glb");
        INFO(r.error);
        REQUIRE(r.ok);
        REQUIRE(r.mesh.textures.size() == 1);
    }
    uint64_t state = 12345;
    auto next = [&] { return (state = state * 6364136223846793005ull + 1442695040888963407ull) >> 33; };
    int failed = 0, loaded = 0;
    for (int i = 0; i < 300; ++i) {
        std::vector<unsigned char> bad = good;
        if (i % 3 == 0) {
            bad.resize(next() % bad.size());
        } else {
            for (int k = 0; k < 1 + i % 4; ++k)
                bad[next() % bad.size()] ^= static_cast<unsigned char>(1u << (next() % 8));
        }
        writeBytes(path, bad);
        const gltf::GltfLoad r = gltf::loadGltfEnv(path, "m.glb");
        if (r.ok) {
            ++loaded;
            for (const sim::EnvPrimitive& p : r.mesh.primitives)
                for (uint32_t ix : p.indices)
                    REQUIRE(ix < p.positions.size() / 3);
        } else {
            ++failed;
            CHECK(r.error.rfind("m.glb: ", 0) == 0);
            CHECK(r.mesh.primitives.empty());
        }
    }
    MESSAGE("damaged files: " << failed << " refused, " << loaded << " still loaded");
    CHECK(failed > 100);
}

} // TEST_SUITE

// ---------------------------------------------------------------------------------------
// Scenarios with a glTF environment, and the navmesh built from it.

#include "tests/support.h"
#include "sim/nav/navmesh.h"

namespace {

/// One mesh of a test environment: positions in the simulation frame (z up), converted
/// to glTF's y-up on writing, so the test reads in the frame it checks.
struct Part {
    std::string name;
    std::vector<float> zUp; // x, y, z per vertex
    std::vector<uint32_t> indices;
};

/// An axis-aligned box in the simulation frame, faces outward.
Part box(const std::string& name, float x0, float y0, float z0, float x1, float y1, float z1) {
    Part p{name, {}, {}};
    for (int i = 0; i < 8; ++i)
        p.zUp.insert(p.zUp.end(), {(i & 1) ? x1 : x0, (i & 2) ? y1 : y0, (i & 4) ? z1 : z0});
    p.indices = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
                 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
    return p;
}

Part floorQuad(float x0, float y0, float x1, float y1) {
    return {"floor", {x0, y0, 0, x1, y0, 0, x1, y1, 0, x0, y1, 0}, {0, 1, 2, 0, 2, 3}};
}

/// Writes a .gltf with one embedded buffer holding every part, one node per part.
void writeEnv(const std::string& path, const std::vector<Part>& parts) {
    std::vector<unsigned char> bin;
    json g{{"asset", {{"version", "2.0"}}}, {"scene", 0}, {"scenes", json::array({json{{"nodes", json::array()}}})},
           {"nodes", json::array()}, {"meshes", json::array()}, {"accessors", json::array()},
           {"bufferViews", json::array()}};
    for (const Part& p : parts) {
        const size_t posAt = bin.size();
        for (size_t i = 0; i + 2 < p.zUp.size(); i += 3)
            append(bin, p.zUp[i]), append(bin, p.zUp[i + 2]), append(bin, -p.zUp[i + 1]);
        const size_t idxAt = bin.size();
        for (uint32_t i : p.indices)
            append(bin, i);
        const int view = int(g["bufferViews"].size());
        g["bufferViews"].push_back(json{{"buffer", 0}, {"byteOffset", posAt}, {"byteLength", idxAt - posAt}});
        g["bufferViews"].push_back(json{{"buffer", 0}, {"byteOffset", idxAt}, {"byteLength", bin.size() - idxAt}});
        const int acc = int(g["accessors"].size());
        g["accessors"].push_back(json{{"bufferView", view}, {"componentType", 5126}, {"count", p.zUp.size() / 3}, {"type", "VEC3"}});
        g["accessors"].push_back(json{{"bufferView", view + 1}, {"componentType", 5125}, {"count", p.indices.size()}, {"type", "SCALAR"}});
        const int mesh = int(g["meshes"].size());
        g["meshes"].push_back(json{{"primitives", json::array({json{{"attributes", {{"POSITION", acc}}}, {"indices", acc + 1}}})}});
        g["scenes"][0]["nodes"].push_back(g["nodes"].size());
        g["nodes"].push_back(json{{"name", p.name}, {"mesh", mesh}});
    }
    g["buffers"] = json::array({json{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    writeText(path, g.dump());
}

const char* kRoomScenario = R"({
  "version": 1, "name": "glTF room",
  "environment": {
    "bounds": {"min": [0, 0], "max": [20, 10]},
    "gltf": "env/room.gltf",
    "locations": [{"name": "a", "position": [3, 2]}, {"name": "b", "position": [17, 2]}]
  }
})";

} // namespace

TEST_SUITE("gltf") {

TEST_CASE("environment.gltf loads with the scenario, round-trips, and is all-or-nothing") {
    TempDir dir("scenario");
    fs::create_directories(dir.path / "env");
    writeEnv(dir.file("env/room.gltf"), {floorQuad(0, 0, 20, 10)});
    writeText(dir.file("room.json"), kRoomScenario);
    sim::ScenarioLoad r = sim::loadScenarioFile(dir.file("room.json"));
    INFO((r.errors.empty() ? "" : r.errors[0].text()));
    REQUIRE(r.ok);
    CHECK(r.scenario.environmentGltf == "env/room.gltf");
    REQUIRE(r.scenario.envMesh);
    CHECK(r.scenario.envMesh->sourcePath == "env/room.gltf");
    CHECK(r.scenario.envMesh->primitives.size() == 1);
    const std::string text = sim::scenarioToJson(r.scenario);
    CHECK(text.find("\"gltf\": \"env/room.gltf\"") != std::string::npos);
    sim::ScenarioLoad back = sim::loadScenarioText(text, dir.file("copy.json"));
    REQUIRE(back.ok);
    CHECK(back.scenario.environmentGltf == "env/room.gltf");
    CHECK(sim::scenarioToJson(back.scenario) == text);

    // A broken glTF: one error at /environment/gltf naming both files; nothing loaded.
    writeText(dir.file("env/room.gltf"), "{ not json");
    r = sim::loadScenarioFile(dir.file("room.json"));
    CHECK_FALSE(r.ok);
    REQUIRE(r.errors.size() == 1);
    CHECK(r.errors[0].file == dir.file("room.json"));
    CHECK(r.errors[0].pointer == "/environment/gltf");
    CHECK(r.errors[0].message.find("env/room.gltf: not a valid glTF") != std::string::npos);
    CHECK_FALSE(r.scenario.envMesh);
    // No floor in it.
    writeEnv(dir.file("env/room.gltf"), {box("pillar", 9, 4, 0, 11, 6, 2)});
    r = sim::loadScenarioFile(dir.file("room.json"));
    REQUIRE(r.errors.size() == 1);
    CHECK(r.errors[0].message.find("no walkable triangles") != std::string::npos);
    // Paths that are not relative.
    for (const char* bad : {"/etc/room.gltf", "http://host/room.gltf", "C:room.gltf"}) {
        json j = json::parse(kRoomScenario);
        j["environment"]["gltf"] = bad;
        r = sim::loadScenarioText(j.dump(), dir.file("room.json"));
        REQUIRE(r.errors.size() == 1);
        CHECK(r.errors[0].pointer == "/environment/gltf");
        CHECK(r.errors[0].message.find("relative to the scenario file's folder") != std::string::npos);
    }
}

TEST_CASE("the navmesh comes from the glTF floor, and its walls block paths") {
    TempDir dir("navmesh");
    fs::create_directories(dir.path / "env");
    // A 20 x 10 m floor with a 2 m tall wall across x 9..11 from the south edge to y = 7:
    // the only way from a to b is round its north end. The scenario lists no walls.
    writeEnv(dir.file("env/room.gltf"),
             {floorQuad(0, 0, 20, 10), box("partition", 9.8f, 0, 0, 10.2f, 7, 2.5f),
              box("table", 4, 6, 0.7f, 6, 8, 0.75f)});
    writeText(dir.file("room.json"), kRoomScenario);
    sim::ScenarioLoad r = sim::loadScenarioFile(dir.file("room.json"));
    INFO((r.errors.empty() ? "" : r.errors[0].text()));
    REQUIRE(r.ok);
    std::string err;
    auto nav = sim::NavMesh::build(r.scenario, 0.25f, &err);
    INFO(err);
    REQUIRE(nav);
    MESSAGE("navmesh from glTF: " << nav->info().polygons << " polygons in " << nav->info().buildMs << " ms");
    std::vector<sim::Vec2> path;
    REQUIRE(nav->findPath({3, 2}, {17, 2}, path));
    float northmost = 0;
    sim::Vec2 prev{3, 2};
    for (sim::Vec2 p : path) {
        northmost = std::max(northmost, p.y);
        // No leg crosses the partition's footprint (x 9.8..10.2, y 0..7).
        if ((prev.x - 10) * (p.x - 10) < 0) {
            const float t = (10 - prev.x) / (p.x - prev.x);
            CHECK(prev.y + t * (p.y - prev.y) > 7.2f);
        }
        prev = p;
    }
    CHECK(northmost > 7.2f);
    // The floor under the partition and under the table (0.7 m clearance) is not walkable.
    sim::Vec2 q;
    // Half the partition (0.2 m) plus the mesh's erosion (0.15 m for 0.25 m bodies).
    CHECK((!nav->nearestPoint({10, 3}, &q) || std::fabs(q.x - 10) > 0.3f));
    CHECK((!nav->nearestPoint({5, 7}, &q) || std::hypot(q.x - 5, q.y - 7) > 0.9f));
    // Open floor is.
    REQUIRE(nav->nearestPoint({15, 5}, &q));
    CHECK(std::hypot(q.x - 15, q.y - 5) < 0.01f);
}

} // TEST_SUITE

// ---------------------------------------------------------------------------------------
// Hostile input, case by case: every way a URI can be spelled to leave the folder, special
// files where a buffer is expected, lengths that are huge or negative, files cut short.

namespace {

/// The folder layout the hostile cases share: env/ holds the glTF file; secret.bin, a
/// valid buffer, sits outside it, so a load that succeeds through an escape is caught by
/// its result, not only by its message.
struct Escape {
    TempDir dir{"escape"};
    json g;
    std::string path;
    Escape() {
        fs::create_directories(dir.path / "env" / "sub");
        const auto bin = quadBuffer(g);
        writeBytes(dir.file("secret.bin"), bin);
        writeBytes(dir.file("env/model.bin"), bin);
        path = dir.file("env/model.gltf");
    }
    /// Loads the model with buffer 0's URI set to `uri`.
    gltf::GltfLoad load(const std::string& uri) {
        json h = g;
        h["buffers"][0]["uri"] = uri;
        writeText(path, h.dump());
        return gltf::loadGltfEnv(path, "env.gltf");
    }
};

void expectRefused(const gltf::GltfLoad& r, const std::string& uri) {
    INFO("uri: " << uri);
    INFO("error: " << r.error);
    CHECK_FALSE(r.ok);
    CHECK(r.error.rfind("env.gltf: ", 0) == 0);
    CHECK(r.mesh.primitives.empty());
}

} // namespace

TEST_SUITE("gltf") {

TEST_CASE("no spelling of a URI reaches a file outside the glTF file's folder") {
    Escape e;
    {
        const gltf::GltfLoad ok = e.load("model.bin");
        INFO(ok.error);
        REQUIRE(ok.ok); // the same layout with a plain URI loads
    }
    const char* escapes[] = {
        "../secret.bin", "./../secret.bin", "sub/../../secret.bin", "sub//../../secret.bin",
        "sub/./../.././secret.bin", "%2e%2e/secret.bin", "%2E%2E/secret.bin", ".%2e/secret.bin",
        "%2e./secret.bin", "%2e%2e%2fsecret.bin", "%2E%2E%2Fsecret.bin", "sub%2f..%2f..%2fsecret.bin",
        "%2e%2e%5csecret.bin", "..%5csecret.bin", "..\\secret.bin", "%252e%252e/secret.bin",
        "%c0%ae%c0%ae/secret.bin", "%e0%80%ae%e0%80%ae/secret.bin", "..%00/secret.bin",
        "model.bin%00../../secret.bin", "%2fsecret.bin", "/secret.bin", "//secret.bin",
        "\\\\server\\share\\secret.bin", "C:/secret.bin", "c:secret.bin", "file:../secret.bin",
        "file:///secret.bin", "http://localhost/secret.bin", "HTTP://localhost/secret.bin",
        "ftp://x/secret.bin", "~/secret.bin", "$HOME/secret.bin", "${HOME}/secret.bin",
        "`cat secret.bin`", "../env/../secret.bin", "sub/../../env/../secret.bin",
        "../secret.bin?x=1", "../secret.bin#frag", "..", ".", "sub", "sub/", "",
    };
    int refused = 0;
    for (const char* uri : escapes) {
        const gltf::GltfLoad r = e.load(uri);
        expectRefused(r, uri);
        refused += !r.ok;
    }
    MESSAGE(refused << " of " << std::size(escapes) << " URIs refused");
    // An absolute path that happens to point inside the folder is refused too: a scene
    // must not depend on where it was unpacked.
    expectRefused(e.load(e.dir.file("env/model.bin")), "absolute inside");
}

TEST_CASE("links and special files are refused without blocking or reading them") {
    Escape e;
    const fs::path env = e.dir.path / "env";
    // A link to a folder outside, and a chain of links that ends outside.
    fs::create_directory_symlink(e.dir.path, env / "up");
    expectRefused(e.load("up/secret.bin"), "folder link");
    fs::create_symlink(e.dir.path / "secret.bin", env / "hop2.bin");
    fs::create_symlink(env / "hop2.bin", env / "hop1.bin");
    expectRefused(e.load("hop1.bin"), "link chain");
    // A link with a relative target that climbs out.
    fs::create_symlink("../secret.bin", env / "rel.bin");
    expectRefused(e.load("rel.bin"), "relative link");
    // Links to devices and process files.
    fs::create_symlink("/dev/zero", env / "zero.bin");
    expectRefused(e.load("zero.bin"), "/dev/zero");
    fs::create_symlink("/proc/self/mem", env / "mem.bin");
    expectRefused(e.load("mem.bin"), "/proc/self/mem");
    // A dangling link and a loop of links.
    fs::create_symlink(env / "nowhere.bin", env / "dangling.bin");
    expectRefused(e.load("dangling.bin"), "dangling");
    fs::create_symlink(env / "loopb.bin", env / "loopa.bin");
    fs::create_symlink(env / "loopa.bin", env / "loopb.bin");
    expectRefused(e.load("loopa.bin"), "loop");
    // A FIFO: opening it for reading would wait for a writer forever.
    REQUIRE(mkfifo((env / "pipe.bin").c_str(), 0600) == 0);
    expectRefused(e.load("pipe.bin"), "fifo");
    // A folder where a file is expected.
    expectRefused(e.load("sub"), "folder");
    // The glTF file itself as a FIFO, a folder, a link to /dev/zero.
    REQUIRE(mkfifo((env / "pipe.gltf").c_str(), 0600) == 0);
    CHECK_FALSE(gltf::loadGltfEnv((env / "pipe.gltf").string()).ok);
    CHECK_FALSE(gltf::loadGltfEnv((env / "sub").string()).ok);
    fs::create_symlink("/dev/zero", env / "zero.gltf");
    CHECK_FALSE(gltf::loadGltfEnv((env / "zero.gltf").string()).ok);
    // A link that stays inside the folder is fine: people keep shared textures that way.
    fs::create_symlink(env / "model.bin", env / "sub" / "same.bin");
    const gltf::GltfLoad ok = e.load("sub/same.bin");
    INFO(ok.error);
    CHECK(ok.ok);
    // An unreadable file (root reads everything, so only checked as another user).
    if (geteuid() != 0) {
        writeBytes(e.dir.file("env/locked.bin"), std::vector<unsigned char>(140, 0));
        fs::permissions(env / "locked.bin", fs::perms::none);
        expectRefused(e.load("locked.bin"), "unreadable");
    }
}

TEST_CASE("huge, negative and inconsistent lengths are errors, never reads out of bounds") {
    TempDir dir("lengths");
    using Edit = std::function<void(json&)>;
    const std::pair<const char*, Edit> cases[] = {
        {"buffer byteLength -1", [](json& g) { g["buffers"][0]["byteLength"] = -1; }},
        {"buffer byteLength 0", [](json& g) { g["buffers"][0]["byteLength"] = 0; }},
        {"buffer byteLength 2^64-1", [](json& g) { g["buffers"][0]["byteLength"] = UINT64_MAX; }},
        {"buffer byteLength 1e300", [](json& g) { g["buffers"][0]["byteLength"] = 1e300; }},
        {"view byteLength -48", [](json& g) { g["bufferViews"][0]["byteLength"] = -48; }},
        {"view byteOffset -4", [](json& g) { g["bufferViews"][0]["byteOffset"] = -4; }},
        {"view byteOffset 2^63", [](json& g) { g["bufferViews"][0]["byteOffset"] = uint64_t(1) << 63; }},
        {"view byteOffset+length wraps", [](json& g) { g["bufferViews"][3]["byteOffset"] = UINT64_MAX - 4; }},
        {"view byteStride -12", [](json& g) { g["bufferViews"][0]["byteStride"] = -12; }},
        {"view byteStride 2^31", [](json& g) { g["bufferViews"][0]["byteStride"] = uint64_t(1) << 31; }},
        {"view buffer -1", [](json& g) { g["bufferViews"][0]["buffer"] = -1; }},
        {"accessor count -1", [](json& g) { g["accessors"][0]["count"] = -1; }},
        {"accessor count 2^62", [](json& g) { g["accessors"][3]["count"] = uint64_t(1) << 62; }},
        {"accessor byteOffset -12", [](json& g) { g["accessors"][0]["byteOffset"] = -12; }},
        {"accessor byteOffset 2^40", [](json& g) { g["accessors"][0]["byteOffset"] = uint64_t(1) << 40; }},
        {"accessor bufferView -1", [](json& g) { g["accessors"][0]["bufferView"] = -1; }},
        {"indices accessor -1", [](json& g) { g["meshes"][0]["primitives"][0]["indices"] = -1; }},
        {"POSITION accessor 2^31", [](json& g) { g["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = uint64_t(1) << 31; }},
        {"node mesh -1", [](json& g) { g["nodes"][0]["mesh"] = -1; }},
        {"scene node -7", [](json& g) { g["scenes"][0]["nodes"] = {-7}; }},
        {"scene -1", [](json& g) { g["scene"] = -1; }},
        {"scene 9", [](json& g) { g["scene"] = 9; }},
        {"sparse accessor", [](json& g) { g["accessors"][0]["sparse"] = {{"count", 1u << 30}, {"indices", {{"bufferView", 3}, {"componentType", 5123}}}, {"values", {{"bufferView", 0}}}}; }},
        {"matrix of NaN", [](json& g) { g["nodes"][0]["matrix"] = json::array({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}); g["nodes"][0]["matrix"][12] = nullptr; }},
        {"translation 1e39", [](json& g) { g["nodes"][0]["translation"] = {1e39, 0, 0}; }},
    };
    // tinygltf reads a negative value of an optional unsigned field as absent: these
    // load as if the field were missing, which gives the quad as written.
    const std::set<std::string> readAsAbsent = {"view byteOffset -4", "view byteStride -12",
                                                "accessor byteOffset -12", "scene -1"};
    int refused = 0;
    for (const auto& [what, edit] : cases) {
        const gltf::GltfLoad r = gltf::loadGltfEnv(writeQuad(dir, edit), "env.gltf");
        INFO(what);
        CHECK(r.ok == (readAsAbsent.count(what) == 1));
        INFO(r.error);
        if (r.ok) {
            // Loaded: then every index is within the vertices and every position finite.
            for (const sim::EnvPrimitive& p : r.mesh.primitives) {
                for (uint32_t ix : p.indices)
                    REQUIRE(ix < p.positions.size() / 3);
                for (float f : p.positions)
                    REQUIRE(std::isfinite(f));
            }
        } else {
            ++refused;
            CHECK(r.error.rfind("env.gltf: ", 0) == 0);
            CHECK(r.mesh.primitives.empty());
        }
    }
    MESSAGE(refused << " of " << std::size(cases) << " refused, the rest read as written");
}

TEST_CASE("a .glb whose header or chunk lengths lie is refused") {
    TempDir dir("glblen");
    json g;
    const std::vector<unsigned char> good = glb(g, quadBuffer(g));
    const std::string path = dir.file("m.glb");
    auto setU32 = [](std::vector<unsigned char>& b, size_t at, uint32_t v) { std::memcpy(&b[at], &v, 4); };
    uint32_t jsonLen;
    std::memcpy(&jsonLen, &good[12], 4);
    const size_t binAt = 20 + jsonLen;
    const std::pair<const char*, std::function<void(std::vector<unsigned char>&)>> cases[] = {
        {"total length 0xffffffff", [&](auto& b) { setU32(b, 8, 0xffffffffu); }},
        {"total length 0", [&](auto& b) { setU32(b, 8, 0); }},
        {"total length 11", [&](auto& b) { setU32(b, 8, 11); }},
        {"total length one short", [&](auto& b) { setU32(b, 8, uint32_t(b.size() - 1)); }},
        {"total length one long", [&](auto& b) { setU32(b, 8, uint32_t(b.size() + 1)); }},
        {"version 1", [&](auto& b) { setU32(b, 4, 1); }},
        {"version 0xffffffff", [&](auto& b) { setU32(b, 4, 0xffffffffu); }},
        {"JSON chunk length 0xffffffff", [&](auto& b) { setU32(b, 12, 0xffffffffu); }},
        {"JSON chunk length 0x80000000", [&](auto& b) { setU32(b, 12, 0x80000000u); }},
        {"JSON chunk length 0", [&](auto& b) { setU32(b, 12, 0); }},
        {"JSON chunk length +4", [&](auto& b) { setU32(b, 12, jsonLen + 4); }},
        {"JSON chunk type BIN", [&](auto& b) { setU32(b, 16, 0x004E4942); }},
        {"BIN chunk length 0xffffffff", [&](auto& b) { setU32(b, binAt, 0xffffffffu); }},
        {"BIN chunk length 0xfffffff0", [&](auto& b) { setU32(b, binAt, 0xfffffff0u); }},
        {"BIN chunk length 0", [&](auto& b) { setU32(b, binAt, 0); }},
        {"BIN chunk length -8", [&](auto& b) { setU32(b, binAt, uint32_t(-8)); }},
        {"BIN chunk type unknown", [&](auto& b) { setU32(b, binAt + 4, 0x12345678); }},
        {"header only", [&](auto& b) { b.resize(12); }},
        {"header cut", [&](auto& b) { b.resize(7); }},
        {"magic only", [&](auto& b) { b.resize(4); }},
        {"BIN chunk header cut", [&](auto& b) { b.resize(binAt + 5); }},
    };
    for (const auto& [what, edit] : cases) {
        std::vector<unsigned char> bad = good;
        edit(bad);
        writeBytes(path, bad);
        const gltf::GltfLoad r = gltf::loadGltfEnv(path, "m.glb");
        INFO(what);
        INFO(r.error);
        CHECK_FALSE(r.ok);
        CHECK(r.error.rfind("m.glb: not a valid .glb: ", 0) == 0);
        CHECK(r.mesh.primitives.empty());
    }
}

TEST_CASE("files cut at any byte are errors: the .gltf, its .bin, its image") {
    TempDir dir("cut");
    const std::string path = writeQuad(dir, [](json& g) {
        g["images"] = json::array({json{{"uri", "t.png"}}});
        g["textures"] = json::array({json{{"source", 0}}});
        g["materials"] = json::array({json{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
        g["meshes"][0]["primitives"][0]["material"] = 0;
    });
    const std::vector<unsigned char> image = png(4, 4, std::vector<unsigned char>(64, 90));
    writeBytes(dir.file("t.png"), image);
    std::string text;
    {
        std::ifstream in(path, std::ios::binary);
        text.assign(std::istreambuf_iterator<char>(in), {});
    }
    {
        const gltf::GltfLoad ok = gltf::loadGltfEnv(path, "env.gltf");
        INFO(ok.error);
        REQUIRE(ok.ok);
    }
    int cut = 0;
    for (size_t n = 0; n < text.size(); n += 7, ++cut) {
        writeText(path, text.substr(0, n));
        const gltf::GltfLoad r = gltf::loadGltfEnv(path, "env.gltf");
        INFO(n);
        CHECK_FALSE(r.ok); // a JSON object cut anywhere is not an object
        CHECK(r.error.rfind("env.gltf: ", 0) == 0);
    }
    writeText(path, text);
    std::vector<unsigned char> bin;
    {
        std::ifstream in(dir.file("model.bin"), std::ios::binary);
        bin.assign(std::istreambuf_iterator<char>(in), {});
    }
    for (size_t n = 0; n < bin.size(); n += 5) {
        writeBytes(dir.file("model.bin"), std::vector<unsigned char>(bin.begin(), bin.begin() + long(n)));
        const gltf::GltfLoad r = gltf::loadGltfEnv(path, "env.gltf");
        INFO(n);
        CHECK_FALSE(r.ok); // shorter than its byteLength
    }
    writeBytes(dir.file("model.bin"), bin);
    // The last 12 bytes are the IEND chunk: a PNG cut there has all its pixels.
    for (size_t n = 0; n + 12 < image.size(); n += 3) {
        writeBytes(dir.file("t.png"), std::vector<unsigned char>(image.begin(), image.begin() + long(n)));
        const gltf::GltfLoad r = gltf::loadGltfEnv(path, "env.gltf");
        INFO(n);
        CHECK_FALSE(r.ok);
        CHECK(r.error.find("image 0") != std::string::npos);
    }
    MESSAGE(cut << " cuts of the .gltf, " << (bin.size() + 4) / 5 << " of the .bin, " << (image.size() - 12 + 2) / 3
                << " of the image: all refused");
}

} // TEST_SUITE
