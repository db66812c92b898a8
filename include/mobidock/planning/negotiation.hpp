// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file Trajectory negotiation (Dahn et al., Sec. IV-D): the DS combines every party's
/// restrictions into the available area, searches it for a straight line long enough for
/// docking and, if none fits, stacks large circles instead. docs/negotiation.md states the
/// rule, the length formula, the search and its bounds.
///
/// 1. Area A = ((tether disc) ∩ (mission-site disc)) \ (∪ no-go polygons), eroded by
///    `clearance_m`. Each disc is a regular polygon of `disc_vertices` vertices inscribed in
///    the circle, so A never exceeds the true disc; it loses at most the sagitta
///    r (1 - cos(pi / n)) [m] at the rim (0.24 m for r = 200 m, n = 64). Boost.Geometry does
///    the set operations and the erosion (negative buffer).
/// 2. Docking speed v = the TAUV's speed clamped into the speed range both vehicles hold,
///    [max(ds.min, tauv.min), min(ds.max, tauv.max)].
///    Required length L = lead_in_m + v * expected_docking_time_s * (1 + time_margin).
/// 3. Line search: candidate starts (the TAUV's position, then a grid over A, nearest first)
///    times candidate yaws (the TAUV's yaw, then +-k * 360 deg / heading_count); a line fits
///    when the segment is covered by A. Cost J = d / L + heading_weight * |dyaw| / pi, d the
///    TAUV's distance to the start; branch and bound on d / L; at most max_line_candidates
///    (start, yaw) candidates examined.
/// 4. Circles when no line fits: radius R from circle_radius_factor * R_min down to R_min,
///    R_min = max(ds, tauv min_turn_radius_m); a centre fits when the circle (a circumscribed
///    polygon, so the true circle lies inside it) is covered by A; laps = ceil(L / (2 pi R)),
///    one arc segment per lap, the last one cut so the path is exactly L long.
/// 5. Otherwise a rejection with its reason.
///
/// Negotiation is set-up work (it allocates; milliseconds, docs/negotiation.md), run when a
/// docking request arrives, never inside a control step.

#include "mobidock/planning/path.hpp"
#include "mobidock/planning/restrictions.hpp"
#include "mobidock/status.hpp"

#include <string>
#include <vector>

namespace mobidock::planning {

struct NegotiationParams {
  int disc_vertices = 64;               ///< vertices of each disc polygon, [8, 1024]
  double clearance_m = 10.0;            ///< [m] erosion of the area (DS beside the TAUV, drift), >= 0
  double expected_docking_time_s = 300.0;  ///< [s] time the approach and coupling are expected to take, > 0
  double time_margin = 0.5;             ///< extra fraction of that time, [0, 10]
  double lead_in_m = 30.0;              ///< [m] straight run before docking starts (TAUV settles), >= 0
  int heading_count = 72;               ///< candidate yaws around the circle, [4, 720]
  int grid_points_per_axis = 24;        ///< candidate starts or centres per axis of A's bounding box, [2, 200]
  int max_line_candidates = 50000;      ///< (start, yaw) candidates examined at most, [1, 1e6]
  double heading_weight = 1.0;          ///< weight of |dyaw| / pi against d / L, >= 0
  double circle_radius_factor = 2.0;    ///< preferred radius / R_min, [1, 100]
  int circle_radius_steps = 4;          ///< radii tried from the preferred one down to R_min, [1, 64]
  int circle_vertices = 64;             ///< vertices of the circumscribed test polygon, [8, 1024]
  Status validate() const;
};

/// The TAUV when the negotiation runs (local ENU).
struct TauvSituation {
  Vec2 position_in_local = Vec2::Zero();  ///< [m]
  double yaw_rad = 0.0;                   ///< [rad] ENU yaw of its course
  double speed_mps = 1.0;                 ///< [m/s] current speed through the water, >= 0
  double depth_m = 10.0;                  ///< [m] the docking depth, >= 0
  Status validate() const;
};

/// A polygon of the available area: an outer ring and holes, open rings (no repeated vertex).
struct AreaPolygon {
  std::vector<Vec2> outer;
  std::vector<std::vector<Vec2>> holes;
};
using Area = std::vector<AreaPolygon>;

enum class Rejection {
  kNone,                  ///< accepted
  kInvalidInput,          ///< a parameter, restriction or the TAUV situation failed validate()
  kSpeedRangesDisjoint,   ///< no speed both the DS and the TAUV can hold
  kAreaEmpty,             ///< the restrictions leave no area (after the clearance)
  kNoneFits,              ///< neither a line nor a circle of radius R_min fits
  kPathTooLong,           ///< circles fit but need more than Path::kMaxSegments laps
};
const char* toString(Rejection r);

enum class PathKind { kNone, kLine, kCircles };
const char* toString(PathKind k);

struct NegotiationResult {
  Rejection rejection = Rejection::kInvalidInput;
  std::string detail;        ///< human-readable reason or summary
  PathKind kind = PathKind::kNone;
  Path path;                 ///< local ENU, when accepted
  GeodeticPath path_wgs84;   ///< the same in WGS-84, when accepted and a tangent plane was given
  double docking_speed_mps = 0.0;  ///< v
  double required_length_m = 0.0;  ///< L
  double circle_radius_m = 0.0;    ///< R, circles only
  int laps = 0;                    ///< circles only
  int line_candidates_tested = 0;  ///< (start, yaw) candidates the line search examined
  Area area;                       ///< the available area A
  double area_m2 = 0.0;
  bool accepted() const { return rejection == Rejection::kNone; }
};

/// Step 1 alone: the available area (empty when nothing is left). Inputs must be valid.
Area availableArea(const Restrictions& r, const NegotiationParams& p);
/// Steps 2 and 3 of the file comment: v and L (0 when the speed ranges are disjoint).
double dockingSpeed(const Restrictions& r, const TauvSituation& tauv);
double requiredLength(double docking_speed_mps, const NegotiationParams& p);

/// The whole negotiation. Never throws; invalid inputs give Rejection::kInvalidInput with the
/// validate() message in `detail`. With `ltp` (the tangent plane of the local frame) an
/// accepted path is also given in WGS-84 (toGeodetic).
NegotiationResult negotiate(const Restrictions& r, const TauvSituation& tauv, const NegotiationParams& p,
                            const geo::LocalTangentPlane* ltp = nullptr);

}  // namespace mobidock::planning
