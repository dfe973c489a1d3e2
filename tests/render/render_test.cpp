// render: the GL loader, the render scene, the renderer and the first-person views on
// OSMesa (DESIGN §9, §14).
#include <doctest/doctest.h>

#include <glad/gl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "tests/support.h"
#include "render/image.h"
#include "render/osmesa_context.h"
#include "render/render_scene.h"
#include "render/renderer.h"
#include "render/video.h"
#include "render/vision.h"
#include "sim/perception/perception.h"
#include "sim/minds/rule_brain.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop

namespace fs = std::filesystem;
using namespace crowd;
using namespace crowd::render;

namespace {

/// One OSMesa context for the suite's direct renderer tests (VisionRenderer and
/// VideoRecorder make their own and make them current in each call).
OsMesaContext& context() {
    static std::string error;
    static std::unique_ptr<OsMesaContext> c = OsMesaContext::create(&error);
    INFO(error);
    REQUIRE(c);
    REQUIRE(c->makeCurrent());
    return *c;
}

/// Where tests leave images for inspection (the build folder when run by ctest).
fs::path outDir() {
    const fs::path d = fs::current_path() / "render-test-output";
    fs::create_directories(d);
    return d;
}

// A fixed scene for goldens and occlusion: a 12 x 8 m room with a tall screen wall, a
// table, a painting on the east wall and five agents, all facing east (no velocity, no goal).
//   a0 (2, 4) the eye; a1 (3, 4) 1 m ahead; a2 (8, 4) exactly behind a1; a3 (5, 7) behind the
//   screen; a4 (6, 2.5) ahead-right, in the open.
const char* kRoom = R"({
  "version": 1, "name": "render room",
  "environment": {
    "description": "A test room.",
    "bounds": {"min": [0, 0], "max": [12, 8]},
    "walls": [{"name": "screen", "points": [[3, 5.4], [7, 5.4]], "thickness": 0.2, "height": 3.0}],
    "obstacles": [{"name": "table", "center": [9.5, 2.0], "size": [1.6, 0.8], "rotation": 20, "height": 0.75}],
    "locations": [{"name": "window", "position": [11, 4], "radius": 0.8, "description": "A window."}],
    "objects": [{"name": "The Test Painting", "kind": "painting", "state": "hanging",
                 "description": "A test.", "position": [11.9, 5.5], "size": [1.6, 1.2],
                 "elevation": 1.6, "facing": 180}]
  },
  "agents": [
    {"id": 0, "name": "Eye", "role": "visitor", "position": [2, 4], "friends": [1]},
    {"id": 1, "name": "Near", "role": "visitor", "position": [3, 4]},
    {"id": 2, "name": "Hidden", "role": "staff", "position": [8, 4]},
    {"id": 3, "name": "Walled", "role": "visitor", "position": [5, 7]},
    {"id": 4, "name": "Open", "role": "guide", "position": [6, 2.5]}
  ]
})";

std::vector<int> seenAgents(const sim::Perception& p) {
    std::vector<int> v;
    for (const auto& a : p.agents) v.push_back(a.agent);
    std::sort(v.begin(), v.end());
    return v;
}

/// Compares `actual` with tests/render/golden/<name>.png within a tolerance; on a mismatch
/// (or a missing golden) the actual image is written to render-test-output/ for inspection.
/// CROWD_UPDATE_GOLDENS=1 rewrites the golden instead.
void checkGolden(const std::string& name, const Pixels& actual) {
    const fs::path golden = fs::path(CROWD_SOURCE_DIR) / "tests/render/golden" / (name + ".png");
    const fs::path actualPath = outDir() / (name + ".actual.png");
    std::string error;
    if (const char* u = std::getenv("CROWD_UPDATE_GOLDENS"); u && std::string(u) == "1") {
        fs::create_directories(golden.parent_path());
        REQUIRE(writePng(golden.string(), actual, &error, 9));
        MESSAGE("updated golden " << golden.string());
        return;
    }
    Pixels expected;
    if (!readPng(golden.string(), expected, &error)) {
        writePng(actualPath.string(), actual, &error);
        FAIL("golden " << golden.string() << " missing; actual image in " << actualPath.string()
                       << " (CROWD_UPDATE_GOLDENS=1 writes it)");
    }
    // readPng gives RGBA; compare as RGBA.
    Pixels a = actual;
    if (a.channels == 3) {
        Pixels rgba;
        rgba.width = a.width;
        rgba.height = a.height;
        rgba.channels = 4;
        rgba.data.resize(size_t(a.width) * a.height * 4);
        for (size_t k = 0; k < size_t(a.width) * a.height; ++k) {
            for (int c = 0; c < 3; ++c) rgba.data[4 * k + c] = a.data[3 * k + c];
            rgba.data[4 * k + 3] = 255;
        }
        a = std::move(rgba);
    }
    const ImageDiff d = compareImages(a, expected, 24);
    MESSAGE(name << ": " << d.fractionOver * 100 << " % of pixels differ by more than 24, mean "
                 << d.meanAbs);
    if (d.fractionOver > 0.01 || d.meanAbs > 2.0) {
        writePng(actualPath.string(), actual, &error);
        FAIL(name << " differs from its golden (" << d.fractionOver * 100 << " % pixels, mean "
                  << d.meanAbs << "); actual image in " << actualPath.string());
    }
}

} // namespace

