// app/export: `crowdsim export RUN_DIR --format pedpy` read back the way PedPy reads it
// (pedpy.load_trajectory_from_txt: pandas with whitespace separators and '#' comments, the
// frame rate and the unit from the comment header) and its walkable area checked as
// shapely would check a polygon: closed rings, the outer one counter-clockwise, holes
// clockwise, inside it and apart from each other, and the right area.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/app/cli.h"
#include "tests/support.h"

namespace fs = std::filesystem;
using namespace crowd;
using test::readAll, test::sh, test::tempDir;

namespace {

/// What pedpy.load_trajectory_from_txt takes from the file.
struct PedpyTrajectory {
    double frameRate = -1;      ///< -1: none found (PedPy refuses the file)
    std::string unit;           ///< "m", "cm" or empty (PedPy refuses the file)
    struct Row {
        long long id, frame;
        double x, y;
    };
    std::vector<Row> rows;
};

/// Reads like PedPy: header lines are those starting with '#' before the first other line;
/// a header line naming the frame rate gives the first of its words that is a number; a
/// line with "x/cm" or "in cm", then "x/m" or "in m", sets the unit (the last such line
/// wins). Data lines: '#' starts a comment anywhere; whitespace-separated columns, the
/// first two integers (int64), the next two floats; 5 columns as PedPy's message asks.
PedpyTrajectory readLikePedpy(const std::string& text) {
    PedpyTrajectory t;
    std::istringstream in(text);
    std::string line;
    bool header = true;
    while (std::getline(in, line)) {
        if (header && line.rfind('#', 0) != 0) header = false;
        if (header) {
            std::string lower = line;
            std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return char(std::tolower(c)); });
            if (line.find("framerate") != std::string::npos) {
                std::istringstream words(line);
                std::string w;
                while (t.frameRate < 0 && words >> w) {
                    char* end = nullptr;
                    const double v = std::strtod(w.c_str(), &end);
                    if (end != w.c_str() && *end == 0) t.frameRate = v;
                }
            }
            if (lower.find("x/cm") != std::string::npos || lower.find("in cm") != std::string::npos) t.unit = "cm";
            if (lower.find("x/m") != std::string::npos || lower.find("in m") != std::string::npos) t.unit = "m";
        }
        line = line.substr(0, line.find('#'));
        std::istringstream words(line);
        std::vector<std::string> cols;
        for (std::string w; words >> w;) cols.push_back(w);
        if (cols.empty()) continue;
        REQUIRE(cols.size() == 5);
        PedpyTrajectory::Row r{};
        size_t used = 0;
        r.id = std::stoll(cols[0], &used);
        CHECK(used == cols[0].size());
        r.frame = std::stoll(cols[1], &used);
        CHECK(used == cols[1].size());
        r.x = std::stod(cols[2]);
        r.y = std::stod(cols[3]);
        std::stod(cols[4]);
        t.rows.push_back(r);
    }
    return t;
}

struct Pt {
    double x, y;
};
using Ring = std::vector<Pt>;

/// A WKT "POLYGON ((x y, ...), (...))", rings as written (closed: last point = first).
std::vector<Ring> parseWktPolygon(const std::string& wkt) {
    REQUIRE(wkt.rfind("POLYGON ((", 0) == 0);
    std::vector<Ring> rings;
    size_t i = std::string("POLYGON (").size();
    while (wkt[i] == '(') {
        const size_t end = wkt.find(')', i);
        REQUIRE(end != std::string::npos);
        Ring ring;
        std::istringstream pts(wkt.substr(i + 1, end - i - 1));
        for (std::string pair; std::getline(pts, pair, ',');) {
            std::istringstream xy(pair);
            Pt p{};
            REQUIRE(static_cast<bool>(xy >> p.x >> p.y));
            ring.push_back(p);
        }
        rings.push_back(ring);
        i = end + 1;
        if (wkt.compare(i, 2, ", ") == 0) i += 2;
    }
    CHECK(wkt.substr(i) == ")");
    return rings;
}

