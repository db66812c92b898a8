// SPDX-License-Identifier: Apache-2.0
#include "mobidock/planning/negotiation.hpp"

#include "mobidock/config/range.hpp"
#include "geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace mobidock::planning {

using config::Range;
using config::requireRanges;
using namespace detail;

const char* toString(Rejection r) {
  switch (r) {
    case Rejection::kNone:
      return "none";
    case Rejection::kInvalidInput:
      return "invalid_input";
    case Rejection::kSpeedRangesDisjoint:
      return "speed_ranges_disjoint";
    case Rejection::kAreaEmpty:
      return "area_empty";
    case Rejection::kNoneFits:
      return "none_fits";
    case Rejection::kPathTooLong:
      return "path_too_long";
  }
  return "unknown";
}

const char* toString(PathKind k) {
  switch (k) {
    case PathKind::kNone:
      return "none";
    case PathKind::kLine:
      return "line";
    case PathKind::kCircles:
      return "circles";
  }
  return "unknown";
}

Status NegotiationParams::validate() const {
  return requireRanges({
      {"disc_vertices", static_cast<double>(disc_vertices), Range::closed(8, 1024, "")},
      {"clearance_m", clearance_m, Range::closed(0.0, 1.0e4, "m")},
      {"expected_docking_time_s", expected_docking_time_s, Range::aboveLow(0.0, 1.0e5, "s")},
      {"time_margin", time_margin, Range::closed(0.0, 10.0, "")},
      {"lead_in_m", lead_in_m, Range::closed(0.0, 1.0e4, "m")},
      {"heading_count", static_cast<double>(heading_count), Range::closed(4, 720, "")},
      {"grid_points_per_axis", static_cast<double>(grid_points_per_axis), Range::closed(2, 200, "")},
      {"max_line_candidates", static_cast<double>(max_line_candidates), Range::closed(1, 1.0e6, "")},
      {"heading_weight", heading_weight, Range::closed(0.0, 1.0e3, "")},
      {"circle_radius_factor", circle_radius_factor, Range::closed(1.0, 100.0, "")},
      {"circle_radius_steps", static_cast<double>(circle_radius_steps), Range::closed(1, 64, "")},
      {"circle_vertices", static_cast<double>(circle_vertices), Range::closed(8, 1024, "")},
  });
}

Status TauvSituation::validate() const {
  if (!position_in_local.allFinite()) return Status::invalid("tauv_situation.position_in_local must be finite");
  return requireRanges({{"tauv_situation.yaw_rad", yaw_rad, Range::closed(-1.0e3, 1.0e3, "rad")},
                        {"tauv_situation.speed_mps", speed_mps, Range::closed(0.0, 20.0, "m/s")},
                        {"tauv_situation.depth_m", depth_m, Range::closed(0.0, 1.2e4, "m")}});
}