TEST_SUITE("render") {

TEST_CASE("the generated loader runs a 3.3 core context through OSMesa") {
    OsMesaContext& c = context();
    MESSAGE("GL_VERSION " << c.version() << ", GL_RENDERER " << c.renderer());
    CHECK(GLAD_GL_VERSION_3_3);
    GLint major = 0, minor = 0;
    glGetIntegerv(GL_MAJOR_VERSION, &major);
    glGetIntegerv(GL_MINOR_VERSION, &minor);
    CHECK(major * 10 + minor >= 33);
    CHECK(reinterpret_cast<void*>(glDrawElementsInstanced) != nullptr);
    CHECK(reinterpret_cast<void*>(glVertexAttribDivisor) != nullptr);
    CHECK(c.version().find("Core") != std::string::npos);
}

TEST_CASE("the render scene shows measurement lines with their + side and areas; agents yet to enter are not drawn") {
    auto sc = test::inlineScene(R"({
      "version": 1, "name": "study",
      "environment": {"bounds": {"min": [0, 0], "max": [20, 10]}},
      "agents": [{"id": 1, "position": [2, 5]}, {"id": 2, "position": [3, 5], "enter_frame": 100}],
      "measurement_lines": [{"name": "door", "from": [10, 0], "to": [10, 10]}],
      "measurement_areas": [{"name": "measure", "rect": {"min": [12, 3], "max": [14, 7]}}]
    })");
    auto w = test::world(sc);
    SceneOptions o;
    const RenderScene rs = buildRenderScene(*sc, w->state(), o);
    CHECK(rs.agents.size() == 1);
    bool line = false, tick = false, area = false;
    for (const SceneLine& l : rs.lines) {
        if (l.points.size() == 2 && l.points[0].x == 10 && l.points[0].y == 0 && l.points[1].y == 10) line = true;
        // From the middle toward the right of south -> north: east.
        if (l.points.size() == 2 && l.points[0].x == 10 && l.points[0].y == 5 && l.points[1].x > 10) tick = true;
        if (l.closed && l.points.size() == 4 && l.points[0].x == 12 && l.points[2].y == 7) area = true;
    }
    CHECK(line);
    CHECK(tick);
    CHECK(area);
    int labels = 0;
    for (const auto& t : rs.texts) labels += t.text == "door +" || t.text == "measure";
    CHECK(labels == 2);
}