double cross(Pt o, Pt a, Pt b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

double signedArea(const Ring& r) { // closed ring
    double a = 0;
    for (size_t i = 0; i + 1 < r.size(); ++i) a += r[i].x * r[i + 1].y - r[i + 1].x * r[i].y;
    return a / 2;
}

/// The segments cross at a point inside both, or overlap along a stretch.
bool badIntersection(Pt a, Pt b, Pt c, Pt d) {
    const double eps = 1e-9;
    const double d1 = cross(a, b, c), d2 = cross(a, b, d), d3 = cross(c, d, a), d4 = cross(c, d, b);
    if (((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps)) && ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps)))
        return true;
    if (std::abs(d1) > eps || std::abs(d2) > eps) return false;
    // Collinear: do they share more than a point?
    const bool alongX = std::abs(b.x - a.x) >= std::abs(b.y - a.y);
    auto key = [&](Pt p) { return alongX ? p.x : p.y; };
    const double lo = std::max(std::min(key(a), key(b)), std::min(key(c), key(d)));
    const double hi = std::min(std::max(key(a), key(b)), std::max(key(c), key(d)));
    return hi - lo > eps;
}

/// On the closed ring's edges (within 1e-9 m).
bool onRing(const Ring& r, Pt p) {
    for (size_t i = 0; i + 1 < r.size(); ++i) {
        const Pt a = r[i], b = r[i + 1];
        if (std::abs(cross(a, b, p)) < 1e-9 && p.x >= std::min(a.x, b.x) - 1e-9 && p.x <= std::max(a.x, b.x) + 1e-9 &&
            p.y >= std::min(a.y, b.y) - 1e-9 && p.y <= std::max(a.y, b.y) + 1e-9)
            return true;
    }
    return false;
}

/// Strictly inside a closed ring (a point on it is not).
bool strictlyInside(const Ring& r, Pt p) {
    if (onRing(r, p)) return false;
    bool in = false;
    for (size_t i = 0, j = r.size() - 2; i + 1 < r.size(); j = i++)
        if ((r[i].y > p.y) != (r[j].y > p.y) && p.x < r[j].x + (r[i].x - r[j].x) * (p.y - r[j].y) / (r[i].y - r[j].y))
            in = !in;
    return in;
}

/// Checks a polygon as shapely's is_valid and PedPy's WalkableArea would; returns its area.
double checkPolygon(const std::vector<Ring>& rings) {
    REQUIRE(!rings.empty());
    for (const Ring& r : rings) {
        REQUIRE(r.size() >= 4);
        CHECK(r.front().x == r.back().x); // closed
        CHECK(r.front().y == r.back().y);
    }
    CHECK(signedArea(rings[0]) > 0); // outer ring counter-clockwise
    double area = signedArea(rings[0]);
    for (size_t h = 1; h < rings.size(); ++h) {
        CHECK(signedArea(rings[h]) < 0); // holes clockwise
        area += signedArea(rings[h]);
        // Inside the outer ring (touching it at a point is allowed), outside the other holes.
        for (size_t k = 0; k + 1 < rings[h].size(); ++k) {
            const Pt p = rings[h][k];
            CHECK((strictlyInside(rings[0], p) || onRing(rings[0], p)));
            for (size_t o = 1; o < rings.size(); ++o)
                if (o != h) CHECK(!strictlyInside(rings[o], p));
        }
        // A point just inside the hole lies inside the outer ring.
        const Pt a = rings[h][0], b = rings[h][1];
        const double len = std::hypot(b.x - a.x, b.y - a.y);
        const Pt in{(a.x + b.x) / 2 + (b.y - a.y) / len * 1e-6, (a.y + b.y) / 2 - (b.x - a.x) / len * 1e-6};
        CHECK(strictlyInside(rings[0], in));
    }
    // No ring crosses itself or another; rings meet at most at points.
    size_t edges = 0;
    for (size_t r = 0; r < rings.size(); ++r)
        for (size_t s = r; s < rings.size(); ++s)
            for (size_t i = 0; i + 1 < rings[r].size(); ++i)
                for (size_t j = (r == s ? i + 1 : 0); j + 1 < rings[s].size(); ++j) {
                    ++edges;
                    const bool adjacent = r == s && (j == i + 1 || (i == 0 && j + 2 == rings[s].size()));
                    if (adjacent) continue;
                    const bool bad = badIntersection(rings[r][i], rings[r][i + 1], rings[s][j], rings[s][j + 1]);
                    if (bad) FAIL_CHECK("rings " << r << " and " << s << " cross at edges " << i << ", " << j);
                }
    CHECK(edges > 0);
    return area;
}

