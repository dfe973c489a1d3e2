// render/view_worker and the PNG-encoding thread of render/vision: the two render threads
// besides the sim's. Runs in the normal suite and, in the ThreadSanitizer build, as
// tsan_render_threads (CROWD_TSAN_SUITES).
#include <doctest/doctest.h>

#include <thread>

#include "render/osmesa_context.h"
#include "render/renderer.h"
#include "render/snapshot_scene.h"
#include "render/view_worker.h"
#include "render/vision.h"
#include "sim/world/snapshot.h"
#include "tests/support.h"

using namespace crowd;

namespace {

const char* kRoom = R"({"version": 1, "name": "views",
  "environment": {"bounds": {"min": [0, 0], "max": [16, 12]},
    "obstacles": [{"name": "pillar", "center": [8, 6], "size": [2, 2]}],
    "locations": [{"name": "w", "position": [2, 6]}, {"name": "e", "position": [14, 6]}]},
  "agents": [
    {"id": 0, "name": "a0", "position": [2, 3], "goal": "e"}, {"id": 1, "name": "a1", "position": [14, 3], "goal": "w"},
    {"id": 2, "name": "a2", "position": [2, 9], "goal": "e"}, {"id": 3, "name": "a3", "position": [14, 9], "goal": "w"},
    {"id": 4, "name": "a4", "position": [4, 6], "goal": "e"}, {"id": 5, "name": "a5", "position": [12, 6], "goal": "w"},
    {"id": 6, "name": "a6", "position": [5, 2], "goal": "e"}, {"id": 7, "name": "a7", "position": [11, 10], "goal": "w"}]})";

/// Sum of absolute differences between two same-sized images (0: identical).
long long difference(const render::Pixels& a, const render::Pixels& b) {
    if (a.data.size() != b.data.size()) return -1;
    long long d = 0;
    for (size_t i = 0; i < a.data.size(); ++i) d += std::abs(int(a.data[i]) - int(b.data[i]));
    return d;
}

/// True when the image is not one flat colour (something was drawn into it).
bool hasDetail(const render::Pixels& p) {
    for (size_t i = 4; i < p.data.size(); ++i)
        if (p.data[i] != p.data[i % 4]) return true;
    return false;
}

} // namespace

