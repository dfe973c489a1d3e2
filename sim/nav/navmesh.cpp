#include "sim/nav/navmesh.h"

#include <DetourNavMesh.h>
#include <DetourNavMeshBuilder.h>
#include <DetourNavMeshQuery.h>
#include <Recast.h>

#include "sim/scenario/env_mesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace crowd::sim {

namespace {

constexpr float kCellHeight = 0.1f;      // [m]
constexpr float kAgentHeight = 2.0f;     // [m]
constexpr float kAgentClimb = 0.3f;      // [m]
constexpr float kFineCell = 0.05f;       // voxel size of scenes up to 100 m [m]
constexpr float kClearanceSlack = 0.1f;  // body radius minus erosion [m]
constexpr float kSnapExtent = 2.0f;      // horizontal search box for nearest polygon [m]
constexpr int kMaxPathPolys = 4096;
constexpr int kMaxStraight = 512;

// Recast's up axis is y; our floor plane (x, y) maps to Recast (x, 0, y).
void put(std::vector<float>& v, Vec2 p, float h) {
    v.push_back(p.x);
    v.push_back(h);
    v.push_back(p.y);
}

} // namespace

struct NavMesh::Impl {
    dtNavMesh* mesh = nullptr;
    dtNavMeshQuery* query = nullptr; // lane 0, also nearestPoint's
    std::vector<dtNavMeshQuery*> lanes; // lanes 1.. (reserveLanes)
    dtQueryFilter filter;
    ~Impl() {
        for (dtNavMeshQuery* q : lanes) dtFreeNavMeshQuery(q);
        dtFreeNavMeshQuery(query);
        dtFreeNavMesh(mesh);
    }
};

NavMesh::NavMesh() : mImpl(std::make_unique<Impl>()) {}
NavMesh::~NavMesh() = default;

dtNavMesh* NavMesh::detourMesh() const { return mImpl->mesh; }

std::vector<std::vector<Vec2>> NavMesh::polygons() const {
    std::vector<std::vector<Vec2>> out;
    const dtNavMesh* mesh = mImpl->mesh;
    for (int t = 0; t < mesh->getMaxTiles(); ++t) {
        const dtMeshTile* tile = mesh->getTile(t);
        if (!tile || !tile->header) continue;
        for (int i = 0; i < tile->header->polyCount; ++i) {
            const dtPoly& poly = tile->polys[i];
            if (poly.getType() != DT_POLYTYPE_GROUND) continue;
            std::vector<Vec2> outline;
            for (int k = 0; k < poly.vertCount; ++k) {
                const float* v = &tile->verts[poly.verts[k] * 3];
                outline.push_back({v[0], v[2]}); // Detour is y-up: its z is our y
            }
            out.push_back(std::move(outline));
        }
    }
    return out;
}