namespace {

namespace bs = bg::strategy::buffer;

/// Erosion by d > 0 [m] (a negative buffer). Round joins with n points per full circle: where
/// the exact erosion has an arc, this has its chords, at most d (1 - cos(pi / n)) outside it.
BMulti erode(const BMulti& m, double d, int n) {
  if (d <= 0.0 || m.empty()) return m;
  BMulti out;
  bg::buffer(m, out, bs::distance_symmetric<double>(-d), bs::side_straight(), bs::join_round(n), bs::end_round(n),
             bs::point_circle(n));
  return out;
}

/// Cell centres of a g x g grid over the box, those covered by `m`.
std::vector<Vec2> gridPointsIn(const BMulti& m, int g) {
  std::vector<Vec2> pts;
  if (m.empty()) return pts;
  BBox box;
  bg::envelope(m, box);
  const double x0 = box.min_corner().x(), y0 = box.min_corner().y();
  const double dx = (box.max_corner().x() - x0) / g, dy = (box.max_corner().y() - y0) / g;
  pts.reserve(static_cast<std::size_t>(g * g));
  for (int i = 0; i < g; ++i) {
    for (int j = 0; j < g; ++j) {
      const Vec2 p(x0 + (i + 0.5) * dx, y0 + (j + 0.5) * dy);
      if (bg::covered_by(toB(p), m)) pts.push_back(p);
    }
  }
  return pts;
}

void sortByDistance(std::vector<Vec2>* pts, const Vec2& from) {
  std::stable_sort(pts->begin(), pts->end(),
                   [&](const Vec2& a, const Vec2& b) { return (a - from).squaredNorm() < (b - from).squaredNorm(); });
}

struct LineFound {
  bool found = false;
  Vec2 start = Vec2::Zero();
  double yaw = 0.0;
  double cost = 0.0;
  int tests = 0;
};

LineFound searchLine(const BMulti& area, const TauvSituation& tauv, double length, const NegotiationParams& p) {
  LineFound best;
  best.cost = std::numeric_limits<double>::infinity();
  std::vector<Vec2> starts;
  if (bg::covered_by(toB(tauv.position_in_local), area)) starts.push_back(tauv.position_in_local);
  std::vector<Vec2> grid = gridPointsIn(area, p.grid_points_per_axis);
  sortByDistance(&grid, tauv.position_in_local);
  starts.insert(starts.end(), grid.begin(), grid.end());

  // Yaw offsets in order of size: 0, +d, -d, +2d, -2d, ... (heading_count of them in all).
  std::vector<double> offsets;
  const double step = 2.0 * kPi / p.heading_count;
  offsets.push_back(0.0);
  for (int j = 1; static_cast<int>(offsets.size()) < p.heading_count; ++j) {
    offsets.push_back(j * step);
    if (static_cast<int>(offsets.size()) < p.heading_count) offsets.push_back(-j * step);
  }

  for (const Vec2& s : starts) {
    const double d_cost = (s - tauv.position_in_local).norm() / length;
    if (d_cost >= best.cost) break;  // starts are sorted by distance: no later one can win
    for (const double off : offsets) {
      const double cost = d_cost + p.heading_weight * std::abs(off) / kPi;
      if (cost >= best.cost) break;  // offsets are sorted by size
      if (best.tests >= p.max_line_candidates) return best;
      ++best.tests;
      const double yaw = geo::wrapAngle(tauv.yaw_rad + off);
      const Vec2 e = s + length * Vec2(std::cos(yaw), std::sin(yaw));
      if (!bg::covered_by(toB(e), area)) continue;  // cheap test first
      BLine seg;
      bg::append(seg, toB(s));
      bg::append(seg, toB(e));
      if (bg::covered_by(seg, area)) {
        best.found = true;
        best.start = s;
        best.yaw = yaw;
        best.cost = cost;
        break;  // larger offsets from this start cost more
      }
    }
  }
  return best;
}

struct CircleFound {
  bool found = false;
  Vec2 centre = Vec2::Zero();
  double radius = 0.0;
};

CircleFound searchCircle(const BMulti& area, const TauvSituation& tauv, double r_min, const NegotiationParams& p) {
  CircleFound out;
  const double r_pref = p.circle_radius_factor * r_min;
  const Vec2& pos = tauv.position_in_local;
  const Vec2 left(-std::sin(tauv.yaw_rad), std::cos(tauv.yaw_rad));
  for (int k = 0; k < p.circle_radius_steps; ++k) {
    const double r =
        p.circle_radius_steps == 1 ? r_min : r_pref + (r_min - r_pref) * k / (p.circle_radius_steps - 1);
    const BMulti centres = erode(area, r, p.circle_vertices);
    if (centres.empty() || !(bg::area(centres) > 0.0)) continue;
    // The circles the TAUV is already on the tangent of first, then the grid and each
    // centre region's centroid, ordered by the TAUV's distance to the circle.
    std::vector<Vec2> cand = {pos + r * left, pos - r * left};
    for (const BPolygon& poly : centres) {
      BPoint c(0.0, 0.0);
      bg::centroid(poly, c);
      cand.push_back(fromB(c));
    }
    const std::vector<Vec2> grid = gridPointsIn(centres, p.grid_points_per_axis);
    cand.insert(cand.end(), grid.begin(), grid.end());
    std::stable_sort(cand.begin(), cand.end(), [&](const Vec2& a, const Vec2& b) {
      return std::abs((a - pos).norm() - r) < std::abs((b - pos).norm() - r);
    });
    for (const Vec2& c : cand) {
      if (bg::covered_by(circumscribedDisc(c, r, p.circle_vertices), area)) {
        out.found = true;
        out.centre = c;
        out.radius = r;
        return out;
      }
    }
  }
  return out;
}

BMulti areaMulti(const Restrictions& r, const NegotiationParams& p) {
  const BPolygon tether = inscribedDisc(r.tether.sv_position_in_local, r.tether.length_m, p.disc_vertices);
  const BPolygon site = inscribedDisc(r.site.centre_in_local, r.site.max_distance_m, p.disc_vertices);
  BMulti a;
  bg::intersection(tether, site, a);
  for (const NoGoPolygon& ng : r.no_go) {
    BMulti diff;
    bg::difference(a, polygonFrom(ng.vertices_in_local), diff);
    a = std::move(diff);
  }
  return erode(a, p.clearance_m, p.disc_vertices);
}

}  // namespace

