// crowdsim bench vision: first-person views per second (render, ID read-back, perception
// from the IDs, PNG encoding) at two sizes, and overview frames per second for --video.
#include <glad/gl.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "render/osmesa_context.h"
#include "render/renderer.h"
#include "render/vision.h"
#include "sim/world/world.h"

namespace crowd::app {

using namespace crowd::sim;
using Clock = std::chrono::steady_clock;

namespace {

/// A 40 m x 30 m gallery: two partition walls, benches, eight paintings, agents spread out.
Scenario visionScene(int agents, uint64_t seed) {
    Scenario sc;
    sc.name = "bench vision";
    sc.bounds = {{0, 0}, {40, 30}};
    sc.params.seed = seed;
    sc.walls.push_back({"partition west", {{13, 0}, {13, 20}}, 0.3f, 4.0f});
    sc.walls.push_back({"partition east", {{27, 10}, {27, 30}}, 0.3f, 4.0f});
    for (int k = 0; k < 3; ++k) {
        Obstacle o;
        o.name = "bench " + std::to_string(k);
        o.center = {6.5f + 13.5f * float(k), 15};
        o.size = {2, 0.6f};
        o.height = 0.45f;
        sc.obstacles.push_back(o);
    }
    for (int k = 0; k < 8; ++k) {
        SceneObject p;
        p.name = "painting " + std::to_string(k);
        p.kind = "painting";
        p.position = {2.5f + 5.0f * float(k), 29.8f};
        p.size = {1.5f, 1.2f};
        p.elevation = 1.6f;
        p.facing = -90;
        sc.objects.push_back(p);
    }
    Location L;
    L.name = "centre";
    L.position = {20, 15};
    sc.locations.push_back(L);
    Rng rng{seed * 31 + 7};
    for (int i = 0; i < agents; ++i) {
        AgentDef a;
        a.id = i;
        a.name = "Agent " + std::to_string(i);
        a.role = i % 10 == 0 ? "staff" : "visitor";
        a.position = {float(1 + rng.uniform() * 38), float(1 + rng.uniform() * 28)};
        a.goal = 0;
        sc.agents.push_back(a);
    }
    return sc;
}

} // namespace

int benchVision(int agents, int rounds, uint64_t seed, bool json) {
    auto scenario = std::make_shared<const Scenario>(visionScene(agents, seed));
    const Scenario& sc = *scenario;
    std::string error;
    auto world = World::create(scenario, &error);
    if (!world) {
        std::fprintf(stderr, "crowdsim bench: %s\n", error.c_str());
        return 1;
    }
    for (int f = 0; f < 10; ++f) world->step(); // everyone walking, headings set
    const SimState& s = world->state();
    std::vector<int> all;
    for (size_t i = 0; i < s.size(); ++i) all.push_back(int(i));
    PerceptionParams params;

    nlohmann::ordered_json out;
    out["bench"] = "vision";
    out["agents"] = agents;
    out["rounds"] = rounds;
    const int sizes[2][2] = {{160, 120}, {320, 240}};
    for (const auto& size : sizes) {
        render::VisionOptions vo;
        vo.width = size[0];
        vo.height = size[1];
        auto v = render::VisionRenderer::create(vo, &error);
        if (!v) {
            std::fprintf(stderr, "crowdsim bench: %s\n", error.c_str());
            return 1;
        }
        std::vector<RenderedView> views;
        size_t pngBytes = 0;
        double seconds[2] = {0, 0}, cpuSeconds = 0;
        for (int withPng = 0; withPng < 2; ++withPng) {
            v->render(sc, s, params, all, withPng != 0, views, &error); // warm-up
            const std::clock_t c0 = std::clock();
            const auto t0 = Clock::now();
            for (int r = 0; r < rounds; ++r)
                if (!v->render(sc, s, params, all, withPng != 0, views, &error)) {
                    std::fprintf(stderr, "crowdsim bench: %s\n", error.c_str());
                    return 1;
                }
            seconds[withPng] = std::chrono::duration<double>(Clock::now() - t0).count();
            if (withPng) cpuSeconds = double(std::clock() - c0) / CLOCKS_PER_SEC;
        }
        for (const auto& view : views) pngBytes += view.image ? view.image->png.size() : 0;
        const double n = double(rounds) * double(all.size());
        const std::string key = std::to_string(size[0]) + "x" + std::to_string(size[1]);
        out[key] = {{"views_per_second", n / seconds[1]},
                    {"views_per_second_without_png", n / seconds[0]},
                    {"cpu_ms_per_view", cpuSeconds * 1000 / n},
                    {"mean_png_bytes", views.empty() ? 0.0 : double(pngBytes) / double(views.size())},
                    {"views_per_batch", (vo.atlasSize / vo.width) * (vo.atlasSize / vo.height)}};
        if (!json)
            std::printf("views %s: %.0f views/s with ID read-back, perception and PNG (%.0f views/s without "
                        "PNG; %.2f ms CPU per view, all threads), %.1f KB per PNG, %d views per batch\n",
                        key.c_str(), n / seconds[1], n / seconds[0], cpuSeconds * 1000 / n,
                        views.empty() ? 0.0 : double(pngBytes) / double(views.size()) / 1024.0,
                        (vo.atlasSize / vo.width) * (vo.atlasSize / vo.height));
    }

    // Overview frames as --video renders them: scene build, draw, colour read-back.
    auto ctx = render::OsMesaContext::create(&error);
    render::Renderer renderer;
    render::Framebuffer fb;
    if (!ctx || !renderer.init(&error) || !fb.create(1280, 720, &error)) {
        std::fprintf(stderr, "crowdsim bench: %s\n", error.c_str());
        return 1;
    }
    const render::Camera cam = render::overviewCamera(sc.bounds, 1280.0f / 720.0f);
    render::SceneOptions so;
    so.goals = true;
    render::Pixels px;
    const int frames = std::max(10, rounds * 5);
    double encodeSeconds = 0;
    const auto t0 = Clock::now();
    for (int f = 0; f < frames; ++f) {
        fb.bind();
        renderer.draw(render::buildRenderScene(sc, s, so), cam, 0, 0, 1280, 720, {});
        fb.readColor(0, 0, 1280, 720, px);
        if (f == 0) {
            const auto e0 = Clock::now();
            render::encodePng(px, 1);
            encodeSeconds = std::chrono::duration<double>(Clock::now() - e0).count();
        }
    }
    const double overview = double(frames) / std::chrono::duration<double>(Clock::now() - t0).count();
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    out["overview_1280x720_frames_per_second"] = overview;
    out["overview_png_frame_ms"] = encodeSeconds * 1000;
    out["gl_version"] = ctx->version();
    out["gl_renderer"] = ctx->renderer();
    if (json) std::printf("%s\n", out.dump(2).c_str());
    else
        std::printf("overview 1280x720: %.1f frames/s (scene, draw, read-back; a PNG frame adds %.0f ms, "
                    "ffmpeg encodes in its own process)\n%d agents, %d rounds, %s on %s\n",
                    overview, encodeSeconds * 1000, agents, rounds, ctx->version().c_str(), ctx->renderer().c_str());
    return 0;
}

} // namespace crowd::app
