// SPDX-License-Identifier: Apache-2.0
#pragma once

// Boost.Geometry types of the planning sources, kept out of the public headers so that a
// component including them does not compile Boost.Geometry. Cartesian metres, local ENU.

#include "mobidock/planning/negotiation.hpp"

#include <cmath>
#include <vector>

// Boost 1.74's Boost.Geometry includes one of Boost's own deprecated headers, which prints a
// #pragma message on every compile; the header is Boost's business, not ours.
#ifndef BOOST_ALLOW_DEPRECATED_HEADERS
#define BOOST_ALLOW_DEPRECATED_HEADERS
#endif
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/box.hpp>
#include <boost/geometry/geometries/linestring.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>

namespace mobidock::planning::detail {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPolygon = bg::model::polygon<BPoint>;  // clockwise, closed (Boost's defaults)
using BMulti = bg::model::multi_polygon<BPolygon>;
using BLine = bg::model::linestring<BPoint>;
using BBox = bg::model::box<BPoint>;

inline BPoint toB(const Vec2& v) { return BPoint(v.x(), v.y()); }
inline Vec2 fromB(const BPoint& p) { return Vec2(p.x(), p.y()); }

/// The polygon of an open vertex list (a closing vertex equal to the first is dropped),
/// orientation and closure corrected.
inline BPolygon polygonFrom(const std::vector<Vec2>& vertices) {
  BPolygon poly;
  std::size_t n = vertices.size();
  if (n > 1 && vertices.front() == vertices.back()) --n;
  for (std::size_t i = 0; i < n; ++i) bg::append(poly.outer(), toB(vertices[i]));
  bg::correct(poly);
  return poly;
}

/// Regular n-gon about c with its vertices at distance `vertex_radius` [m].
inline BPolygon regularPolygon(const Vec2& c, double vertex_radius, int n) {
  BPolygon poly;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * i / n;
    bg::append(poly.outer(), BPoint(c.x() + vertex_radius * std::cos(a), c.y() + vertex_radius * std::sin(a)));
  }
  bg::correct(poly);
  return poly;
}
/// Inscribed in the circle of radius r: the polygon lies inside the disc.
inline BPolygon inscribedDisc(const Vec2& c, double r, int n) { return regularPolygon(c, r, n); }
/// Circumscribed about the circle of radius r: the disc lies inside the polygon.
inline BPolygon circumscribedDisc(const Vec2& c, double r, int n) {
  return regularPolygon(c, r / std::cos(kPi / n), n);
}

inline std::vector<Vec2> ringFrom(const bg::model::ring<BPoint>& ring) {
  std::vector<Vec2> out;
  // Boost rings are closed: drop the repeated last vertex.
  for (std::size_t i = 0; i + 1 < ring.size(); ++i) out.push_back(fromB(ring[i]));
  return out;
}

inline Area areaFrom(const BMulti& m) {
  Area a;
  for (const BPolygon& p : m) {
    AreaPolygon ap;
    ap.outer = ringFrom(p.outer());
    for (const auto& h : p.inners()) ap.holes.push_back(ringFrom(h));
    a.push_back(std::move(ap));
  }
  return a;
}

inline BMulti multiFrom(const Area& a) {
  BMulti m;
  for (const AreaPolygon& ap : a) {
    BPolygon p;
    for (const Vec2& v : ap.outer) bg::append(p.outer(), toB(v));
    for (const auto& h : ap.holes) {
      p.inners().emplace_back();
      for (const Vec2& v : h) bg::append(p.inners().back(), toB(v));
    }
    bg::correct(p);
    m.push_back(std::move(p));
  }
  return m;
}

}  // namespace mobidock::planning::detail