TEST_CASE("the render scene holds the museum's geometry, agents and overlays") {
    auto sc = test::scene("museum.json");
    auto w = test::world(sc);
    sim::SimState s = w->state();
    SceneOptions o;
    RenderScene rs = buildRenderScene(*sc, s, o);
    size_t segments = 0;
    for (const auto& wall : sc->walls) segments += wall.points.size() - 1;
    const size_t floors = sc->floor.empty() ? 1 : sc->floor.size();
    CHECK(rs.boxes.size() == floors + 4 + segments + sc->obstacles.size());
    REQUIRE(rs.pictures.size() == sc->objects.size());
    CHECK(rs.agents.size() == sc->agents.size());
    for (const auto& p : rs.pictures) CHECK(p.tilt == 0.0f);
    // id labels for every agent, names for every location
    CHECK(rs.texts.size() == sc->agents.size() + sc->locations.size());

    // The fallen painting (elevation 0.3 m, lower than half its height) lies flat.
    const int starry = sc->findObject("The Starry Night");
    REQUIRE(starry >= 0);
    s.objects[starry].elevation = 0.3f;
    rs = buildRenderScene(*sc, s, o);
    CHECK(rs.pictures[starry].tilt == doctest::Approx(3.14159265 / 2));

    // A recent dialog line shows as a bubble; after the bubble time it is gone.
    s.lastDialog[3] = {{3, "Hello there!"}};
    s.lastDialogFrame[3] = s.frame;
    rs = buildRenderScene(*sc, s, o);
    int bubbles = 0;
    for (const auto& t : rs.texts) bubbles += t.bubble && t.text == "Hello there!";
    CHECK(bubbles == 1);
    s.frame += sc->params.decisionInterval;
    rs = buildRenderScene(*sc, s, o);
    bubbles = 0;
    for (const auto& t : rs.texts) bubbles += t.bubble;
    CHECK(bubbles == 0);
}

TEST_CASE("overlays and colour modes of the render scene") {
    auto sc = test::scene("museum.json");
    auto w = test::world(sc);
    w->setBrain(std::make_unique<sim::RuleBrain>(sc->params.seed));
    Trails trails(10);
    for (int f = 0; f < 150; ++f) {
        w->step();
        if (f % 10 == 9) trails.record(w->state());
    }
    const sim::SimState& s = w->state();
    SceneOptions o;
    o.locations = o.dialogGroups = o.idLabels = o.speechBubbles = false;
    CHECK(buildRenderScene(*sc, s, o).lines.empty());
    o.paths = true;
    const size_t paths = buildRenderScene(*sc, s, o).lines.size();
    CHECK(paths > 0);
    o.trails = &trails;
    const RenderScene withTrails = buildRenderScene(*sc, s, o);
    // One trail of the last 10 recorded points per agent.
    CHECK(withTrails.lines.size() == paths + sc->agents.size());
    CHECK(trails.points(0).size() == 10);
    CHECK(trails.points(0).back().x == s.pos[0].x);

    // Role colours: staff orange, visitors blue; by state and by group other colours.
    o = SceneOptions{};
    const RenderScene byRole = buildRenderScene(*sc, s, o);
    int staff = 0;
    for (const auto& a : byRole.agents) {
        const bool isStaff = sc->agents[a.index].role.find("staff") != std::string::npos;
        staff += isStaff;
        CHECK(a.color.r == doctest::Approx(isStaff ? 0.95f : 0.20f));
    }
    CHECK(staff == 2);
    o.colorBy = ColorBy::State;
    const RenderScene byState = buildRenderScene(*sc, s, o);
    int walking = 0;
    for (const auto& a : byState.agents) walking += a.color.b == doctest::Approx(0.90f);
    CHECK(walking > 0);
    o.colorBy = ColorBy::Group;
    CHECK(buildRenderScene(*sc, s, o).agents.size() == byRole.agents.size());

    // By personality: agents of one type share a colour, the legend lists each type present
    // with its count, and the counts add up to the crowd.
    o.colorBy = ColorBy::Mbti;
    const RenderScene byType = buildRenderScene(*sc, s, o);
    for (const auto& a : byType.agents)
        for (const auto& b : byType.agents)
            if (sc->agents[a.index].mbti == sc->agents[b.index].mbti) CHECK(a.color.r == b.color.r);
    int listed = 0;
    for (const LegendEntry& e : colorLegend(*sc, s, o)) {
        const size_t open = e.label.find(" (");
        if (open == 4 && sim::findMbti(e.label.substr(0, 4)) >= 0) listed += std::stoi(e.label.substr(open + 2));
    }
    CHECK(listed == int(sc->agents.size()));
    // By knowledge of a fact (the club fair's secret, some staff know it from the start):
    // green for those who know it, grey for the rest, counted.
    {
        auto fair = test::scene("club_fair.json");
        auto fw = test::world(fair);
        fw->setBrain(std::make_unique<sim::RuleBrain>(fair->params.seed));
        for (int f = 0; f < 10; ++f) fw->step();
        const sim::SimState& fs = fw->state();
        REQUIRE(!fair->facts.empty());
        SceneOptions k;
        k.colorBy = ColorBy::Knows;
        k.knowsFact = 0;
        int knowers = 0;
        for (size_t i = 0; i < fs.knows.size(); ++i)
            knowers += fs.active[i] && std::binary_search(fs.knows[i].begin(), fs.knows[i].end(), 0);
        CHECK(knowers > 0);
        int green = 0;
        for (const auto& a : buildRenderScene(*fair, fs, k).agents) green += a.color.g == doctest::Approx(0.80f);
        CHECK(green == knowers);
        const std::vector<LegendEntry> knowsLegend = colorLegend(*fair, fs, k);
        REQUIRE(knowsLegend.size() >= 2);
        CHECK(knowsLegend[0].label == "knows \"" + fair->facts[0].key + "\" (" + std::to_string(knowers) + ")");
        k.knowsFact = 99; // no such fact: nobody
        CHECK(colorLegend(*fair, fs, k)[0].label == "knows (no fact chosen) (0)");
    }

    // The selected agent: two rings at its feet (dark inside white) and a lighter body.
    o = SceneOptions{};
    o.locations = o.dialogGroups = o.idLabels = o.speechBubbles = false;
    const size_t plain = buildRenderScene(*sc, s, o).lines.size();
    o.selectedAgent = 3;
    const RenderScene sel = buildRenderScene(*sc, s, o);
    CHECK(sel.lines.size() == plain + 2);
    for (size_t k = 0; k < sel.agents.size(); ++k)
        if (sel.agents[k].index == 3) CHECK(sel.agents[k].color.b > byRole.agents[k].color.b);
    const std::vector<LegendEntry> selLegend = colorLegend(*sc, s, o);
    CHECK(std::any_of(selLegend.begin(), selLegend.end(), [](const LegendEntry& e) { return e.label == "selected agent"; }));
}

