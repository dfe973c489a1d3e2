#include "render/vision.h"

#include <glad/gl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "render/osmesa_context.h"
#include "render/renderer.h"
#include "sim/world/state.h"

namespace crowd::render {

using sim::Vec2;
using sim::length;

namespace {

constexpr float kPi = 3.14159265358979f;

float bearingDeg(Vec2 h, Vec2 d) {
    float deg = std::atan2(h.x * d.y - h.y * d.x, h.x * d.x + h.y * d.y) * (180.0f / kPi);
    if (deg <= -180.0f) deg = 180.0f;
    return deg;
}

template <class T> void sortByDistance(std::vector<T>& v) {
    std::stable_sort(v.begin(), v.end(), [](const T& a, const T& b) { return a.distance < b.distance; });
}

} // namespace

void perceptionFromIds(const sim::Scenario& sc, const sim::SightGeometry& geometry,
                       const sim::SimState& s, const sim::PerceptionParams& params, int agent,
                       const std::vector<uint32_t>& ids, int minPixels, sim::Perception& out) {
    out = sim::Perception{};
    out.agent = agent;
    if (agent < 0 || agent >= int(s.size()) || !s.active[agent] || !std::isfinite(s.pos[agent].x) ||
        !std::isfinite(s.pos[agent].y))
        return;
    const float range = std::clamp(params.range, 0.5f, 200.0f);
    const int maxAgents = std::clamp(params.maxAgents, 0, 1000);
    // Runs of equal IDs first (views are mostly large uniform areas), then counts per ID.
    std::vector<std::pair<uint32_t, int>> runs;
    for (size_t k = 0; k < ids.size();) {
        size_t e = k + 1;
        while (e < ids.size() && ids[e] == ids[k]) ++e;
        if (ids[k] != pick::kNone) runs.push_back({ids[k], int(e - k)});
        k = e;
    }
    std::sort(runs.begin(), runs.end());
    const Vec2 p = s.pos[agent];
    const Vec2 h = sim::heading(sc, s, agent);
    const auto& friends = sc.agents[agent].friends;
    for (size_t k = 0; k < runs.size();) {
        const uint32_t id = runs[k].first;
        int count = 0;
        while (k < runs.size() && runs[k].first == id) count += runs[k++].second;
        if (count < minPixels) continue;
        const uint32_t kind = id & pick::kKindMask, index = id & pick::kIndexMask;
        if (kind == pick::kAgent && int(index) < int(s.size()) && int(index) != agent && s.active[index]) {
            const Vec2 d{s.pos[index].x - p.x, s.pos[index].y - p.y};
            const float dist = length(d);
            if (!(dist <= range)) continue;
            const bool isFriend = std::find(friends.begin(), friends.end(), int(index)) != friends.end();
            out.agents.push_back({int(index), isFriend, dist, dist > 0 ? bearingDeg(h, d) : 0.0f});
        } else if (kind == pick::kObject && index < s.objects.size()) {
            const Vec2 q = s.objects[index].position;
            const Vec2 d{q.x - p.x, q.y - p.y};
            const float dist = length(d);
            if (!(dist <= range)) continue;
            out.objects.push_back({int(index), dist, dist > 0 ? bearingDeg(h, d) : 0.0f});
        } else if (kind == pick::kObstacle && index < sc.obstacles.size()) {
            const sim::Obstacle& o = sc.obstacles[index];
            const float a = o.rotation * kPi / 180.0f;
            const Vec2 ax{std::cos(a), std::sin(a)}, ay{-ax.y, ax.x};
            const Vec2 rel{p.x - o.center.x, p.y - o.center.y};
            const float hx = o.size.x * 0.5f, hy = o.size.y * 0.5f;
            const float lx = std::clamp(rel.x * ax.x + rel.y * ax.y, -hx, hx);
            const float ly = std::clamp(rel.x * ay.x + rel.y * ay.y, -hy, hy);
            const Vec2 nearest{o.center.x + ax.x * lx + ay.x * ly, o.center.y + ax.y * lx + ay.y * ly};
            const float dist = length({nearest.x - p.x, nearest.y - p.y});
            if (!(dist <= range)) continue;
            const Vec2 toward = dist > 0 ? Vec2{nearest.x - p.x, nearest.y - p.y} : Vec2{o.center.x - p.x, o.center.y - p.y};
            const float b = (toward.x != 0 || toward.y != 0) ? bearingDeg(h, toward) : 0.0f;
            out.obstacles.push_back({int(index), dist, b});
        }
    }
    // Runs were sorted by ID, so each list's indices ascend: stable sorts break distance
    // ties by index, as the geometric perception does.
    sortByDistance(out.agents);
    if (int(out.agents.size()) > maxAgents) out.agents.resize(size_t(maxAgents));
    sortByDistance(out.obstacles);
    sortByDistance(out.objects);
    for (int k = 0; k < int(sc.locations.size()); ++k) {
        const Vec2 q = sc.locations[k].position;
        if (!sim::sees(sc, geometry, s, params, agent, q)) continue;
        const float dist = length({q.x - p.x, q.y - p.y});
        out.locations.push_back({k, dist, dist > 0 ? bearingDeg(h, {q.x - p.x, q.y - p.y}) : 0.0f});
    }
    sortByDistance(out.locations);
}

struct VisionRenderer::Impl {
    std::unique_ptr<OsMesaContext> context;
    Renderer renderer;
    Framebuffer atlas;
    int cols = 1, rows = 1;
    std::shared_ptr<const sim::EnvMesh> env;
    sim::SightGeometry geometry;
    const sim::Scenario* geometryFor = nullptr;
    std::string geometryName;
    std::vector<uint32_t> ids;
    std::vector<uint8_t> colors;
};

VisionRenderer::~VisionRenderer() {
    // The GL objects (atlas, renderer) are destroyed before the context that owns them
    // (reverse member order), with it current.
    if (mImpl && mImpl->context) mImpl->context->makeCurrent();
}

std::unique_ptr<VisionRenderer> VisionRenderer::create(const VisionOptions& options, std::string* error) {
    VisionOptions o = options;
    o.width = std::clamp(o.width, 16, 2048);
    o.height = std::clamp(o.height, 16, 2048);
    o.atlasSize = std::clamp(o.atlasSize, 64, 8192);
    o.minPixels = std::max(1, o.minPixels);
    o.eyeHeight = std::clamp(o.eyeHeight, 0.2f, 5.0f);
    std::unique_ptr<VisionRenderer> v(new VisionRenderer);
    v->mOptions = o;
    v->mImpl = std::make_unique<Impl>();
    Impl& m = *v->mImpl;
    if (!o.currentContext) {
        m.context = OsMesaContext::create(error);
        if (!m.context) return nullptr;
    }
    if (!m.renderer.init(error)) return nullptr;
    m.cols = std::max(1, o.atlasSize / o.width);
    m.rows = std::max(1, o.atlasSize / o.height);
    if (!m.atlas.create(m.cols * o.width, m.rows * o.height, error)) return nullptr;
    if (!o.saveDir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(o.saveDir, ec);
        if (ec) {
            if (error) *error = "cannot create the views folder '" + o.saveDir + "': " + ec.message();
            return nullptr;
        }
    }
    return v;
}

void VisionRenderer::setEnvironment(std::shared_ptr<const sim::EnvMesh> env) { mImpl->env = std::move(env); }

bool VisionRenderer::render(const sim::Scenario& sc, const sim::SimState& s, const sim::PerceptionParams& params,
                            const std::vector<int>& agents, bool images, std::vector<sim::RenderedView>& out,
                            std::string* error) {
    return renderDetailed(sc, s, params, agents, images, out, nullptr, error);
}

bool VisionRenderer::renderDetailed(const sim::Scenario& sc, const sim::SimState& s,
                                    const sim::PerceptionParams& params, const std::vector<int>& agents,
                                    bool images, std::vector<sim::RenderedView>& out,
                                    std::vector<ViewPixels>* pixels, std::string* error) {
    Impl& m = *mImpl;
    out.clear();
    if (pixels) pixels->clear();
    if (m.context && !m.context->makeCurrent()) {
        if (error) *error = "cannot make the vision GL context current";
        return false;
    }
    if (m.geometryFor != &sc || m.geometryName != sc.name) {
        m.geometry.build(sc);
        m.geometryFor = &sc;
        m.geometryName = sc.name;
    }
    SceneOptions so = mOptions.scene;
    so.paths = so.goals = so.locations = so.cohesionLinks = so.dialogGroups = false;
    so.speechBubbles = so.idLabels = so.objectLabels = false;
    so.trails = nullptr;
    so.env = m.env;
    const RenderScene scene = buildRenderScene(sc, s, so);
    m.renderer.upload(scene);

    const int w = mOptions.width, h = mOptions.height;
    const float fov = std::clamp(mOptions.fovDeg > 0 ? mOptions.fovDeg : params.fovDeg, 1.0f, 160.0f);
    const float range = std::clamp(params.range, 0.5f, 200.0f);
    const bool needColor = images || pixels || !mOptions.saveDir.empty();
    DrawOptions d;
    d.overlays = false;
    d.text = false;
    d.lowDetail = mOptions.width * mOptions.height <= 320 * 240;
    const int perBatch = m.cols * m.rows;
    out.resize(agents.size());
    if (pixels) pixels->resize(agents.size());
    std::vector<Pixels> tiles;
    std::vector<uint32_t> tileIds(size_t(w) * h);

    for (size_t first = 0; first < agents.size(); first += size_t(perBatch)) {
        const int n = int(std::min(agents.size() - first, size_t(perBatch)));
        const int usedRows = (n + m.cols - 1) / m.cols;
        m.atlas.bind();
        // Each view draws only the agents that can appear in it (in range, inside the field
        // of view widened by a body's angular size), uploaded back to back for the batch:
        // a crowd costs triangles per view, not per agent in the scene.
        std::vector<SceneAgent> candidates;
        std::vector<std::pair<int, int>> ranges(static_cast<size_t>(n));
        const float halfFov = fov * 0.5f * kPi / 180.0f;
        for (int k = 0; k < n; ++k) {
            const int a = agents[first + size_t(k)];
            ranges[size_t(k)].first = int(candidates.size());
            if (a < 0 || a >= int(s.size())) continue;
            const Vec2 p = s.pos[a], hd = sim::heading(sc, s, a);
            for (const SceneAgent& other : scene.agents) {
                if (other.index == a) continue;
                const Vec2 dv{other.position.x - p.x, other.position.y - p.y};
                const float dist = length(dv);
                const float reach = other.radius + 0.3f; // body and nose, with a margin
                if (dist > range + reach) continue;
                if (dist > reach) {
                    const float angle = std::fabs(std::atan2(hd.x * dv.y - hd.y * dv.x, hd.x * dv.x + hd.y * dv.y));
                    if (angle > halfFov + std::asin(std::min(1.0f, reach / dist)) + 0.02f) continue;
                }
                candidates.push_back(other);
            }
            ranges[size_t(k)].second = int(candidates.size()) - ranges[size_t(k)].first;
        }
        m.renderer.uploadAgents(candidates);
        m.renderer.clearAll(d.sky, m.atlas.width(), usedRows * h);
        d.clear = false;
        for (int k = 0; k < n; ++k) {
            const int a = agents[first + size_t(k)];
            const int tx = (k % m.cols) * w, ty = (k / m.cols) * h;
            if (a < 0 || a >= int(s.size())) continue;
            const Camera cam = eyeCamera(s.pos[a], sim::heading(sc, s, a), mOptions.eyeHeight, fov,
                                         float(w) / float(h), range);
            d.skipAgent = a;
            d.agentFirst = ranges[size_t(k)].first;
            d.agentCount = ranges[size_t(k)].second;
            m.renderer.drawUploaded(cam, tx, ty, w, h, d);
        }
        m.atlas.readIds(m.ids, usedRows * h);
        if (needColor) m.atlas.readColorRaw(m.colors, usedRows * h);
        const int stride = m.atlas.width();
        tiles.assign(size_t(n), Pixels{});
        for (int k = 0; k < n; ++k) {
            const int a = agents[first + size_t(k)];
            const int tx = (k % m.cols) * w, ty = (k / m.cols) * h;
            // Rows from the top, as images are stored.
            for (int r = 0; r < h; ++r)
                std::copy_n(&m.ids[size_t(ty + h - 1 - r) * stride + tx], w, &tileIds[size_t(r) * w]);
            sim::RenderedView& v = out[first + size_t(k)];
            v.agent = a;
            perceptionFromIds(sc, m.geometry, s, params, a, tileIds, mOptions.minPixels, v.perception);
            if (needColor) {
                Pixels& px = tiles[size_t(k)];
                px.width = w;
                px.height = h;
                px.channels = 3;
                px.data.resize(size_t(w) * h * 3);
                for (int r = 0; r < h; ++r) {
                    const uint8_t* src = &m.colors[(size_t(ty + h - 1 - r) * stride + tx) * 4];
                    uint8_t* dst = &px.data[size_t(r) * w * 3];
                    for (int c = 0; c < w; ++c) {
                        dst[3 * c] = src[4 * c];
                        dst[3 * c + 1] = src[4 * c + 1];
                        dst[3 * c + 2] = src[4 * c + 2];
                    }
                }
            }
            if (pixels) {
                ViewPixels& vp = (*pixels)[first + size_t(k)];
                vp.agent = a;
                vp.ids = tileIds;
            }
        }
        if (images || !mOptions.saveDir.empty()) {
            // PNG encoding split over this thread and one more; each view's bytes depend only
            // on its pixels, so the split changes nothing.
            std::vector<std::vector<uint8_t>> pngs(static_cast<size_t>(n));
            auto encode = [&](int from, int to) {
                for (int k = from; k < to; ++k) pngs[size_t(k)] = encodePng(tiles[size_t(k)], mOptions.pngLevel);
            };
            if (mOptions.encodeThread && n > 1) {
                std::thread helper(encode, n / 2, n);
                encode(0, n / 2);
                helper.join();
            } else {
                encode(0, n);
            }
            for (int k = 0; k < n; ++k) {
                const int a = agents[first + size_t(k)];
                if (!mOptions.saveDir.empty() && a >= 0 && a < int(sc.agents.size())) {
                    char name[64];
                    std::snprintf(name, sizeof name, "f%06lld_a%d.png", (long long)s.frame, sc.agents[a].id);
                    const std::string path = (std::filesystem::path(mOptions.saveDir) / name).string();
                    FILE* f = std::fopen(path.c_str(), "wb");
                    const bool ok = f && std::fwrite(pngs[size_t(k)].data(), 1, pngs[size_t(k)].size(), f) ==
                                             pngs[size_t(k)].size();
                    if (f && std::fclose(f) != 0) f = nullptr;
                    if (!ok || !f) {
                        if (error) *error = "failed writing view " + path;
                        return false;
                    }
                }
                if (images) {
                    auto img = std::make_shared<sim::Image>();
                    img->width = w;
                    img->height = h;
                    img->png = std::move(pngs[size_t(k)]);
                    out[first + size_t(k)].image = std::move(img);
                }
            }
        }
        if (pixels)
            for (int k = 0; k < n; ++k) (*pixels)[first + size_t(k)].color = std::move(tiles[size_t(k)]);
        mViews += n;
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    return true;
}

} // namespace crowd::render