std::unique_ptr<NavMesh> NavMesh::build(const Scenario& sc, float agentRadius,
                                        std::string* error) {
    const auto t0 = std::chrono::steady_clock::now();
    auto fail = [&](const std::string& what) -> std::unique_ptr<NavMesh> {
        if (error)
            *error = (sc.sourcePath.empty() ? sc.name : sc.sourcePath) + ": navmesh: " + what;
        return nullptr;
    };

    const float w = sc.bounds.max.x - sc.bounds.min.x;
    const float d = sc.bounds.max.y - sc.bounds.min.y;
    // Fine voxels for rooms, coarser for huge open scenes, so the grid stays below
    // ~2000 cells a side (Recast's memory and time grow with the cell count).
    const float cs = std::max(kFineCell, std::max(w, d) / 2000.0f);
    // Erosion closes every gap narrower than about two erosion radii plus a cell, so eroding
    // by the full body radius would take 0.5 m doors off the map for 0.25 m bodies. The mesh
    // is eroded by less (kClearanceSlack less, at least a cell) and the rest of the body's
    // clearance is the steering's: corners get the slack added to their margin, walls push,
    // and the hard wall constraint keeps every body out of the geometry.
    const float erosion = std::max(cs, agentRadius - kClearanceSlack);

    rcConfig cfg{};
    cfg.cs = cs;
    cfg.ch = kCellHeight;
    cfg.walkableSlopeAngle = 45.0f;
    cfg.walkableHeight = (int)std::ceil(kAgentHeight / cfg.ch);
    cfg.walkableClimb = (int)std::floor(kAgentClimb / cfg.ch);
    cfg.walkableRadius = (int)std::ceil(erosion / cfg.cs - 1e-3f);
    cfg.maxEdgeLen = (int)(12.0f / cfg.cs);
    cfg.maxSimplificationError = 1.1f;
    cfg.minRegionArea = 4;
    cfg.mergeRegionArea = 400;
    cfg.maxVertsPerPoly = DT_VERTS_PER_POLYGON;
    cfg.detailSampleDist = cfg.cs * 6.0f;
    cfg.detailSampleMaxError = cfg.ch;
    // A glTF environment's heights set the height field's vertical range (Recast's y).
    float lowest = -1.0f, highest = 1.0f;
    if (sc.envMesh)
        for (const EnvPrimitive& pr : sc.envMesh->primitives)
            for (size_t i = 2; i < pr.positions.size(); i += 3) {
                lowest = std::min(lowest, pr.positions[i] - 0.1f);
                highest = std::max(highest, pr.positions[i] + 0.1f);
            }
    // Recast's spans hold 13-bit heights: stay well inside 8191 cells.
    lowest = std::max(lowest, -100.0f), highest = std::min(highest, 400.0f);
    const float bmin[3] = {sc.bounds.min.x, lowest, sc.bounds.min.y};
    const float bmax[3] = {sc.bounds.max.x, highest, sc.bounds.max.y};
    rcVcopy(cfg.bmin, bmin);
    rcVcopy(cfg.bmax, bmax);
    rcCalcGridSize(cfg.bmin, cfg.bmax, cfg.cs, &cfg.width, &cfg.height);

    // Floor: a glTF environment's walkable triangles (its other triangles block: Recast
    // merges them over the floor beneath, too high to climb or to stand under), else the
    // listed rectangles, or the whole of bounds.
    std::vector<Rect> floors = sc.floor;
    if (floors.empty() && !sc.envMesh) floors.push_back(sc.bounds);
    if (sc.envMesh) floors.clear();
    std::vector<float> verts;
    std::vector<int> tris;
    std::vector<unsigned char> areas;
    if (sc.envMesh) {
        for (const EnvPrimitive& pr : sc.envMesh->primitives) {
            const int b = (int)verts.size() / 3;
            for (size_t i = 0; i + 2 < pr.positions.size(); i += 3)
                put(verts, {pr.positions[i], pr.positions[i + 1]}, pr.positions[i + 2]);
            for (size_t i = 0; i + 2 < pr.indices.size(); i += 3) {
                // Our frame is right-handed z-up, Recast's y-up with (x, z) = our (x, y):
                // reversing the winding keeps upward faces facing up for Recast.
                tris.insert(tris.end(), {b + (int)pr.indices[i], b + (int)pr.indices[i + 2],
                                         b + (int)pr.indices[i + 1]});
                areas.push_back(pr.walkable ? RC_WALKABLE_AREA : RC_NULL_AREA);
            }
        }
        // A walkable triangle steeper than the slope limit is a ramp no one can take.
        std::vector<unsigned char> slope(areas.size(), 0);
        rcMarkWalkableTriangles(nullptr, cfg.walkableSlopeAngle, verts.data(), (int)verts.size() / 3,
                                tris.data(), (int)tris.size() / 3, slope.data());
        for (size_t t = 0; t < areas.size(); ++t)
            if (!slope[t]) areas[t] = RC_NULL_AREA;
    }
    for (const Rect& r : floors) {
        const int b = (int)verts.size() / 3;
        put(verts, r.min, 0);
        put(verts, {r.max.x, r.min.y}, 0);
        put(verts, r.max, 0);
        put(verts, {r.min.x, r.max.y}, 0);
        tris.insert(tris.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
    }
    areas.resize(tris.size() / 3, RC_WALKABLE_AREA);

    rcContext ctx(false);
    std::unique_ptr<rcHeightfield, void (*)(rcHeightfield*)> hf(rcAllocHeightfield(),
                                                                   rcFreeHeightField);
    if (!hf || !rcCreateHeightfield(&ctx, *hf, cfg.width, cfg.height, cfg.bmin, cfg.bmax,
                                    cfg.cs, cfg.ch))
        return fail("out of memory for the height field");
    if (!rcRasterizeTriangles(&ctx, verts.data(), (int)verts.size() / 3, tris.data(),
                              areas.data(), (int)tris.size() / 3, *hf, cfg.walkableClimb))
        return fail("could not rasterize the floor");
    if (sc.envMesh) {
        // Floor under a table or a low ceiling is no floor; nor is a ledge's edge.
        rcFilterLowHangingWalkableObstacles(&ctx, cfg.walkableClimb, *hf);
        rcFilterWalkableLowHeightSpans(&ctx, cfg.walkableHeight, *hf);
    }

    std::unique_ptr<rcCompactHeightfield, void (*)(rcCompactHeightfield*)> chf(
        rcAllocCompactHeightfield(), rcFreeCompactHeightfield);
    if (!chf || !rcBuildCompactHeightfield(&ctx, cfg.walkableHeight, cfg.walkableClimb, *hf,
                                           *chf))
        return fail("could not build the compact height field");
    hf.reset();

    // Walls and obstacles are cut out of the floor as unwalkable areas; erosion then
    // keeps agent centres a radius away from them and from the floor's edges.
    std::vector<float> poly;
    auto cut = [&](const Vec2* pts, int n, float height) {
        poly.clear();
        for (int i = 0; i < n; ++i) put(poly, pts[i], 0);
        rcMarkConvexPolyArea(&ctx, poly.data(), n, -1.0f, height, RC_NULL_AREA, *chf);
    };
    for (const Wall& wall : sc.walls) {
        std::array<Vec2, 4> q;
        for (size_t i = 0; i + 1 < wall.points.size(); ++i)
            if (wallSegmentCorners(wall, i, q)) cut(q.data(), 4, wall.height);
    }
    for (const Obstacle& o : sc.obstacles) {
        const auto q = obstacleCorners(o);
        cut(q.data(), 4, o.height);
    }

    if (!rcErodeWalkableArea(&ctx, cfg.walkableRadius, *chf))
        return fail("could not erode the walkable area");
    if (!rcBuildDistanceField(&ctx, *chf)) return fail("could not build the distance field");
    if (!rcBuildRegions(&ctx, *chf, 0, cfg.minRegionArea, cfg.mergeRegionArea))
        return fail("could not build regions");

    std::unique_ptr<rcContourSet, void (*)(rcContourSet*)> cset(rcAllocContourSet(),
                                                                  rcFreeContourSet);
    if (!cset || !rcBuildContours(&ctx, *chf, cfg.maxSimplificationError, cfg.maxEdgeLen, *cset))
        return fail("could not build contours");
    if (cset->nconts == 0)
        return fail("no walkable area is left (is the floor covered by walls or obstacles, "
                    "or narrower than two agent radii?)");

    std::unique_ptr<rcPolyMesh, void (*)(rcPolyMesh*)> pmesh(rcAllocPolyMesh(), rcFreePolyMesh);
    if (!pmesh || !rcBuildPolyMesh(&ctx, *cset, cfg.maxVertsPerPoly, *pmesh))
        return fail("could not build the polygon mesh");
    std::unique_ptr<rcPolyMeshDetail, void (*)(rcPolyMeshDetail*)> dmesh(
        rcAllocPolyMeshDetail(), rcFreePolyMeshDetail);
    if (!dmesh || !rcBuildPolyMeshDetail(&ctx, *pmesh, *chf, cfg.detailSampleDist,
                                         cfg.detailSampleMaxError, *dmesh))
        return fail("could not build the detail mesh");
    chf.reset();
    cset.reset();

    for (int i = 0; i < pmesh->npolys; ++i) {
        if (pmesh->areas[i] == RC_WALKABLE_AREA) pmesh->flags[i] = 1;
    }

    dtNavMeshCreateParams params{};
    params.verts = pmesh->verts;
    params.vertCount = pmesh->nverts;
    params.polys = pmesh->polys;
    params.polyAreas = pmesh->areas;
    params.polyFlags = pmesh->flags;
    params.polyCount = pmesh->npolys;
    params.nvp = pmesh->nvp;
    params.detailMeshes = dmesh->meshes;
    params.detailVerts = dmesh->verts;
    params.detailVertsCount = dmesh->nverts;
    params.detailTris = dmesh->tris;
    params.detailTriCount = dmesh->ntris;
    params.walkableHeight = kAgentHeight;
    params.walkableRadius = erosion;
    params.walkableClimb = kAgentClimb;
    rcVcopy(params.bmin, pmesh->bmin);
    rcVcopy(params.bmax, pmesh->bmax);
    params.cs = cfg.cs;
    params.ch = cfg.ch;
    params.buildBvTree = true;

    unsigned char* data = nullptr;
    int dataSize = 0;
    if (!dtCreateNavMeshData(&params, &data, &dataSize))
        return fail("Detour rejected the mesh (too many vertices or polygons for one tile)");

    std::unique_ptr<NavMesh> nm(new NavMesh());
    nm->mImpl->mesh = dtAllocNavMesh();
    if (!nm->mImpl->mesh || dtStatusFailed(nm->mImpl->mesh->init(data, dataSize, DT_TILE_FREE_DATA))) {
        dtFree(data);
        return fail("could not initialise the Detour mesh");
    }
    nm->mImpl->query = dtAllocNavMeshQuery();
    if (!nm->mImpl->query || dtStatusFailed(nm->mImpl->query->init(nm->mImpl->mesh, 65535)))
        return fail("could not initialise the Detour query");
    nm->mImpl->filter.setIncludeFlags(1);
    nm->mImpl->filter.setExcludeFlags(0);

    nm->mInfo.polygons = pmesh->npolys;
    nm->mInfo.vertices = pmesh->nverts;
    nm->mInfo.cellSize = cfg.cs;
    nm->mInfo.agentRadius = agentRadius;
    nm->mInfo.erosion = erosion;
    nm->mInfo.buildMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return nm;
}

bool NavMesh::nearestPoint(Vec2 p, Vec2* out) const {
    const float c[3] = {p.x, 0, p.y};
    const float ext[3] = {kSnapExtent, 2.0f, kSnapExtent};
    dtPolyRef ref = 0;
    float q[3];
    if (dtStatusFailed(mImpl->query->findNearestPoly(c, ext, &mImpl->filter, &ref, q)) || !ref)
        return false;
    *out = {q[0], q[2]};
    return true;
}

bool NavMesh::reserveLanes(int n) {
    while (lanes() < std::min(n, 64)) {
        dtNavMeshQuery* q = dtAllocNavMeshQuery();
        if (!q || dtStatusFailed(q->init(mImpl->mesh, 65535))) {
            dtFreeNavMeshQuery(q);
            return false;
        }
        mImpl->lanes.push_back(q);
    }
    return true;
}

int NavMesh::lanes() const { return 1 + int(mImpl->lanes.size()); }

bool NavMesh::findPath(Vec2 start, Vec2 goal, std::vector<Vec2>& waypoints,
                       const PathQuery& pq, int lane) const {
    waypoints.clear();
    const float ext[3] = {kSnapExtent, 2.0f, kSnapExtent};
    const float s[3] = {start.x, 0, start.y};
    const float g[3] = {goal.x, 0, goal.y};
    dtPolyRef sRef = 0, gRef = 0;
    float sp[3], gp[3];
    dtNavMeshQuery* q = lane > 0 && lane <= int(mImpl->lanes.size()) ? mImpl->lanes[size_t(lane - 1)] : mImpl->query;
    if (dtStatusFailed(q->findNearestPoly(s, ext, &mImpl->filter, &sRef, sp)) || !sRef)
        return false;
    if (dtStatusFailed(q->findNearestPoly(g, ext, &mImpl->filter, &gRef, gp)) || !gRef)
        return false;

    dtPolyRef polys[kMaxPathPolys];
    int npolys = 0;
    if (dtStatusFailed(q->findPath(sRef, gRef, sp, gp, &mImpl->filter, polys, &npolys,
                                   kMaxPathPolys)) ||
        npolys == 0)
        return false;
    // A partial path ends at the reachable point nearest to the goal.
    float end[3];
    rcVcopy(end, gp);
    if (polys[npolys - 1] != gRef)
        q->closestPointOnPoly(polys[npolys - 1], gp, end, nullptr);

    float straight[kMaxStraight * 3];
    unsigned char flags[kMaxStraight];
    dtPolyRef refs[kMaxStraight];
    int n = 0;
    if (dtStatusFailed(q->findStraightPath(sp, end, polys, npolys, straight, flags, refs, &n,
                                           kMaxStraight)))
        return false;
    // Detour's first corner is the start itself.
    for (int i = 1; i < n; ++i) waypoints.push_back({straight[i * 3], straight[i * 3 + 2]});

    // Keep paths off corners: a taut path wraps around the corner it turns at, so that
    // corner lies inside the angle of the two legs; push the waypoint the other way along
    // the bisector, by at most half the shorter leg.
    if (pq.cornerMargin > 0 && waypoints.size() >= 2) {
        Vec2 prev = {sp[0], sp[2]};
        for (size_t i = 0; i + 1 < waypoints.size(); ++i) {
            const Vec2 c = waypoints[i], nx = waypoints[i + 1];
            float ax = prev.x - c.x, ay = prev.y - c.y, bx = nx.x - c.x, by = nx.y - c.y;
            const float la = std::sqrt(ax * ax + ay * ay), lb = std::sqrt(bx * bx + by * by);
            prev = c;
            if (la < 1e-4f || lb < 1e-4f) continue;
            ax /= la, ay /= la, bx /= lb, by /= lb;
            float mx = ax + bx, my = ay + by;
            const float lm = std::sqrt(mx * mx + my * my);
            if (lm < 1e-4f) continue; // straight through: nothing to keep off
            const float m = std::min(pq.cornerMargin, 0.5f * std::min(la, lb));
            waypoints[i] = {c.x - mx / lm * m, c.y - my / lm * m};
        }
    }
    return !waypoints.empty();
}

} // namespace crowd::sim