TEST_CASE("the ID attachment gives true occlusion: agents and walls hide what is behind them") {
    auto sc = test::inlineScene(kRoom);
    auto w = test::world(sc);
    std::string error;
    VisionOptions vo;
    auto v = VisionRenderer::create(vo, &error);
    INFO(error);
    REQUIRE(v);
    sim::PerceptionParams params;
    std::vector<sim::RenderedView> views;
    std::vector<ViewPixels> pixels;
    REQUIRE(v->renderDetailed(*sc, w->state(), params, {0}, true, views, &pixels, &error));
    REQUIRE(views.size() == 1);
    const sim::Perception& seen = views[0].perception;
    CHECK(seen.agent == 0);
    // a1 ahead and a4 in the open are seen; a2 hides behind a1, a3 behind the screen wall.
    CHECK(seenAgents(seen) == std::vector<int>{1, 4});
    REQUIRE(!seen.agents.empty());
    CHECK(seen.agents[0].agent == 1);
    CHECK(seen.agents[0].isFriend);
    CHECK(seen.agents[0].distance == doctest::Approx(1.0f));
    CHECK(seen.agents[0].bearing == doctest::Approx(0.0f));
    REQUIRE(seen.objects.size() == 1);
    CHECK(seen.objects[0].object == 0);
    REQUIRE(seen.obstacles.size() == 1);
    CHECK(seen.obstacles[0].obstacle == 0);
    REQUIRE(seen.locations.size() == 1);
    CHECK(seen.locations[0].location == 0);
    // The geometric perception does not let agents occlude: it also lists a2.
    sim::SightGeometry geo;
    geo.build(*sc);
    CHECK(seenAgents(sim::perceive(*sc, geo, w->state(), params, 0)) == std::vector<int>{1, 2, 4});
    // The image is a PNG of the asked size.
    REQUIRE(views[0].image);
    CHECK(views[0].image->width == 160);
    CHECK(views[0].image->png.size() > 8);
    CHECK(views[0].image->png[1] == 'P');
    REQUIRE(pixels.size() == 1);
    CHECK(pixels[0].ids.size() == size_t(160 * 120));
    checkGolden("room_first_person", pixels[0].color);
    // Rendering is deterministic.
    std::vector<sim::RenderedView> again;
    std::vector<ViewPixels> againPixels;
    REQUIRE(v->renderDetailed(*sc, w->state(), params, {0}, false, again, &againPixels, &error));
    CHECK(againPixels[0].ids == pixels[0].ids);
    CHECK(againPixels[0].color.data == pixels[0].color.data);
    CHECK(!again[0].image);
}

