// Navigation mesh: Recast builds it from the scenario's floor, walls and obstacles;
// Detour answers A* (findPath) and string pulling (findStraightPath).
// Thread rule: a NavMesh belongs to the sim thread. Its Detour queries keep node pools and
// are not reentrant: findPath on lane k runs on one thread at a time; lanes beyond 0 are
// made by reserveLanes (sim thread) for the threads that plan paths in parallel.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/scenario/scenario.h"

class dtNavMesh;

namespace crowd::sim {

/// Figures of one navmesh build.
struct NavMeshInfo {
    double buildMs = 0;     ///< Wall-clock build time [ms].
    int polygons = 0;       ///< Polygons in the mesh.
    int vertices = 0;       ///< Vertices in the mesh.
    float cellSize = 0;     ///< Voxel size used [m].
    float agentRadius = 0;  ///< Largest body radius the mesh was built for [m].
    float erosion = 0;      ///< Distance the walkable area was eroded off walls [m] (≤ agentRadius).
    /// What the steering must keep beyond the mesh's edge for the largest body [m].
    float clearanceSlack() const { return agentRadius > erosion ? agentRadius - erosion : 0.0f; }
};

/// Settings of a path query.
struct PathQuery {
    float cornerMargin = 0.15f; ///< Interior corners are moved this far off the turn [m]. [Limit: 0..1]
};

class NavMesh {
public:
    ~NavMesh();
    NavMesh(const NavMesh&) = delete;
    NavMesh& operator=(const NavMesh&) = delete;

    /// Builds the navmesh of `scenario` for bodies up to `agentRadius` [m]. It is eroded by
    /// 0.1 m less than that (info().erosion), so doors of two radii stay on the map; an
    /// agent's centre on the mesh is at least the erosion clear of walls, and a path
    /// query's corner margin should add info().clearanceSlack(). Returns null and sets
    /// `error` (naming the scenario and the cause) when the geometry gives no mesh.
    static std::unique_ptr<NavMesh> build(const Scenario& scenario, float agentRadius,
                                          std::string* error);

    /// Waypoints from `start` to `goal` (start excluded, goal or the reachable point
    /// nearest to it included). Returns false when either point is off every polygon
    /// by more than 2 m horizontally, or no path exists.
    /// `lane`: which of the reserved queries to use [Limit: 0..lanes()-1].
    bool findPath(Vec2 start, Vec2 goal, std::vector<Vec2>& waypoints,
                  const PathQuery& query = {}, int lane = 0) const;
    /// Makes sure `n` query lanes exist, so n threads can plan at once [Limit: 1..64];
    /// false when Detour cannot allocate one (the lanes made so far stay usable).
    bool reserveLanes(int n);
    int lanes() const;

    /// Nearest point on the mesh within 2 m; false if none.
    bool nearestPoint(Vec2 p, Vec2* out) const;

    const NavMeshInfo& info() const { return mInfo; }

    /// Every polygon's outline on the floor plan [m] (for the UI's navmesh overlay).
    std::vector<std::vector<Vec2>> polygons() const;

    /// The underlying Detour mesh, for the DetourCrowd baseline in `bench`.
    dtNavMesh* detourMesh() const;

private:
    NavMesh();
    struct Impl;
    std::unique_ptr<Impl> mImpl;
    NavMeshInfo mInfo;
};

} // namespace crowd::sim
