// tools/assetgen: the committed assets are what the generator writes, and they match the
// scenarios' geometry.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/support.h"
#include "sim/scenario/env_mesh.h"
#include "gltf/gltf_env.h"
#include "sim/nav/navmesh.h"
#include "tools/assetgen/scenes.h"

using namespace crowd;
namespace fs = std::filesystem;

namespace {

const std::string kRoot = CROWD_SOURCE_DIR;

std::string readAll(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

struct Box3 {
    float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
    void add(const std::vector<float>& p) {
        for (size_t i = 0; i + 2 < p.size(); i += 3)
            for (int k = 0; k < 3; ++k)
                lo[k] = std::min(lo[k], p[i + k]), hi[k] = std::max(hi[k], p[i + k]);
    }
    bool contains(float x, float y, float z, float eps = 1e-3f) const {
        return x >= lo[0] - eps && x <= hi[0] + eps && y >= lo[1] - eps && y <= hi[1] + eps &&
               z >= lo[2] - eps && z <= hi[2] + eps;
    }
};

sim::EnvMesh loadAsset(const std::string& name) {
    const gltf::GltfLoad r = gltf::loadGltfEnv(kRoot + "/assets/" + name, name);
    INFO(r.error);
    REQUIRE(r.ok);
    return r.mesh;
}

sim::Scenario scenarioForAssets(const std::string& file) {
    sim::ScenarioLoad l = assetgen::loadForAssets(kRoot + "/scenarios/" + file);
    REQUIRE(l.ok);
    return l.scenario;
}

/// Is (x, y, z) inside a non-walkable primitive of a node whose name starts with `prefix`?
bool solidAt(const sim::EnvMesh& m, const std::string& prefix, float x, float y, float z) {
    for (const sim::EnvPrimitive& p : m.primitives) {
        if (p.walkable || p.node.rfind(prefix, 0) != 0)
            continue;
        Box3 b;
        b.add(p.positions);
        if (b.contains(x, y, z))
            return true;
    }
    return false;
}

} // namespace

TEST_SUITE("assets") {

TEST_CASE("regenerating the assets reproduces the committed files byte for byte") {
    const fs::path out = fs::temp_directory_path() / "crowd_assetgen_test";
    fs::remove_all(out);
    std::string error;
    REQUIRE_MESSAGE(assetgen::writeAll(kRoot + "/scenarios", out.string(), &error), error);
    int files = 0;
    for (const auto& e : fs::directory_iterator(out)) {
        const fs::path committed = fs::path(kRoot) / "assets" / e.path().filename();
        INFO("asset ", e.path().filename().string(),
             " differs from its committed copy; run build/bin/assetgen and commit assets/");
        REQUIRE(fs::exists(committed));
        CHECK(readAll(e.path()) == readAll(committed));
        ++files;
    }
    CHECK(files >= 4 + 8 + 10); // two glTF + bin pairs, eight paintings, ten booth signs
    // Nothing stale: every committed club_fair/museum file is still written.
    for (const auto& e : fs::directory_iterator(fs::path(kRoot) / "assets")) {
        const std::string n = e.path().filename().string();
        if (n.rfind("club_fair", 0) == 0 || n.rfind("museum", 0) == 0)
            CHECK_MESSAGE(fs::exists(out / n), n << " is committed but no longer generated");
    }
    fs::remove_all(out);
}

TEST_CASE("the museum asset matches museum.json: walls, obstacles, paintings by name") {
    const sim::Scenario sc = scenarioForAssets("museum.json");
    const sim::EnvMesh m = loadAsset("museum.gltf");
    // Every wall segment is solid along its length from the floor to near its top.
    for (const sim::Wall& w : sc.walls)
        for (size_t k = 0; k + 1 < w.points.size(); ++k)
            for (int s = 0; s <= 10; ++s) {
                const float t = float(s) / 10.0f;
                const float x = w.points[k].x + (w.points[k + 1].x - w.points[k].x) * t;
                const float y = w.points[k].y + (w.points[k + 1].y - w.points[k].y) * t;
                INFO(w.name, " at ", t);
                CHECK(solidAt(m, "wall " + w.name, x, y, 0.1f));
                CHECK(solidAt(m, "wall " + w.name, x, y, w.height - 0.1f));
            }
    // ... and the doorways between them are open.
    CHECK_FALSE(solidAt(m, "wall", 6.5f, 8.0f, 1.0f));
    CHECK_FALSE(solidAt(m, "wall", 20.0f, 8.0f, 1.0f));
    CHECK_FALSE(solidAt(m, "wall", 13.0f, 18.5f, 1.0f));
    for (const sim::Obstacle& o : sc.obstacles)
        CHECK_MESSAGE(solidAt(m, o.name, o.center.x, o.center.y, o.height * 0.5f), o.name);
    // Each painting is a node named like its scene object; its canvas is centred on the
    // object at its elevation, as wide and tall as the object.
    int paintings = 0;
    for (const sim::SceneObject& o : sc.objects) {
        const sim::EnvPrimitive* canvas = nullptr;
        for (const sim::EnvPrimitive& p : m.primitives)
            if (p.node == o.name && p.material >= 0 && m.materials[size_t(p.material)].texture >= 0)
                canvas = &p;
        INFO(o.name);
        REQUIRE(canvas);
        Box3 b;
        b.add(canvas->positions);
        CHECK(std::hypot((b.lo[0] + b.hi[0]) / 2 - o.position.x, (b.lo[1] + b.hi[1]) / 2 - o.position.y) < 0.03f);
        CHECK((b.lo[2] + b.hi[2]) / 2 == doctest::Approx(o.elevation).epsilon(1e-3));
        CHECK(b.hi[2] - b.lo[2] == doctest::Approx(o.size.y).epsilon(1e-3));
        CHECK(std::max(b.hi[0] - b.lo[0], b.hi[1] - b.lo[1]) == doctest::Approx(o.size.x).epsilon(1e-3));
        // The canvas faces where the object faces.
        const float f = o.facing * 3.14159265f / 180.0f;
        CHECK(canvas->normals[0] * std::cos(f) + canvas->normals[1] * std::sin(f) == doctest::Approx(1).epsilon(1e-3));
        const sim::EnvTexture& tex = m.textures[size_t(m.materials[size_t(canvas->material)].texture)];
        CHECK(tex.width == 320);
        ++paintings;
    }
    CHECK(paintings == 8);
}

TEST_CASE("the club fair asset has a readable sign over every booth and its tables where the scenario has them") {
    const sim::Scenario sc = scenarioForAssets("club_fair.json");
    const sim::EnvMesh m = loadAsset("club_fair.gltf");
    int signs = 0;
    for (const sim::Obstacle& o : sc.obstacles) {
        CHECK_MESSAGE(solidAt(m, o.name, o.center.x, o.center.y, o.height * 0.5f), o.name);
        const std::string suffix = " table";
        if (o.name.size() > suffix.size() && o.name.ends_with(suffix)) {
            const std::string club = o.name.substr(0, o.name.size() - suffix.size());
            bool found = false;
            for (const sim::EnvPrimitive& p : m.primitives)
                found = found || (p.node == "sign " + club && p.material >= 0 &&
                                  m.materials[size_t(p.material)].texture >= 0);
            CHECK_MESSAGE(found, "no sign for ", club);
            signs += found;
        }
    }
    CHECK(signs >= 10);
    // The entrance is an opening in the west wall.
    const int entrance = sc.findLocation("entrance");
    REQUIRE(entrance >= 0);
    CHECK_FALSE(solidAt(m, "outer wall", 0, sc.locations[size_t(entrance)].position.y, 1.0f));
    CHECK(solidAt(m, "outer wall", 0, 2.0f, 1.0f));
}

TEST_CASE("the museum's navmesh from its glTF reaches every painting from the entrance") {
    auto sc = test::scene("museum.json");
    REQUIRE(sc->envMesh);
    std::string err;
    auto nav = sim::NavMesh::build(*sc, 0.25f, &err);
    INFO(err);
    REQUIRE(nav);
    MESSAGE("museum navmesh from glTF: " << nav->info().polygons << " polygons, "
                                         << nav->info().buildMs << " ms");
    const sim::Vec2 start = sc->locations[size_t(sc->findLocation("entrance"))].position;
    for (const sim::Location& l : sc->locations) {
        if (l.name == "entrance")
            continue;
        std::vector<sim::Vec2> path;
        INFO(l.name);
        REQUIRE(nav->findPath(start, l.position, path));
        CHECK(std::hypot(path.back().x - l.position.x, path.back().y - l.position.y) < 0.3f);
    }
}

} // TEST_SUITE