TEST_CASE("golden overview of the fixed room, labels and a speech bubble included") {
    auto sc = test::inlineScene(kRoom);
    auto w = test::world(sc);
    sim::SimState s = w->state();
    s.lastDialog[1] = {{1, "Look at the painting!"}};
    s.lastDialogFrame[1] = 0;
    s.lastDialog[4] = {{1, "Look at the painting!"}, {4, "Lovely."}};
    s.lastDialogFrame[4] = 0;
    context();
    Renderer r;
    std::string error;
    SceneOptions so;
    so.objectLabels = true;
    Pixels px;
    REQUIRE(renderToPixels(r, buildRenderScene(*sc, s, so), overviewCamera(sc->bounds, 480.0f / 320), 480, 320,
                           {}, px, &error));
    checkGolden("room_overview", px);
}

TEST_CASE("labels are stb_easy_font's characters, pixel for pixel, at text scales 1, 2 and 3") {
    context();
    Renderer r;
    std::string error;
    const std::string text = "Agent 12: hello, world? (g/y_q) #5";
    for (const float scale : {1.0f, 2.0f, 3.0f}) {
        CAPTURE(scale);
        RenderScene scene;
        SceneText t;
        t.x = 0, t.y = 0, t.z = 0;
        t.text = text;
        scene.texts.push_back(t);
        Camera cam;
        cam.eye[0] = 0, cam.eye[1] = -0.01f, cam.eye[2] = 10;
        DrawOptions o;
        o.textScale = scale;
        Pixels px;
        const int W = 800, H = 120; // room for the text at scale 3 (about 600 px)
        REQUIRE(renderToPixels(r, scene, cam, W, H, o, px, &error));
        // Ink: the white pixels (labels are white on a darkened sky).
        auto ink = [&](int x, int y) {
            const uint8_t* p = &px.data[(size_t(y) * W + x) * 3];
            return p[0] == 255 && p[1] == 255 && p[2] == 255;
        };
        int minX = W, minY = H;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                if (ink(x, y)) minX = std::min(minX, x), minY = std::min(minY, y);
        REQUIRE(minX < W);
        // What stb_easy_font's rectangles cover, scaled, as pixel centres (rows from the top).
        std::vector<char> quads(1 << 16);
        const int n = stb_easy_font_print(0, 0, const_cast<char*>(text.c_str()), nullptr, quads.data(), int(quads.size()));
        const float* q = reinterpret_cast<const float*>(quads.data());
        std::vector<std::pair<int, int>> want;
        int wantMinX = 1 << 20, wantMinY = 1 << 20;
        for (int k = 0; k < n; ++k) {
            const float x0 = q[k * 16] * scale, y0 = q[k * 16 + 1] * scale, x1 = q[k * 16 + 8] * scale, y1 = q[k * 16 + 9] * scale;
            for (int y = int(std::floor(y0)); y < int(std::ceil(y1)); ++y)
                for (int x = int(std::floor(x0)); x < int(std::ceil(x1)); ++x)
                    if (x + 0.5f >= x0 && x + 0.5f < x1 && y + 0.5f >= y0 && y + 0.5f < y1) {
                        want.push_back({x, y});
                        wantMinX = std::min(wantMinX, x), wantMinY = std::min(wantMinY, y);
                    }
        }
        std::sort(want.begin(), want.end());
        want.erase(std::unique(want.begin(), want.end()), want.end());
        std::vector<std::pair<int, int>> got;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                if (ink(x, y)) got.push_back({x - minX + wantMinX, y - minY + wantMinY});
        std::sort(got.begin(), got.end());
        CHECK(got.size() == want.size());
        CHECK(got == want);
    }
}