Area availableArea(const Restrictions& r, const NegotiationParams& p) { return areaFrom(areaMulti(r, p)); }

double dockingSpeed(const Restrictions& r, const TauvSituation& tauv) {
  const double lo = std::max(r.ds.min_speed_mps, r.tauv.min_speed_mps);
  const double hi = std::min(r.ds.max_speed_mps, r.tauv.max_speed_mps);
  if (lo > hi) return 0.0;
  return std::clamp(tauv.speed_mps, lo, hi);
}

double requiredLength(double docking_speed_mps, const NegotiationParams& p) {
  return p.lead_in_m + docking_speed_mps * p.expected_docking_time_s * (1.0 + p.time_margin);
}

namespace {
NegotiationResult negotiateLocal(const Restrictions& r, const TauvSituation& tauv, const NegotiationParams& p) {
  NegotiationResult res;
  for (const Status& s : {p.validate(), r.validate(), tauv.validate()}) {
    if (!s) {
      res.rejection = Rejection::kInvalidInput;
      res.detail = s.message();
      return res;
    }
  }
  try {
    res.docking_speed_mps = dockingSpeed(r, tauv);
    if (!(res.docking_speed_mps > 0.0) && std::max(r.ds.min_speed_mps, r.tauv.min_speed_mps) >
                                              std::min(r.ds.max_speed_mps, r.tauv.max_speed_mps)) {
      res.rejection = Rejection::kSpeedRangesDisjoint;
      res.detail = "the DS holds [" + formatNumber(r.ds.min_speed_mps) + ", " + formatNumber(r.ds.max_speed_mps) +
                   "] m/s, the TAUV [" + formatNumber(r.tauv.min_speed_mps) + ", " +
                   formatNumber(r.tauv.max_speed_mps) + "] m/s";
      return res;
    }
    res.required_length_m = requiredLength(res.docking_speed_mps, p);
    if (!(res.required_length_m > 0.0)) {
      res.rejection = Rejection::kInvalidInput;
      res.detail = "the required length is 0: a stationary TAUV needs lead_in_m > 0";
      return res;
    }
    const BMulti area = areaMulti(r, p);
    res.area = areaFrom(area);
    res.area_m2 = bg::area(area);
    if (area.empty() || !(res.area_m2 > 0.0)) {
      res.rejection = Rejection::kAreaEmpty;
      res.detail = "tether, mission site, no-go polygons and a clearance of " + formatNumber(p.clearance_m) +
                   " m leave no area";
      return res;
    }
    const double length = res.required_length_m;
    const LineFound line = searchLine(area, tauv, length, p);
    res.line_candidates_tested = line.tests;
    if (line.found) {
      PathSegment seg;
      seg.kind = SegmentKind::kLine;
      seg.start_in_local = line.start;
      seg.start_yaw_rad = line.yaw;
      seg.length_m = length;
      seg.depth_m = tauv.depth_m;
      res.path.append(seg);
      res.kind = PathKind::kLine;
      res.rejection = Rejection::kNone;
      res.detail = "line of " + formatNumber(length) + " m";
      return res;
    }
    const double r_min = std::max(r.ds.min_turn_radius_m, r.tauv.min_turn_radius_m);
    const CircleFound circle = searchCircle(area, tauv, r_min, p);
    if (!circle.found) {
      res.rejection = Rejection::kNoneFits;
      res.detail = "no line of " + formatNumber(length) + " m and no circle of radius " + formatNumber(r_min) +
                   " m fits the available area of " + formatNumber(res.area_m2) + " m^2";
      return res;
    }
    const double lap = 2.0 * kPi * circle.radius;
    const int laps = static_cast<int>(std::ceil(length / lap - 1e-9));
    res.circle_radius_m = circle.radius;
    res.laps = laps;
    if (laps > Path::kMaxSegments) {
      res.rejection = Rejection::kPathTooLong;
      res.detail = std::to_string(laps) + " laps of radius " + formatNumber(circle.radius) + " m, at most " +
                   std::to_string(Path::kMaxSegments);
      return res;
    }
    // Enter the circle at its point nearest the TAUV, turning the way that is closer to its yaw.
    const Vec2 pos = tauv.position_in_local;
    Vec2 radial = pos - circle.centre;
    if (radial.norm() < 1e-9) radial = Vec2(std::sin(tauv.yaw_rad), -std::cos(tauv.yaw_rad));
    radial.normalize();
    const Vec2 entry = circle.centre + circle.radius * radial;
    const double phi = std::atan2(radial.y(), radial.x());
    const double yaw_ccw = geo::wrapAngle(phi + 0.5 * kPi), yaw_cw = geo::wrapAngle(phi - 0.5 * kPi);
    const bool ccw =
        std::abs(geo::wrapAngle(yaw_ccw - tauv.yaw_rad)) <= std::abs(geo::wrapAngle(yaw_cw - tauv.yaw_rad));
    for (int i = 0; i < laps; ++i) {
      PathSegment seg;
      seg.kind = SegmentKind::kArc;
      seg.start_in_local = entry;
      seg.start_yaw_rad = ccw ? yaw_ccw : yaw_cw;
      seg.signed_radius_m = ccw ? circle.radius : -circle.radius;
      seg.length_m = i + 1 < laps ? lap : length - (laps - 1) * lap;
      seg.depth_m = tauv.depth_m;
      res.path.append(seg);
    }
    res.kind = PathKind::kCircles;
    res.rejection = Rejection::kNone;
    res.detail = std::to_string(laps) + " laps of radius " + formatNumber(circle.radius) + " m";
    return res;
  } catch (const std::exception& e) {
    // Boost.Geometry throws on geometries it cannot handle (overlay_invalid_input_exception).
    res = NegotiationResult();
    res.rejection = Rejection::kInvalidInput;
    res.detail = std::string("geometry: ") + e.what();
    return res;
  }
}
}  // namespace

NegotiationResult negotiate(const Restrictions& r, const TauvSituation& tauv, const NegotiationParams& p,
                            const geo::LocalTangentPlane* ltp) {
  NegotiationResult res = negotiateLocal(r, tauv, p);
  if (res.accepted() && ltp != nullptr) res.path_wgs84 = toGeodetic(res.path, *ltp);
  return res;
}

}  // namespace mobidock::planning
