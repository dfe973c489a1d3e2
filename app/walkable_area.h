// A scenario's walkable area as one polygon with holes, for analysis tools that take the
// geometry of a run as WKT (PedPy's WalkableArea): the floor (the floor rectangles, or the
// bounds), inside the bounds, minus every wall and obstacle footprint.
#pragma once

#include <string>
#include <vector>

namespace crowd::sim {
struct Scenario;
} // namespace crowd::sim

namespace crowd::app {

/// A point of the floor plane in double precision [m].
struct PlanePoint {
    double x = 0, y = 0;
};

/// A polygon with holes: rings[0] the outer ring, counter-clockwise; the others holes,
/// clockwise (OGC's and shapely's orientation). Rings are not closed here: the last point
/// is not the first again.
struct WalkableArea {
    std::vector<std::vector<PlanePoint>> rings; ///< Empty: nothing is walkable.
    double area = 0;         ///< Of the polygon, holes taken out [m²].
    int parts = 0;           ///< Disconnected parts of the walkable floor found.
    double droppedArea = 0;  ///< Area of the parts other than the largest, left out [m²].
};

/// The walkable area of `sc`: (floor ∩ bounds) minus walls and obstacles. Walls are cut as
/// the navmesh cuts them (sim::wallSegmentCorners: each segment a rectangle of the wall's
/// thickness, its ends extended by half of it), obstacles as their rotated boxes. The
/// result is exact up to rounding of the intersection points (1e-7 m: points closer than
/// that are one point). Where the floor falls apart into several pieces (a room closed
/// off by walls), only the largest is kept, since a WalkableArea is one polygon; `parts`
/// and `droppedArea` say so. A glTF environment's own triangles are not read.
WalkableArea walkableArea(const sim::Scenario& sc);

/// `area` as a WKT POLYGON (coordinates as the shortest decimals that read back to the
/// same doubles; rings closed); "POLYGON EMPTY" without rings.
std::string toWkt(const WalkableArea& area);

} // namespace crowd::app