TEST_CASE("decluttered texts: one that would overlap a text drawn before it is left out") {
    context();
    Renderer r;
    std::string error;
    // Seen from straight above; 1 m is about 36 px at this distance and field of view.
    Camera cam;
    cam.eye[0] = 0, cam.eye[1] = -0.01f, cam.eye[2] = 10;
    auto inkOf = [&](const std::vector<SceneText>& texts, bool declutter) {
        RenderScene scene;
        scene.texts = texts;
        DrawOptions o;
        o.textScale = 2;
        o.declutterText = declutter;
        Pixels px;
        REQUIRE(renderToPixels(r, scene, cam, 400, 300, o, px, &error));
        long ink = 0;
        for (size_t k = 0; k + 2 < px.data.size(); k += 3) ink += px.data[k] == 255 && px.data[k + 1] == 255 && px.data[k + 2] == 255;
        return ink;
    };
    auto text = [](float x, float y, const char* s) {
        SceneText t;
        t.x = x, t.y = y, t.z = 0;
        t.text = s;
        return t;
    };
    const SceneText first = text(0, 0, "first"), over = text(0.3f, 0.1f, "WWWWW"), apart = text(0, 3, "apart");
    const long alone = inkOf({first, apart}, false);
    REQUIRE(alone > 0);
    CHECK(inkOf({first, over, apart}, true) == alone);  // the overlapping one is left out
    CHECK(inkOf({first, over, apart}, false) > alone);  // without decluttering it is drawn
    // Its anchor out of view, a text is left out rather than pushed in at the edge.
    CHECK(inkOf({first, apart, text(8, 0, "outside")}, true) == alone);
    CHECK(inkOf({first, apart, text(8, 0, "outside")}, false) > alone); // clamped into the frame
    // One line of ASCII: a UTF-8 character is one '?', a line break a space.
    CHECK(inkOf({text(0, 0, "caf\xc3\xa9 ok")}, false) == inkOf({text(0, 0, "caf? ok")}, false));
    CHECK(inkOf({text(0, 0, "two\nlines")}, false) == inkOf({text(0, 0, "two lines")}, false));
}

TEST_CASE("rendered and geometric perception agree on the museum scene") {
    auto sc = test::scene("museum.json");
    auto w = test::world(sc);
    w->setBrain(std::make_unique<sim::RuleBrain>(sc->params.seed));
    std::string error;
    VisionOptions vo;
    auto v = VisionRenderer::create(vo, &error);
    INFO(error);
    REQUIRE(v);
    sim::SightGeometry geo;
    geo.build(*sc);
    sim::PerceptionParams params;
    params.maxAgents = 1000; // compare whole visible sets, not the nearest 12
    double agentJaccard = 0, objectJaccard = 0;
    int pairs = 0, objectPairs = 0, renderedOnly = 0, geometricOnly = 0, both = 0;
    for (int round = 0; round < 3; ++round) {
        for (int f = 0; f < 250; ++f) w->step();
        std::vector<int> all;
        for (size_t i = 0; i < w->state().size(); ++i)
            if (w->state().active[i]) all.push_back(int(i));
        std::vector<sim::RenderedView> views;
        REQUIRE(v->render(*sc, w->state(), params, all, false, views, &error));
        std::vector<sim::Perception> geometric;
        sim::perceiveAll(*sc, geo, w->state(), params, all, geometric);
        for (size_t k = 0; k < all.size(); ++k) {
            const std::vector<int> r = seenAgents(views[k].perception), g = seenAgents(geometric[k]);
            std::vector<int> inter, uni;
            std::set_intersection(r.begin(), r.end(), g.begin(), g.end(), std::back_inserter(inter));
            std::set_union(r.begin(), r.end(), g.begin(), g.end(), std::back_inserter(uni));
            both += int(inter.size());
            renderedOnly += int(r.size() - inter.size());
            geometricOnly += int(g.size() - inter.size());
            if (!uni.empty()) {
                agentJaccard += double(inter.size()) / double(uni.size());
                ++pairs;
            }
            std::vector<int> ro, go;
            for (const auto& o : views[k].perception.objects) ro.push_back(o.object);
            for (const auto& o : geometric[k].objects) go.push_back(o.object);
            std::sort(ro.begin(), ro.end());
            std::sort(go.begin(), go.end());
            std::vector<int> oi, ou;
            std::set_intersection(ro.begin(), ro.end(), go.begin(), go.end(), std::back_inserter(oi));
            std::set_union(ro.begin(), ro.end(), go.begin(), go.end(), std::back_inserter(ou));
            if (!ou.empty()) {
                objectJaccard += double(oi.size()) / double(ou.size());
                ++objectPairs;
            }
            // Locations come from the same line-of-sight test in both.
            CHECK(views[k].perception.locations.size() == geometric[k].locations.size());
        }
    }
    REQUIRE(pairs > 0);
    REQUIRE(objectPairs > 0);
    agentJaccard /= pairs;
    objectJaccard /= objectPairs;
    MESSAGE("museum, 3 ticks of every agent: agents seen by both " << both << ", only rendered "
            << renderedOnly << " (parts seen round corners), only geometric " << geometricOnly
            << " (hidden behind other agents or thin); mean Jaccard agents " << agentJaccard
            << ", objects " << objectJaccard);
    CHECK(agentJaccard >= 0.6);
    CHECK(agentJaccard <= 1.0);
    CHECK(objectJaccard >= 0.6);
}