/// Area of the union of axis-aligned rectangles clipped to `clip` (x0, y0, x1, y1), by
/// coordinate compression: an independent check of the export's geometry.
double unionArea(std::vector<std::array<double, 4>> rects, const std::array<double, 4>& clip) {
    std::vector<double> xs, ys;
    for (auto& r : rects) {
        r = {std::max(r[0], clip[0]), std::max(r[1], clip[1]), std::min(r[2], clip[2]), std::min(r[3], clip[3])};
        xs.insert(xs.end(), {r[0], r[2]});
        ys.insert(ys.end(), {r[1], r[3]});
    }
    std::sort(xs.begin(), xs.end());
    std::sort(ys.begin(), ys.end());
    double area = 0;
    for (size_t i = 0; i + 1 < xs.size(); ++i)
        for (size_t j = 0; j + 1 < ys.size(); ++j) {
            const double cx = (xs[i] + xs[i + 1]) / 2, cy = (ys[j] + ys[j + 1]) / 2;
            for (const auto& r : rects)
                if (r[0] < cx && cx < r[2] && r[1] < cy && cy < r[3]) {
                    area += (xs[i + 1] - xs[i]) * (ys[j + 1] - ys[j]);
                    break;
                }
        }
    return area;
}

/// Runs `scene` for `frames` and exports the run; returns the walkable area's rings (and the
/// export's output in `exported`).
std::vector<Ring> runAndExport(const fs::path& dir, const nlohmann::json& scene, int frames, test::Result* exported = nullptr) {
    const fs::path run = test::runScene(dir, scene.dump(), frames);
    const test::Result r = sh("export " + run.string() + " --format pedpy");
    INFO(r.out);
    REQUIRE(r.code == 0);
    if (exported) *exported = r;
    const std::string wkt = readAll(run / "pedpy_walkable_area.wkt");
    REQUIRE(!wkt.empty());
    CHECK(wkt.back() == '\n');
    return parseWktPolygon(wkt.substr(0, wkt.size() - 1));
}

nlohmann::json room(nlohmann::json walls, nlohmann::json obstacles) {
    return {{"version", 1},
            {"name", "export room"},
            {"environment",
             {{"bounds", {{"min", {0, 0}}, {"max", {10, 8}}}},
              {"walls", std::move(walls)},
              {"obstacles", std::move(obstacles)},
              {"locations", {{{"name", "door, \"east\"\nside"}, {"position", {9, 1}}, {"radius", 0.5}}}}}},
            {"agents",
             {{{"id", 7}, {"position", {1, 1}}, {"goal", "door, \"east\"\nside"}},
              {{"id", 8}, {"position", {1, 7}}, {"goal", "door, \"east\"\nside"}}}}};
}

} // namespace

