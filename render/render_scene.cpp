#include "render/render_scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "sim/minds/grouping.h"
#include "sim/perception/perception.h"
#include "sim/world/state.h"

namespace crowd::render {

using sim::Vec2;

namespace {

constexpr float kPi = 3.14159265358979f;

uint32_t hashString(const std::string& s) {
    uint32_t h = 2166136261u;
    for (unsigned char c : s) h = (h ^ c) * 16777619u;
    return h;
}

Color hsv(float h, float s, float v) {
    h = h - std::floor(h);
    const float i = std::floor(h * 6), f = h * 6 - i;
    const float p = v * (1 - s), q = v * (1 - f * s), t = v * (1 - (1 - f) * s);
    switch (int(i) % 6) {
    case 0: return {v, t, p, 1};
    case 1: return {q, v, p, 1};
    case 2: return {p, v, t, 1};
    case 3: return {p, q, v, 1};
    case 4: return {t, p, v, 1};
    default: return {v, p, q, 1};
    }
}

// The colours buildRenderScene() gives and colorLegend() explains.
constexpr Color kStaff{0.95f, 0.55f, 0.10f, 1}, kVisitor{0.20f, 0.45f, 0.90f, 1};
constexpr Color kTalking{0.95f, 0.80f, 0.15f, 1}, kArrived{0.25f, 0.70f, 0.30f, 1};
constexpr Color kWalking = kVisitor, kStanding{0.55f, 0.55f, 0.58f, 1}, kAlone{0.6f, 0.6f, 0.62f, 1};
constexpr Color kDialogRing{1.0f, 0.85f, 0.2f, 0.85f};
constexpr Color kLocationOpen{0.3f, 0.3f, 0.35f, 0.5f}, kLocationClosed{0.8f, 0.2f, 0.2f, 0.6f};
constexpr Color kMeasurement{0.05f, 0.55f, 0.55f, 0.8f}; ///< Measurement lines and areas.

Color groupColor(int group) { return hsv(float(group) * 0.618034f, 0.7f, 0.9f); }

constexpr Color kKnows{0.15f, 0.80f, 0.35f, 1}, kKnowsNot{0.55f, 0.55f, 0.58f, 1};

// The four temperaments (Keirsey's grouping of the MBTI types) each a hue: analysts NT
// purple, diplomats NF green, sentinels SJ blue, explorers SP yellow; within one, the four
// types differ in shade (introverts darker, and J types more saturated than P types).
Color mbtiColor(int type) {
    const char* t = sim::kMbtiTypes[size_t(type) % 16];
    const bool n = t[1] == 'N', intro = t[0] == 'I', judging = t[3] == 'J';
    const float hue = n ? (t[2] == 'T' ? 0.78f : 0.36f) : (judging ? 0.60f : 0.13f);
    return hsv(hue, judging ? 0.80f : 0.55f, intro ? 0.70f : 0.95f);
}

bool knowsFact(const sim::SimState& s, int i, int fact) {
    if (fact < 0 || size_t(i) >= s.knows.size()) return false;
    return std::binary_search(s.knows[size_t(i)].begin(), s.knows[size_t(i)].end(), fact);
}

bool sameColor(const Color& a, const Color& b) { return a.r == b.r && a.g == b.g && a.b == b.b; }

Color withAlpha(Color c, float a) {
    c.a = a;
    return c;
}

SceneLine ring(Vec2 c, float radius, float width, Color color, float z = 0.02f) {
    SceneLine l;
    const int n = std::clamp(int(radius * 24), 16, 96);
    for (int k = 0; k < n; ++k) {
        const float a = 2 * kPi * float(k) / float(n);
        l.points.push_back({c.x + radius * std::cos(a), c.y + radius * std::sin(a)});
    }
    l.closed = true;
    l.width = width;
    l.color = color;
    l.z = z;
    return l;
}

/// Groups walking together: agents linked both ways as cohesion neighbours within 3 m (the
/// same relation as metrics.csv's walking_groups). Returns each agent's group root, or -1.
std::vector<int> walkingGroups(const sim::SimState& s) {
    const int n = int(s.size());
    std::vector<int> parent(n);
    for (int i = 0; i < n; ++i) parent[i] = i;
    auto root = [&](int a) {
        while (parent[a] != a) a = parent[a] = parent[parent[a]];
        return a;
    };
    for (int i = 0; i < n; ++i) {
        if (!s.active[i]) continue;
        for (int j : s.cohesion[i]) {
            if (j <= i || j >= n || !s.active[j]) continue;
            const auto& back = s.cohesion[j];
            const float dx = s.pos[i].x - s.pos[j].x, dy = s.pos[i].y - s.pos[j].y;
            if (std::find(back.begin(), back.end(), i) != back.end() && dx * dx + dy * dy < 9.0f)
                parent[root(i)] = root(j);
        }
    }
    std::vector<int> size(n, 0), out(n, -1);
    for (int i = 0; i < n; ++i) ++size[root(i)];
    for (int i = 0; i < n; ++i)
        if (size[root(i)] >= 2) out[i] = root(i);
    return out;
}

} // namespace

void orderTextsForDeclutter(RenderScene& scene, float x, float y) {
    auto d2 = [&](const SceneText& t) { return (t.x - x) * (t.x - x) + (t.y - y) * (t.y - y); };
    std::stable_sort(scene.texts.begin(), scene.texts.end(), [&](const SceneText& a, const SceneText& b) {
        if (a.emphasis != b.emphasis) return a.emphasis;
        return a.bubble != b.bubble ? a.bubble : d2(a) < d2(b);
    });
}

Color roleColor(const std::string& role) {
    // Staff and visitors, however a scene words them, get the two reserved colours.
    if (role.find("staff") != std::string::npos) return kStaff;
    if (role.find("visitor") != std::string::npos) return kVisitor;
    return hsv(float(hashString(role) % 1000) / 1000.0f, 0.65f, 0.85f);
}

void Trails::record(const sim::SimState& s) {
    if (mRings.size() != s.size()) {
        mRings.assign(s.size(), {});
        mHeads.assign(s.size(), 0);
    }
    for (size_t i = 0; i < s.size(); ++i) {
        if (!s.active[i]) continue;
        auto& r = mRings[i];
        if (int(r.size()) < mCapacity) {
            r.push_back(s.pos[i]);
        } else {
            r[mHeads[i]] = s.pos[i];
            mHeads[i] = (mHeads[i] + 1) % mCapacity;
        }
    }
}

std::vector<Vec2> Trails::points(int agent) const {
    std::vector<Vec2> out;
    if (agent < 0 || agent >= int(mRings.size())) return out;
    const auto& r = mRings[agent];
    for (size_t k = 0; k < r.size(); ++k) out.push_back(r[(mHeads[agent] + k) % r.size()]);
    return out;
}

RenderScene buildRenderScene(const sim::Scenario& sc, const sim::SimState& s, const SceneOptions& o) {
    RenderScene rs;
    rs.bounds = sc.bounds;
    rs.env = o.env;

    // Environment primitives, unless a mesh stands in for them (it still gets the floor
    // outline's ID-free backdrop from the mesh itself).
    if (!rs.env) {
        std::vector<sim::Rect> floors = sc.floor;
        if (floors.empty()) floors.push_back(sc.bounds);
        for (const sim::Rect& r : floors) {
            SceneBox b;
            b.center = {(r.min.x + r.max.x) * 0.5f, (r.min.y + r.max.y) * 0.5f};
            b.size = {r.max.x - r.min.x, r.max.y - r.min.y};
            b.bottom = -0.05f;
            b.height = 0.05f;
            b.color = {0.78f, 0.76f, 0.70f, 1};
            rs.boxes.push_back(b);
        }
        for (size_t w = 0; w < sc.walls.size(); ++w) {
            const sim::Wall& wall = sc.walls[w];
            for (size_t k = 0; k + 1 < wall.points.size(); ++k) {
                const Vec2 a = wall.points[k], c = wall.points[k + 1];
                const float dx = c.x - a.x, dy = c.y - a.y, len = std::sqrt(dx * dx + dy * dy);
                if (len <= 0) continue;
                SceneBox b;
                b.center = {(a.x + c.x) * 0.5f, (a.y + c.y) * 0.5f};
                // Extended by the thickness so the segments of a polyline meet at corners.
                b.size = {len + wall.thickness, wall.thickness};
                b.rotation = std::atan2(dy, dx);
                b.height = wall.height;
                b.color = {0.90f, 0.88f, 0.84f, 1};
                b.id = pick::kWall + uint32_t(w);
                rs.boxes.push_back(b);
            }
        }
        // The bounds are the world's outer walls (Scenario::bounds), drawn just outside them.
        float outerHeight = o.outerWallHeight;
        if (outerHeight <= 0) {
            outerHeight = 2.5f;
            for (const sim::Wall& wall : sc.walls) outerHeight = std::max(outerHeight, wall.height);
        }
        const sim::Rect& bd = sc.bounds;
        const float t = 0.2f, bw = bd.max.x - bd.min.x, bh = bd.max.y - bd.min.y;
        const Vec2 centers[4] = {{(bd.min.x + bd.max.x) * 0.5f, bd.min.y - t * 0.5f},
                                 {(bd.min.x + bd.max.x) * 0.5f, bd.max.y + t * 0.5f},
                                 {bd.min.x - t * 0.5f, (bd.min.y + bd.max.y) * 0.5f},
                                 {bd.max.x + t * 0.5f, (bd.min.y + bd.max.y) * 0.5f}};
        const Vec2 sizes[4] = {{bw + 2 * t, t}, {bw + 2 * t, t}, {t, bh}, {t, bh}};
        for (int k = 0; k < 4; ++k) {
            SceneBox b;
            b.center = centers[k];
            b.size = sizes[k];
            b.height = outerHeight;
            b.color = {0.84f, 0.82f, 0.78f, 1};
            b.id = pick::kWall + pick::kIndexMask; // not a Scenario::walls entry
            rs.boxes.push_back(b);
        }
        for (size_t k = 0; k < sc.obstacles.size(); ++k) {
            const sim::Obstacle& ob = sc.obstacles[k];
            SceneBox b;
            b.center = ob.center;
            b.size = ob.size;
            b.rotation = ob.rotation * kPi / 180.0f;
            b.height = ob.height;
            b.color = {0.55f, 0.38f, 0.24f, 1};
            b.id = pick::kObstacle + uint32_t(k);
            rs.boxes.push_back(b);
        }
    }

    // Environment primitives: a node named like a scene object belongs to it and moves with
    // its state (translated by the object's displacement; laid flat, face up, when it has
    // fallen, as the pictures below are).
    std::vector<uint8_t> objectInMesh(s.objects.size(), 0);
    if (rs.env) {
        for (size_t k = 0; k < rs.env->primitives.size(); ++k) {
            EnvPlacement pl;
            pl.id = pick::kEnv + uint32_t(k);
            const std::string& node = rs.env->primitives[k].node;
            for (size_t j = 0; j < s.objects.size() && j < sc.objects.size(); ++j) {
                if (node.empty() || node != sc.objects[j].name) continue;
                objectInMesh[j] = 1;
                pl.id = pick::kObject + uint32_t(j);
                const sim::SceneObject &was = sc.objects[j], &now = s.objects[j];
                const glm::vec3 from(was.position.x, was.position.y, was.elevation);
                glm::vec3 to(now.position.x, now.position.y, now.elevation);
                glm::mat4 m(1);
                const bool fallen = now.elevation < now.size.y * 0.5f && !(was.elevation < was.size.y * 0.5f);
                if (fallen) to.z = 0.03f;
                m = glm::translate(m, to);
                if (fallen) {
                    const float f = was.facing * kPi / 180.0f;
                    m = glm::rotate(m, -kPi * 0.5f, glm::vec3(-std::sin(f), std::cos(f), 0));
                }
                m = glm::translate(m, -from);
                std::memcpy(pl.model, glm::value_ptr(m), sizeof pl.model);
                break;
            }
            rs.envPlacements.push_back(pl);
        }
    }

    for (size_t k = 0; k < s.objects.size(); ++k) {
        const sim::SceneObject& ob = s.objects[k];
        ScenePicture p;
        p.position = ob.position;
        p.facing = ob.facing * kPi / 180.0f;
        p.width = ob.size.x;
        p.height = ob.size.y;
        p.elevation = ob.elevation;
        // An object whose centre is lower than half its height cannot hang upright: it lies
        // on the floor, face up (the fallen painting).
        if (ob.elevation < ob.size.y * 0.5f) {
            p.tilt = kPi * 0.5f;
            p.elevation = 0.03f;
        }
        const float hue = float(hashString(ob.name) % 1000) / 1000.0f;
        p.canvas = hsv(hue, 0.6f, 0.75f);
        p.accent = hsv(hue + 0.45f, 0.7f, 0.95f);
        p.id = pick::kObject + uint32_t(k);
        if (o.objectLabels) {
            SceneText t;
            t.x = ob.position.x;
            t.y = ob.position.y;
            t.z = p.elevation + (p.tilt > 0 ? 0.3f : ob.size.y * 0.5f + 0.25f);
            t.text = ob.name;
            t.color = {1, 1, 1, 1};
            rs.texts.push_back(std::move(t));
        }
        if (!objectInMesh[k]) rs.pictures.push_back(p);
    }

    const int n = int(s.size());
    const int interval = std::max(1, sc.params.decisionInterval);
    const int bubbleFrames = o.bubbleFrames > 0 ? o.bubbleFrames : interval;
    auto talking = [&](int i) {
        return s.lastDialogFrame.size() == size_t(n) && s.lastDialogFrame[i] >= 0 &&
               s.frame - s.lastDialogFrame[i] < bubbleFrames;
    };
    std::vector<int> groupOf;
    if (o.colorBy == ColorBy::Group) groupOf = walkingGroups(s);

    std::set<uint64_t> goalRings; // (goal, colour) drawn already
    for (int i = 0; i < n; ++i) {
        if (!s.active[i] || !std::isfinite(s.pos[i].x) || !std::isfinite(s.pos[i].y)) continue;
        SceneAgent a;
        a.position = s.pos[i];
        a.heading = sim::heading(sc, s, i);
        a.radius = sc.agents[i].body.radius;
        a.index = i;
        a.id = sc.agents[i].id;
        switch (o.colorBy) {
        case ColorBy::Role: a.color = roleColor(sc.agents[i].role); break;
        case ColorBy::State: {
            const float speed = std::sqrt(s.vel[i].x * s.vel[i].x + s.vel[i].y * s.vel[i].y);
            if (talking(i)) a.color = kTalking;
            else if (s.arrived[i]) a.color = kArrived;
            else if (speed > sim::sight::kWalkingSpeed) a.color = kWalking;
            else a.color = kStanding;
            break;
        }
        case ColorBy::Group: a.color = groupOf[i] < 0 ? kAlone : groupColor(groupOf[i]); break;
        case ColorBy::Mbti: a.color = mbtiColor(sc.agents[i].mbti); break;
        case ColorBy::Knows: a.color = knowsFact(s, i, o.knowsFact) ? kKnows : kKnowsNot; break;
        }
        if (i == o.selectedAgent) {
            // Lightened toward white, and ringed: white outside dark, visible on any floor.
            a.color = {a.color.r + (1 - a.color.r) * 0.45f, a.color.g + (1 - a.color.g) * 0.45f,
                       a.color.b + (1 - a.color.b) * 0.45f, a.color.a};
            rs.lines.push_back(ring(a.position, a.radius + 0.12f, 0.07f, {0.05f, 0.05f, 0.08f, 0.9f}, 0.035f));
            rs.lines.push_back(ring(a.position, a.radius + 0.2f, 0.08f, {1, 1, 1, 1}, 0.04f));
        }
        rs.agents.push_back(a);

        if (o.paths && i < int(s.path.size())) {
            const sim::AgentPath& p = s.path[i];
            if (p.next < int(p.points.size()) && !s.arrived[i]) {
                SceneLine l;
                l.points.push_back(s.pos[i]);
                for (size_t k = size_t(p.next); k < p.points.size(); ++k) l.points.push_back(p.points[k]);
                l.width = 0.06f;
                l.color = withAlpha(a.color, 0.8f);
                rs.lines.push_back(std::move(l));
            }
        }
        // One ring per goal and colour, however many walk to it (a thousand agents drew a
        // thousand coincident rings).
        if (o.goals && s.goal[i] >= 0 && !s.arrived[i]) {
            const uint64_t key = uint64_t(uint32_t(s.goal[i])) << 32 |
                                 (uint32_t(a.color.r * 255) << 16 | uint32_t(a.color.g * 255) << 8 | uint32_t(a.color.b * 255));
            if (goalRings.insert(key).second) {
                const sim::Location& L = sc.locations[s.goal[i]];
                rs.lines.push_back(ring(L.position, std::max(0.3f, L.radius * 0.9f), 0.06f, withAlpha(a.color, 0.8f), 0.03f));
            }
        }
        if (o.cohesionLinks)
            for (int j : s.cohesion[i]) {
                if (j < 0 || j >= n || !s.active[j]) continue;
                SceneLine l;
                l.points = {s.pos[i], s.pos[j]};
                l.width = 0.05f;
                l.z = 0.05f;
                l.color = {0.85f, 0.25f, 0.75f, 0.9f};
                rs.lines.push_back(std::move(l));
            }
        if (o.trails) {
            SceneLine l;
            l.points = o.trails->points(i);
            if (l.points.size() >= 2) {
                l.width = 0.04f;
                l.color = withAlpha(a.color, 0.5f);
                rs.lines.push_back(std::move(l));
            }
        }
        if (o.idLabels) {
            SceneText t;
            t.x = s.pos[i].x;
            t.y = s.pos[i].y;
            t.z = 1.95f;
            t.text = std::to_string(sc.agents[i].id);
            if (i == o.emphasisAgent) {
                t.emphasis = true;
                t.text.append(" ").append(sc.agents[i].name);
            }
            rs.texts.push_back(std::move(t));
        }
        if (o.speechBubbles && talking(i) && i < int(s.lastDialog.size())) {
            for (const sim::DialogLine& line : s.lastDialog[i]) {
                if (line.speaker != i) continue;
                SceneText t;
                t.x = s.pos[i].x;
                t.y = s.pos[i].y;
                t.z = 2.5f;
                t.bubble = true;
                t.color = {0.05f, 0.05f, 0.08f, 1};
                t.text = line.text;
                if (int(t.text.size()) > o.bubbleChars)
                    t.text = t.text.substr(0, size_t(std::max(0, o.bubbleChars - 3))) + "...";
                rs.texts.push_back(std::move(t));
                break;
            }
        }
    }

    if (o.dialogGroups) {
        // Each member gets a disc of half the dialog radius: two discs touch exactly when
        // their agents are close enough to talk; links join the members that are.
        std::vector<sim::DialogGroup> groups;
        sim::findDialogGroups(sc, s, groups);
        const float r = sc.params.dialogRadius;
        const Color c = kDialogRing;
        for (const sim::DialogGroup& g : groups) {
            for (size_t a = 0; a < g.members.size(); ++a) {
                const int i = g.members[a];
                rs.lines.push_back(ring(s.pos[i], r * 0.5f, 0.035f, c, 0.04f));
                for (size_t b = a + 1; b < g.members.size(); ++b) {
                    const int j = g.members[b];
                    const float dx = s.pos[i].x - s.pos[j].x, dy = s.pos[i].y - s.pos[j].y;
                    if (dx * dx + dy * dy > r * r) continue;
                    SceneLine l;
                    l.points = {s.pos[i], s.pos[j]};
                    l.width = 0.035f;
                    l.z = 0.04f;
                    l.color = c;
                    rs.lines.push_back(std::move(l));
                }
            }
        }
    }

    if (o.locations)
        for (size_t k = 0; k < sc.locations.size(); ++k) {
            const sim::Location& L = sc.locations[k];
            const bool open = s.locationOpen.size() != sc.locations.size() || s.locationOpen[k];
            rs.lines.push_back(ring(L.position, L.radius, 0.04f,
                                    open ? kLocationOpen : kLocationClosed));
            SceneText t;
            t.x = L.position.x;
            t.y = L.position.y;
            t.z = 0.1f;
            t.text = L.name;
            t.color = {0.15f, 0.15f, 0.2f, 1};
            rs.texts.push_back(std::move(t));
        }
    // Measurement lines (with a tick toward their + side, the right of from -> to) and areas.
    if (o.locations) {
        auto label = [&](Vec2 at, const std::string& text) {
            SceneText t;
            t.x = at.x;
            t.y = at.y;
            t.z = 0.1f;
            t.text = text;
            t.color = {0.05f, 0.35f, 0.35f, 1};
            rs.texts.push_back(std::move(t));
        };
        for (const sim::MeasurementLine& ml : sc.measurementLines) {
            SceneLine l;
            l.points = {ml.from, ml.to};
            l.width = 0.06f;
            l.color = kMeasurement;
            l.z = 0.03f;
            rs.lines.push_back(l);
            const Vec2 mid{(ml.from.x + ml.to.x) / 2, (ml.from.y + ml.to.y) / 2};
            const float dx = ml.to.x - ml.from.x, dy = ml.to.y - ml.from.y, len = std::hypot(dx, dy);
            if (len > 1e-6f) {
                l.points = {mid, {mid.x + 0.4f * dy / len, mid.y - 0.4f * dx / len}};
                rs.lines.push_back(l);
            }
            label(mid, ml.name + " +");
        }
        for (const sim::MeasurementArea& ma : sc.measurementAreas) {
            SceneLine l;
            l.points = {ma.rect.min, {ma.rect.max.x, ma.rect.min.y}, ma.rect.max, {ma.rect.min.x, ma.rect.max.y}};
            l.closed = true;
            l.width = 0.05f;
            l.color = kMeasurement;
            l.z = 0.03f;
            rs.lines.push_back(std::move(l));
            label({(ma.rect.min.x + ma.rect.max.x) / 2, (ma.rect.min.y + ma.rect.max.y) / 2}, ma.name);
        }
    }
    return rs;
}

std::vector<LegendEntry> colorLegend(const sim::Scenario& sc, const sim::SimState& s, const SceneOptions& o) {
    std::vector<LegendEntry> out;
    switch (o.colorBy) {
    case ColorBy::Role: {
        // A line per colour: the reserved staff and visitor colours each gather every role
        // that names them (the club fair's ten "staff at the ... club" roles are one line).
        struct Row {
            Color color;
            std::vector<std::string> roles;
            int agents = 0;
        };
        std::vector<Row> rows;
        for (const sim::AgentDef& a : sc.agents) {
            const Color c = roleColor(a.role);
            auto row = std::find_if(rows.begin(), rows.end(), [&](const Row& r) { return sameColor(r.color, c); });
            if (row == rows.end()) row = rows.insert(rows.end(), Row{c, {}, 0});
            if (std::find(row->roles.begin(), row->roles.end(), a.role) == row->roles.end()) row->roles.push_back(a.role);
            ++row->agents;
        }
        constexpr size_t kMostRows = 8;
        for (size_t k = 0; k < rows.size() && k < kMostRows; ++k) {
            const Row& r = rows[k];
            std::string label;
            if (r.roles.size() == 1) label = r.roles[0];
            else label = sameColor(r.color, kStaff) ? "staff" : sameColor(r.color, kVisitor) ? "visitor" : r.roles[0];
            label.append(" (");
            if (r.roles.size() > 1) label.append(std::to_string(r.roles.size())).append(" roles, ");
            label.append(std::to_string(r.agents)).append(")");
            out.push_back({r.color, std::move(label), false});
        }
        if (rows.size() > kMostRows) {
            int agents = 0;
            for (size_t k = kMostRows; k < rows.size(); ++k) agents += rows[k].agents;
            std::string label = "+";
            label.append(std::to_string(rows.size() - kMostRows)).append(" more role colours (").append(std::to_string(agents)).append(")");
            out.push_back({{0.5f, 0.5f, 0.5f, 0}, std::move(label), false});
        }
        break;
    }
    case ColorBy::State:
        out.push_back({kTalking, "talking", false});
        out.push_back({kArrived, "arrived at its goal", false});
        out.push_back({kWalking, "walking", false});
        out.push_back({kStanding, "standing", false});
        break;
    case ColorBy::Group:
        out.push_back({groupColor(1), "walking together (a colour a group)", false});
        out.push_back({kAlone, "alone", false});
        break;
    case ColorBy::Mbti: {
        // The types present, in kMbtiTypes order, with their counts.
        int count[16] = {};
        for (const sim::AgentDef& a : sc.agents) ++count[size_t(a.mbti) % 16];
        for (int t = 0; t < 16; ++t)
            if (count[t])
                out.push_back({mbtiColor(t), std::string(sim::kMbtiTypes[size_t(t)]) + " (" + std::to_string(count[t]) + ")", false});
        break;
    }
    case ColorBy::Knows: {
        int yes = 0, no = 0;
        for (size_t i = 0; i < s.active.size(); ++i)
            if (s.active[i]) (knowsFact(s, int(i), o.knowsFact) ? yes : no)++;
        const bool valid = o.knowsFact >= 0 && o.knowsFact < int(sc.facts.size());
        const std::string fact = valid ? "\"" + sc.facts[size_t(o.knowsFact)].key + "\"" : "(no fact chosen)";
        out.push_back({kKnows, "knows " + fact + " (" + std::to_string(yes) + ")", false});
        out.push_back({kKnowsNot, "does not (" + std::to_string(no) + ")", false});
        break;
    }
    }
    if (o.selectedAgent >= 0) out.push_back({{1, 1, 1, 1}, "selected agent", true});
    if (o.dialogGroups) out.push_back({kDialogRing, "dialog group (in talking range)", true});
    if (o.goals) out.push_back({{0.95f, 0.95f, 0.95f, 0.8f}, "goal (its walkers' colour)", true});
    if (o.locations) {
        out.push_back({kLocationOpen, "location", true});
        if (std::find(s.locationOpen.begin(), s.locationOpen.end(), uint8_t(0)) != s.locationOpen.end())
            out.push_back({kLocationClosed, "closed location", true});
    }
    return out;
}

} // namespace crowd::render
