#include "tools/assetgen/scenes.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

#include "tools/assetgen/gltf_writer.h"
#include "tools/assetgen/paintings.h"

namespace crowd::assetgen {

namespace {

constexpr float kDeg = 3.14159265358979f / 180.0f;

/// A box of `size` (x along, y across, z up) standing on the floor, centred at c, turned by yaw.
int boxNode(GltfWriter& g, const std::string& name, int material, sim::Vec2 c, V3 size, float yawDeg,
            float z0 = 0) {
    Prim p;
    p.material = material;
    p.box({-size.x / 2, -size.y / 2, z0}, {size.x / 2, size.y / 2, z0 + size.z});
    return g.addNode(name, g.addMesh(name, {p}), {c.x, c.y, 0}, yawDeg);
}

/// A wall segment a-b as the navmesh cuts it: extended by half the thickness at both ends.
void wallNode(GltfWriter& g, const std::string& name, int material, sim::Vec2 a, sim::Vec2 b,
              float thickness, float height) {
    const float dx = b.x - a.x, dy = b.y - a.y, len = std::sqrt(dx * dx + dy * dy);
    if (len < 1e-6f)
        return;
    boxNode(g, name, material, {(a.x + b.x) / 2, (a.y + b.y) / 2}, {len + thickness, thickness, height},
            std::atan2(dy, dx) / kDeg);
}

/// Outer walls centred on the bounds' edges, with an opening of `gapWidth` on the west
/// wall centred at `gapY` (gapWidth 0: closed).
void outerWalls(GltfWriter& g, const sim::Rect& r, int material, float height, float gapY, float gapWidth) {
    const float t = 0.3f;
    wallNode(g, "outer wall south", material, r.min, {r.max.x, r.min.y}, t, height);
    wallNode(g, "outer wall north", material, {r.min.x, r.max.y}, r.max, t, height);
    wallNode(g, "outer wall east", material, {r.max.x, r.min.y}, r.max, t, height);
    if (gapWidth <= 0) {
        wallNode(g, "outer wall west", material, r.min, {r.min.x, r.max.y}, t, height);
        return;
    }
    // Segments end half a thickness short of the gap so the opening is gapWidth wide.
    wallNode(g, "outer wall west south", material, r.min, {r.min.x, gapY - gapWidth / 2 - t / 2}, t, height);
    wallNode(g, "outer wall west north", material, {r.min.x, gapY + gapWidth / 2 + t / 2}, {r.min.x, r.max.y}, t,
             height);
}

std::string slug(const std::string& s) {
    std::string out;
    for (char ch : s) {
        const unsigned char u = static_cast<unsigned char>(ch);
        if (std::isalnum(u))
            out += char(std::tolower(u));
        else if (!out.empty() && out.back() != '_')
            out += '_';
    }
    while (!out.empty() && out.back() == '_')
        out.pop_back();
    return out;
}

uint64_t hashText(const std::string& s) {
    uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s)
        h = (h ^ c) * 1099511628211ull;
    return h;
}

} // namespace

sim::ScenarioLoad loadForAssets(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        sim::ScenarioLoad r;
        r.errors.push_back({path, "", "cannot open file for reading"});
        return r;
    }
    std::ostringstream text;
    text << in.rdbuf();
    nlohmann::json doc = nlohmann::json::parse(text.str(), nullptr, false);
    if (doc.is_object() && doc.contains("environment") && doc["environment"].is_object())
        doc["environment"].erase("gltf");
    return sim::loadScenarioText(doc.is_discarded() ? text.str() : doc.dump(), path);
}