TEST_SUITE("export") {

TEST_CASE("pedpy trajectories read as PedPy reads them, the same rows as trajectories.csv") {
    const fs::path dir = tempDir("export-pedpy");
    nlohmann::json scene = room(nlohmann::json::array(), {{{"name", "crate"}, {"center", {5, 4}}, {"size", {1, 1}}}});
    scene["name"] = "framerate 99 in cm\nsecond line"; // names that could mislead PedPy's header reader
    scene["parameters"] = {{"fps", 40}};
    runAndExport(dir, scene, 60);
    const PedpyTrajectory t = readLikePedpy(readAll(dir / "run" / "pedpy_trajectories.txt"));
    CHECK(t.frameRate == 40);
    CHECK(t.unit == "m");
    const auto csv = test::parseCsv(readAll(dir / "run" / "trajectories.csv"));
    REQUIRE(t.rows.size() == csv.size() - 1);
    for (size_t i = 0; i < t.rows.size(); ++i) {
        CHECK(t.rows[i].frame == std::stoll(csv[i + 1][0]));
        CHECK(t.rows[i].id == std::stoll(csv[i + 1][2]));
        CHECK(t.rows[i].x == std::stod(csv[i + 1][3]));
        CHECK(t.rows[i].y == std::stod(csv[i + 1][4]));
    }
    CHECK(t.rows.back().frame == 60);

    // Every 4th frame written: frames renumbered 0, 1, 2, ... at a quarter of the rate, so
    // each row's time (frame / rate) is the run's.
    test::runScene(dir, scene.dump(), 60, "--every 4", "every");
    const test::Result r = sh("export " + (dir / "every").string() + " --format pedpy --out " + (dir / "every-out").string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    const PedpyTrajectory e = readLikePedpy(readAll(dir / "every-out" / "pedpy_trajectories.txt"));
    CHECK(e.frameRate == 10);
    const auto csvEvery = test::parseCsv(readAll(dir / "every" / "trajectories.csv"));
    REQUIRE(e.rows.size() == csvEvery.size() - 1);
    REQUIRE(e.rows.size() == 16 * 2);
    for (size_t i = 0; i < e.rows.size(); ++i)
        CHECK(double(e.rows[i].frame) / e.frameRate == doctest::Approx(std::stod(csvEvery[i + 1][1])));
    fs::remove_all(dir);
}

TEST_CASE("walkable area: bounds minus obstacles, a valid polygon with a hole per obstacle") {
    const fs::path dir = tempDir("export-holes");
    const auto rings = runAndExport(dir, room(nlohmann::json::array(),
                                              {{{"name", "crate"}, {"center", {3, 4}}, {"size", {1, 2}}},
                                               {{"name", "turned"}, {"center", {6.5, 4}}, {"size", {2, 0.5}}, {"rotation", 30}},
                                               {{"name", "pillar"}, {"center", {8, 6.5}}, {"size", {0.4, 0.4}}}}),
                                     5);
    REQUIRE(rings.size() == 4);
    const double area = checkPolygon(rings);
    CHECK(area == doctest::Approx(80 - 2 - 1 - 0.16).epsilon(1e-9));
    for (size_t h = 1; h < rings.size(); ++h) CHECK(rings[h].size() == 5); // four corners, closed
    // The outer ring is the bounds.
    CHECK(signedArea(rings[0]) == doctest::Approx(80));
    fs::remove_all(dir);
}

TEST_CASE("walkable area: walls touching the bounds and each other are cut as the navmesh cuts them") {
    const fs::path dir = tempDir("export-walls");
    // A wall from the west side to x = 6 and one from it north to y = 7, 0.2 m thick: each
    // segment's rectangle reaches 0.1 m past its ends (the navmesh's cut). The first juts
    // out of the bounds, which clip it; they overlap where they meet.
    const auto rings = runAndExport(dir, room({{{"points", {{0, 4}, {6, 4}}}, {"thickness", 0.2}},
                                               {{"points", {{3, 4}, {3, 7}}}, {"thickness", 0.2}}},
                                              {{{"name", "crate"}, {"center", {8, 6}}, {"size", {1, 1}}}}),
                                     5);
    const double area = checkPolygon(rings);
    const double blocked = unionArea({{-0.1, 3.9, 6.1, 4.1}, {2.9, 3.9, 3.1, 7.1}, {7.5, 5.5, 8.5, 6.5}}, {0, 0, 10, 8});
    CHECK(blocked == doctest::Approx(1.22 + 0.64 - 0.04 + 1));
    CHECK(area == doctest::Approx(80 - blocked).epsilon(1e-6));
    REQUIRE(rings.size() == 2); // the walls are part of the outer ring; the crate is a hole
    fs::remove_all(dir);
}

TEST_CASE("walkable area: a floor cut in two keeps the larger part and says so") {
    const fs::path dir = tempDir("export-split");
    test::Result r;
    const auto rings = runAndExport(dir, room({{{"points", {{0, 2}, {10, 2}}}, {"thickness", 0.2}}}, nlohmann::json::array()), 2, &r);
    CHECK(r.out.find("2 parts") != std::string::npos);
    REQUIRE(rings.size() == 1);
    CHECK(checkPolygon(rings) == doctest::Approx(10 * (8 - 2.1)).epsilon(1e-6));
    fs::remove_all(dir);
}

TEST_CASE("the museum's walkable area is its bounds minus its walls and benches") {
    const fs::path dir = tempDir("export-museum");
    const test::Result run = sh("run " + test::scenario("museum.json") + " --frames 2 --quiet --out " + (dir / "run").string());
    INFO(run.out);
    REQUIRE(run.code == 0);
    const test::Result r = sh("export " + (dir / "run").string() + " --format pedpy");
    INFO(r.out);
    REQUIRE(r.code == 0);
    const std::string wkt = readAll(dir / "run" / "pedpy_walkable_area.wkt");
    const double area = checkPolygon(parseWktPolygon(wkt.substr(0, wkt.size() - 1)));
    // Independently: every wall and obstacle of the file is axis-aligned here.
    const auto sc = test::scene("museum.json");
    std::vector<std::array<double, 4>> rects;
    for (const auto& w : sc->walls) {
        const double h = w.thickness / 2.0;
        const auto a = w.points[0], b = w.points[1];
        rects.push_back({std::min(a.x, b.x) - h, std::min(a.y, b.y) - h, std::max(a.x, b.x) + h, std::max(a.y, b.y) + h});
    }
    for (const auto& o : sc->obstacles) {
        REQUIRE(o.rotation == 0);
        rects.push_back({o.center.x - o.size.x / 2.0, o.center.y - o.size.y / 2.0, o.center.x + o.size.x / 2.0,
                         o.center.y + o.size.y / 2.0});
    }
    const double bounds = (sc->bounds.max.x - sc->bounds.min.x) * (sc->bounds.max.y - sc->bounds.min.y);
    CHECK(area == doctest::Approx(bounds - unionArea(rects, {sc->bounds.min.x, sc->bounds.min.y, sc->bounds.max.x,
                                                            sc->bounds.max.y}))
                      .epsilon(1e-5));
    fs::remove_all(dir);
}

TEST_CASE("bad input: a clear error naming the folder, file or flag") {
    const fs::path dir = tempDir("export-bad");
    fs::create_directories(dir / "empty");
    test::Result r = sh("export " + (dir / "missing").string() + " --format pedpy");
    CHECK(r.code == 1);
    CHECK(r.out.find((dir / "missing").string()) != std::string::npos);

    r = sh("export " + (dir / "empty").string() + " --format pedpy");
    CHECK(r.code == 1);
    CHECK(r.out.find((dir / "empty" / "scenario.json").string()) != std::string::npos);

    // A run folder without trajectories.csv.
    REQUIRE(sh("run " + test::scenario("tests/arrival.json") + " --frames 2 --quiet --out " + (dir / "run").string()).code == 0);
    fs::remove(dir / "run" / "trajectories.csv");
    r = sh("export " + (dir / "run").string() + " --format pedpy");
    CHECK(r.code == 1);
    CHECK(r.out.find((dir / "run" / "trajectories.csv").string()) != std::string::npos);

    // A broken row names its line.
    std::ofstream(dir / "run" / "trajectories.csv") << "frame,time,agent,x,y,vx,vy,goal\n0,0.000,1,2.0000,4.0000,0,0,\"poster\n";
    r = sh("export " + (dir / "run").string() + " --format pedpy");
    CHECK(r.code == 1);
    CHECK(r.out.find("trajectories.csv: line 2: a quoted field is not closed") != std::string::npos);

    r = sh("export " + (dir / "run").string() + " --format csv");
    CHECK(r.code == 2);
    CHECK(r.out.find("--format expects pedpy, got 'csv'") != std::string::npos);
    r = sh("export " + (dir / "run").string());
    CHECK(r.code == 2);
    CHECK(r.out.find("--format") != std::string::npos);
    r = sh("export --format pedpy");
    CHECK(r.code == 2);
    CHECK(r.out.find("missing RUN_DIR") != std::string::npos);
    r = sh("export " + (dir / "run").string() + " --format pedpy --bogus");
    CHECK(r.code == 2);
    CHECK(r.out.find("unknown option --bogus") != std::string::npos);
    fs::remove_all(dir);
}

} // TEST_SUITE