TEST_CASE("a world perceives through the rendered views and saves them") {
    auto sc = test::scene("museum.json");
    auto w = test::world(sc);
    w->setBrain(std::make_unique<sim::RuleBrain>(sc->params.seed));
    std::string error;
    VisionOptions vo;
    vo.saveDir = (outDir() / "museum-views").string();
    fs::remove_all(vo.saveDir);
    std::shared_ptr<VisionRenderer> v = VisionRenderer::create(vo, &error);
    INFO(error);
    REQUIRE(v);
    w->setViewSource(v, true);
    for (int f = 0; f < 2 * sc->params.decisionInterval + 1; ++f) w->step();
    CHECK(w->state().counters.viewFailures == 0);
    CHECK(v->viewsRendered() >= 2 * int64_t(sc->agents.size()));
    int files = 0;
    for (const auto& e : fs::directory_iterator(vo.saveDir)) files += e.path().extension() == ".png";
    CHECK(files == v->viewsRendered());
    CHECK(w->state().counters.decisions > 0);

    // Determinism: a second world with its own renderer reaches the same state.
    auto w2 = test::world(sc);
    w2->setBrain(std::make_unique<sim::RuleBrain>(sc->params.seed));
    std::shared_ptr<VisionRenderer> v2 = VisionRenderer::create(VisionOptions{}, &error);
    REQUIRE(v2);
    w2->setViewSource(v2, false);
    for (int f = 0; f < 2 * sc->params.decisionInterval + 1; ++f) w2->step();
    CHECK(w2->hash() == w->hash());
}

TEST_CASE("video frames go to ffmpeg as MP4, or to PNGs without it") {
    auto sc = test::inlineScene(kRoom);
    auto w = test::world(sc);
    std::string error;
    for (bool allowFfmpeg : {false, true}) {
        if (allowFfmpeg && findOnPath("ffmpeg").empty()) {
            MESSAGE("ffmpeg not on PATH: MP4 path not tested here");
            continue;
        }
        const fs::path dir = outDir() / (allowFfmpeg ? "video-mp4" : "video-png");
        fs::remove_all(dir);
        VideoOptions o;
        o.width = 320;
        o.height = 180;
        o.allowFfmpeg = allowFfmpeg;
        auto rec = VideoRecorder::create(dir.string(), sc->bounds, 10, o, &error);
        INFO(error);
        REQUIRE(rec);
        CHECK(rec->writer().usingFfmpeg() == allowFfmpeg);
        for (int k = 0; k < 5; ++k) REQUIRE(rec->addFrame(*sc, w->state(), &error));
        REQUIRE(rec->finish(&error));
        CHECK(rec->writer().frames() == 5);
        if (allowFfmpeg) {
            CHECK(fs::file_size(dir / "video.mp4") > 1000);
        } else {
            int files = 0;
            for (const auto& e : fs::directory_iterator(dir / "frames")) files += e.path().extension() == ".png";
            CHECK(files == 5);
        }
    }
}