bool writeClubFair(const sim::Scenario& sc, const std::string& outDir, std::string* error) {
    GltfWriter g;
    const int floorMat = g.addMaterial("hall floor", {0.72f, 0.58f, 0.40f});
    const int wallMat = g.addMaterial("hall wall", {0.86f, 0.86f, 0.82f});
    const int poleMat = g.addMaterial("sign pole", {0.25f, 0.25f, 0.28f});
    {
        Prim p;
        p.material = floorMat;
        const sim::Rect& r = sc.bounds;
        p.quad({r.min.x, r.min.y, 0}, {r.max.x, r.min.y, 0}, {r.max.x, r.max.y, 0}, {r.min.x, r.max.y, 0});
        g.addNode("floor hall", g.addMesh("floor hall", {p}));
    }
    const int entrance = sc.findLocation("entrance");
    const float gapY = entrance >= 0 ? sc.locations[size_t(entrance)].position.y : 0.0f;
    outerWalls(g, sc.bounds, wallMat, 4.0f, gapY, entrance >= 0 ? 3.0f : 0.0f);

    // Tablecloth colours by booth order, so neighbouring booths differ.
    const Rgb palette[] = {{0.75f, 0.15f, 0.15f}, {0.15f, 0.45f, 0.75f}, {0.20f, 0.60f, 0.30f},
                           {0.85f, 0.60f, 0.10f}, {0.50f, 0.25f, 0.65f}, {0.10f, 0.55f, 0.60f},
                           {0.80f, 0.35f, 0.55f}, {0.45f, 0.35f, 0.20f}, {0.30f, 0.30f, 0.70f},
                           {0.55f, 0.65f, 0.15f}};
    for (size_t oi = 0; oi < sc.obstacles.size(); ++oi) {
        const sim::Obstacle& o = sc.obstacles[oi];
        const Rgb cloth = palette[oi % std::size(palette)];
        const int mat = g.addMaterial(o.name, cloth);
        if (o.name == "notice board") {
            // A board with notes pinned on both faces.
            Canvas notes(256, 128, {0.55f, 0.40f, 0.25f});
            Rng rng(hashText(o.name));
            for (int i = 0; i < 14; ++i) {
                const float x = rng.range(8, 220), y = rng.range(30, 100);
                notes.rect(x, y, x + rng.range(18, 34), y + rng.range(16, 26), {rng.range(0.8f, 1), rng.range(0.8f, 1), rng.range(0.6f, 1)});
                notes.ellipse(x + 6, y + 3, 2, 2, {0.8f, 0.1f, 0.1f});
            }
            float tw, th;
            Canvas::textSize("NOTICES", 3, &tw, &th);
            notes.text("NOTICES", std::floor((256 - tw) / 2), 6, 3, {1, 1, 1});
            const int img = g.addImage(slug(o.name), notes);
            const int face = g.addMaterial("notice board face", {1, 1, 1}, img);
            Prim frame;
            frame.material = mat;
            frame.box({-o.size.x / 2, -o.size.y / 2, 0}, {o.size.x / 2, o.size.y / 2, o.height});
            Prim faces;
            faces.material = face;
            const float hx = o.size.x / 2 - 0.05f, hy = o.size.y / 2 + 0.005f, z0 = 0.6f, z1 = o.height - 0.05f;
            faces.quad({-hx, -hy, z0}, {hx, -hy, z0}, {hx, -hy, z1}, {-hx, -hy, z1});
            faces.quad({hx, hy, z0}, {-hx, hy, z0}, {-hx, hy, z1}, {hx, hy, z1});
            g.addNode(o.name, g.addMesh(o.name, {frame, faces}), {o.center.x, o.center.y, 0}, o.rotation);
            continue;
        }
        boxNode(g, o.name, mat, o.center, {o.size.x, o.size.y, o.height}, o.rotation);
        // A booth: "<location> table" gets a sign with the location's name, on two poles at
        // the table's far side, its face toward the location, its board above head height.
        const std::string suffix = " table";
        if (o.name.size() <= suffix.size() || o.name.compare(o.name.size() - suffix.size(), suffix.size(), suffix) != 0)
            continue;
        const std::string club = o.name.substr(0, o.name.size() - suffix.size());
        const int loc = sc.findLocation(club);
        if (loc < 0)
            continue;
        const sim::Vec2 lp = sc.locations[size_t(loc)].position;
        const float face = std::atan2(lp.y - o.center.y, lp.x - o.center.x); // toward visitors
        const float along = o.size.x >= o.size.y ? o.size.x : o.size.y;
        const float depth = o.size.x >= o.size.y ? o.size.y : o.size.x;
        const sim::Vec2 at{o.center.x - std::cos(face) * (depth / 2 + 0.15f), o.center.y - std::sin(face) * (depth / 2 + 0.15f)};
        const int img = g.addImage("sign_" + slug(club), paintSign(club, 512, 128, {0.97f, 0.96f, 0.90f}, cloth));
        const int signMat = g.addMaterial("sign " + club, {1, 1, 1}, img);
        // Local frame: +x is the sign's face normal (toward the visitors), y along the board.
        Prim board, back, poles;
        board.material = signMat;
        back.material = mat;
        poles.material = poleMat;
        const float hw = along / 2 + 0.1f, z0 = 2.1f, z1 = 2.1f + hw * 2 / 4.0f; // 4:1 board
        board.quad({0.026f, -hw, z0}, {0.026f, hw, z0}, {0.026f, hw, z1}, {0.026f, -hw, z1});
        back.box({-0.025f, -hw, z0}, {0.025f, hw, z1});
        poles.box({-0.03f, -hw - 0.06f, 0}, {0.03f, -hw, z1});
        poles.box({-0.03f, hw, 0}, {0.03f, hw + 0.06f, z1});
        const std::string name = "sign " + club;
        g.addNode(name, g.addMesh(name, {board, back, poles}), {at.x, at.y, 0}, face / kDeg);
    }
    return g.write(outDir, "club_fair", error);
}