TEST_SUITE("render_threads") {

TEST_CASE("the view worker renders in its context while another context draws, pixel for pixel as drawn directly") {
    auto sc = test::inlineScene(kRoom);
    auto w = test::world(sc);
    sim::SnapshotBuilder snaps;
    std::string error;
    // The worker's context first: creating a context makes it current, and the UI's must
    // be the one current on this thread.
    auto workerContext = render::OsMesaContext::create(&error);
    INFO(error);
    REQUIRE(workerContext);
    auto uiContext = render::OsMesaContext::create(&error);
    REQUIRE(uiContext);
    std::mutex glLock;
    render::Renderer ui;
    render::Framebuffer uiFb;
    {
        std::lock_guard<std::mutex> gl(glLock);
        REQUIRE(ui.init(&error));
        REQUIRE(uiFb.create(480, 270, &error));
    }
    const render::ViewSize size{160, 120};
    struct Taken {
        render::Pixels px;
        std::shared_ptr<const sim::Snapshot> snap;
        int agent;
    };
    std::vector<Taken> taken;
    {
        render::ViewWorker worker(
            [&](bool bind) { return bind ? workerContext->makeCurrent() : render::OsMesaContext::release(); },
            size, glLock);
        // The UI loop: step the world, draw the overview under the GL lock, ask for the
        // next agent's view, pick up what is done. It ends on views taken, not on time.
        std::vector<std::shared_ptr<const sim::Snapshot>> asked(sc->agents.size());
        int next = 0, uiFrames = 0;
        // Bounded, so a worker that stalls fails the test instead of hanging it.
        for (int steps = 0; taken.size() < 12; ++steps) {
            REQUIRE(steps < 20000);
            w->step();
            auto snap = snaps.build(*w, sim::RunStatus{}, {});
            {
                std::lock_guard<std::mutex> gl(glLock);
                const sim::SimState s = render::drawableState(*snap);
                const render::RenderScene scene = render::buildRenderScene(*sc, s, render::SceneOptions{});
                const render::Camera top = render::overviewCamera(sc->bounds, 480.0f / 270.0f);
                uiFb.bind();
                ui.draw(scene, top, 0, 0, 480, 270, render::DrawOptions{});
                ++uiFrames;
            }
            render::Pixels px;
            int64_t frame = -1;
            int agent = -1;
            if (worker.take(px, &frame, &agent)) {
                REQUIRE(agent >= 0);
                REQUIRE(asked[size_t(agent)]);
                CHECK(frame == asked[size_t(agent)]->frame);
                taken.push_back({std::move(px), asked[size_t(agent)], agent});
            }
            // The next agent's view is asked for once the last one asked for came back,
            // and every 4th UI frame regardless: then it replaces a request not yet
            // started, as the app's asks 8 times a second do.
            if (taken.size() + 1 >= size_t(next) || uiFrames % 4 == 0) {
                const int a = next++ % int(sc->agents.size());
                asked[size_t(a)] = snap;
                worker.request(snap, a);
            }
            if (!worker.error().empty()) FAIL(worker.error());
            std::this_thread::yield();
        }
        CHECK(worker.rendered() >= 12);
        MESSAGE(uiFrames << " UI frames drawn while " << worker.rendered() << " views were rendered");
    } // the worker stops and releases its context
    // Each view, drawn again here from its snapshot, is the worker's pixel for pixel.
    std::lock_guard<std::mutex> gl(glLock);
    REQUIRE(uiContext->makeCurrent());
    render::Framebuffer fb;
    REQUIRE(fb.create(size.width, size.height, &error));
    for (const Taken& t : taken) {
        CHECK(t.px.width == size.width);
        CHECK(t.px.height == size.height);
        CHECK(t.px.channels == 4);
        CHECK(hasDetail(t.px));
        render::AgentView view;
        REQUIRE(render::prepareAgentView(*t.snap, t.agent, size, &view));
        render::Pixels direct;
        render::drawAgentView(view, ui, fb, size, direct);
        CHECK(difference(direct, t.px) == 0);
    }
    // Out of range: nothing to draw.
    render::AgentView none;
    CHECK_FALSE(render::prepareAgentView(*taken.front().snap, 99, size, &none));
}

TEST_CASE("PNGs encoded on a second thread are the bytes encoded on one") {
    auto sc = test::scene("museum.json");
    auto w = test::world(sc);
    for (int f = 0; f < 30; ++f) w->step();
    std::vector<int> agents;
    for (int a = 0; a < int(sc->agents.size()) && agents.size() < 24; ++a) agents.push_back(a);
    REQUIRE(agents.size() >= 8);
    std::string error;
    std::vector<sim::RenderedView> two, one;
    for (bool thread : {true, false}) {
        render::VisionOptions vo;
        vo.encodeThread = thread;
        // Several batches, so the encoding thread is started and joined more than once.
        vo.atlasSize = 4 * vo.width;
        auto v = render::VisionRenderer::create(vo, &error);
        INFO(error);
        REQUIRE(v);
        std::vector<sim::RenderedView>& out = thread ? two : one;
        REQUIRE(v->render(*sc, w->state(), sim::PerceptionParams{}, agents, true, out, &error));
    }
    REQUIRE(two.size() == agents.size());
    REQUIRE(one.size() == agents.size());
    for (size_t k = 0; k < agents.size(); ++k) {
        REQUIRE(two[k].image);
        REQUIRE(one[k].image);
        CHECK(two[k].agent == agents[k]);
        CHECK(two[k].image->png.size() > 100);
        CHECK(two[k].image->png == one[k].image->png);
        CHECK(two[k].perception.agents.size() == one[k].perception.agents.size());
    }
}

} // TEST_SUITE