TEST_CASE("image helpers: PNG round trip and the diff metric") {
    Pixels p;
    p.width = 4;
    p.height = 3;
    p.channels = 4;
    for (int k = 0; k < 12; ++k) p.data.insert(p.data.end(), {uint8_t(k * 20), 10, 200, 255});
    const fs::path f = outDir() / "roundtrip.png";
    std::string error;
    REQUIRE(writePng(f.string(), p, &error));
    Pixels back;
    REQUIRE(readPng(f.string(), back, &error));
    CHECK(back.data == p.data);
    CHECK(compareImages(p, back).fractionOver == 0.0);
    back.data[0] = uint8_t(back.data[0] + 100);
    CHECK(compareImages(p, back).fractionOver == doctest::Approx(1.0 / 12));
    Pixels other = p;
    other.width = 3;
    CHECK(compareImages(p, other).fractionOver == 1.0);
    CHECK(!readPng((outDir() / "missing.png").string(), back, &error));
    CHECK(error.find("missing.png") != std::string::npos);
}

}

TEST_SUITE("render") {

TEST_CASE("an environment mesh replaces the primitives; an object's node follows its state") {
    auto sc = test::inlineScene(kRoom);
    auto w = test::world(sc);
    auto env = std::make_shared<sim::EnvMesh>();
    // A textured floor over the room and the painting as a node of its own, hanging on the
    // east wall facing west (as the scenario's object does).
    sim::EnvTexture checker;
    checker.name = "checker";
    checker.width = checker.height = 2;
    checker.rgba = {250, 250, 250, 255, 40, 40, 40, 255, 40, 40, 40, 255, 250, 250, 250, 255};
    env->textures.push_back(checker);
    env->materials.push_back({"floor", {1, 1, 1, 1}, 0, false});
    sim::EnvPrimitive floor;
    floor.node = "floor";
    floor.walkable = true;
    floor.positions = {0, 0, 0, 12, 0, 0, 12, 8, 0, 0, 8, 0};
    floor.uvs = {0, 0, 6, 0, 6, 4, 0, 4};
    floor.indices = {0, 1, 2, 0, 2, 3};
    floor.material = 0;
    env->primitives.push_back(floor);
    sim::EnvPrimitive painting;
    painting.node = "The Test Painting";
    painting.positions = {11.85f, 6.3f, 1.0f, 11.85f, 4.7f, 1.0f, 11.85f, 4.7f, 2.2f, 11.85f, 6.3f, 2.2f};
    painting.indices = {0, 1, 2, 0, 2, 3};
    env->primitives.push_back(painting);

    SceneOptions o;
    o.env = env;
    sim::SimState s = w->state();
    RenderScene rs = buildRenderScene(*sc, s, o);
    CHECK(rs.boxes.empty());
    CHECK(rs.pictures.empty()); // drawn by its node instead
    REQUIRE(rs.envPlacements.size() == 2);
    CHECK(rs.envPlacements[0].id == pick::kEnv + 0);
    CHECK(rs.envPlacements[1].id == pick::kObject + 0);
    CHECK(rs.envPlacements[1].model[0] == 1.0f); // not moved yet

    // Fallen: the node lies flat on the floor.
    s.objects[0].elevation = 0.3f;
    rs = buildRenderScene(*sc, s, o);
    const float* m = rs.envPlacements[1].model;
    for (size_t v = 0; v < 4; ++v) {
        const float* p = &painting.positions[3 * v];
        const float z = m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14];
        // 3 cm above the floor, plus the 5 cm the canvas stood in front of the object's point.
        CHECK(z == doctest::Approx(0.08f).epsilon(1e-3));
    }

    // The views see the painting through its node's pick ID.
    std::string error;
    VisionOptions vo;
    auto v = VisionRenderer::create(vo, &error);
    INFO(error);
    REQUIRE(v);
    v->setEnvironment(env);
    std::vector<sim::RenderedView> views;
    std::vector<ViewPixels> pixels;
    REQUIRE(v->renderDetailed(*sc, w->state(), {}, {0}, false, views, &pixels, &error));
    REQUIRE(views[0].perception.objects.size() == 1);
    CHECK(views[0].perception.obstacles.empty()); // the table is not in this mesh
    // The checker texture shows: floor pixels of both tones.
    int light = 0, dark = 0;
    for (size_t k = 0; k < pixels[0].ids.size(); ++k)
        if (pixels[0].ids[k] == pick::kEnv + 0) {
            const int g = pixels[0].color.data[3 * k + 1];
            light += g > 150;
            dark += g < 60;
        }
    CHECK(light > 100);
    CHECK(dark > 100);
}

}