bool writeMuseum(const sim::Scenario& sc, const std::string& outDir, std::string* error) {
    GltfWriter g;
    const int hallFloor = g.addMaterial("entrance hall floor", {0.55f, 0.52f, 0.48f});
    const int galleryFloor = g.addMaterial("gallery floor", {0.62f, 0.45f, 0.30f});
    const int wallMat = g.addMaterial("gallery wall", {0.90f, 0.88f, 0.84f});
    const int deskMat = g.addMaterial("welcome desk", {0.35f, 0.22f, 0.14f});
    const int benchMat = g.addMaterial("bench", {0.25f, 0.20f, 0.16f});
    const int frameMat = g.addMaterial("gilded frame", {0.78f, 0.60f, 0.25f});
    const int plateMat = g.addMaterial("title plate", {0.95f, 0.93f, 0.88f});
    // Floors: the entrance hall south of the first wall line, the galleries north of it.
    float hallNorth = sc.bounds.min.y;
    for (const sim::Wall& w : sc.walls)
        if (w.name.rfind("entrance hall wall", 0) == 0 && !w.points.empty())
            hallNorth = w.points[0].y;
    const sim::Rect& r = sc.bounds;
    {
        Prim hall, gal;
        hall.material = hallFloor;
        gal.material = galleryFloor;
        hall.quad({r.min.x, r.min.y, 0}, {r.max.x, r.min.y, 0}, {r.max.x, hallNorth, 0}, {r.min.x, hallNorth, 0});
        gal.quad({r.min.x, hallNorth, 0}, {r.max.x, hallNorth, 0}, {r.max.x, r.max.y, 0}, {r.min.x, r.max.y, 0});
        g.addNode("floor entrance hall", g.addMesh("floor entrance hall", {hall}));
        g.addNode("floor galleries", g.addMesh("floor galleries", {gal}));
    }
    outerWalls(g, sc.bounds, wallMat, 4.0f, 0, 0);
    for (size_t i = 0; i < sc.walls.size(); ++i) {
        const sim::Wall& w = sc.walls[i];
        for (size_t k = 0; k + 1 < w.points.size(); ++k)
            wallNode(g, "wall " + (w.name.empty() ? std::to_string(i) : w.name) +
                            (w.points.size() > 2 ? " " + std::to_string(k) : ""),
                     wallMat, w.points[k], w.points[k + 1], w.thickness, w.height);
    }
    for (const sim::Obstacle& o : sc.obstacles)
        boxNode(g, o.name, o.name.find("desk") != std::string::npos ? deskMat : benchMat, o.center,
                {o.size.x, o.size.y, o.height}, o.rotation);
    // Paintings: a canvas in a gilded frame whose back touches the wall behind the object's
    // centre, and a small title plate below. Local frame: origin at the object's centre,
    // +x out of the canvas, +y to the viewer's right, +z up.
    for (const sim::SceneObject& o : sc.objects) {
        if (o.kind != "painting")
            continue;
        const int px = 320, py = std::max(32, int(std::lround(320.0f * o.size.y / o.size.x)));
        const int img = g.addImage("painting_" + slug(o.name), paintPainting(o.name, px, py));
        const int canvasMat = g.addMaterial("canvas " + o.name, {1, 1, 1}, img);
        const float hw = o.size.x / 2, hh = o.size.y / 2, f = 0.08f;
        Prim canvas, frame, plate;
        canvas.material = canvasMat;
        frame.material = frameMat;
        plate.material = plateMat;
        canvas.quad({0.021f, -hw, -hh}, {0.021f, hw, -hh}, {0.021f, hw, hh}, {0.021f, -hw, hh});
        frame.box({-0.05f, -hw - f, hh}, {0.04f, hw + f, hh + f});   // top
        frame.box({-0.05f, -hw - f, -hh - f}, {0.04f, hw + f, -hh}); // bottom
        frame.box({-0.05f, -hw - f, -hh}, {0.04f, -hw, hh});         // left
        frame.box({-0.05f, hw, -hh}, {0.04f, hw + f, hh});           // right
        frame.box({-0.05f, -hw, -hh}, {0.0f, hw, hh});               // backing
        plate.box({-0.05f, -0.15f, -hh - f - 0.16f}, {-0.03f, 0.15f, -hh - f - 0.08f});
        g.addNode(o.name, g.addMesh(o.name, {canvas, frame, plate}), {o.position.x, o.position.y, o.elevation},
                  o.facing);
    }
    return g.write(outDir, "museum", error);
}

bool writeAll(const std::string& scenarioDir, const std::string& outDir, std::string* error) {
    auto load = [&](const std::string& file, sim::Scenario& out) {
        sim::ScenarioLoad l = loadForAssets(scenarioDir + "/" + file);
        if (!l.ok) {
            if (error)
                *error = l.errors.empty() ? file + ": cannot load" : l.errors[0].text();
            return false;
        }
        out = std::move(l.scenario);
        return true;
    };
    sim::Scenario fair, museum;
    return load("club_fair.json", fair) && load("museum.json", museum) &&
           writeClubFair(fair, outDir, error) && writeMuseum(museum, outDir, error);
}

} // namespace crowd::assetgen
