// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file What each party contributes to the trajectory negotiation (Dahn et al., Sec. IV-D):
/// the DS's and the TAUV's manoeuvrability, the SV's tether, no-go polygons (borders,
/// shipping lanes) and the distance from the mission site. Plain values in the local ENU
/// frame (geo/frames.hpp); convert WGS-84 inputs with geo::LocalTangentPlane first.

#include "mobidock/planning/path.hpp"
#include "mobidock/status.hpp"

#include <string>
#include <vector>

namespace mobidock::planning {

/// A vehicle's manoeuvrability as it applies to the docking run.
struct VehicleLimits {
  double min_speed_mps = 0.3;      ///< [m/s] slowest speed it holds course at, >= 0
  double max_speed_mps = 2.0;      ///< [m/s] fastest, > min_speed_mps
  double min_turn_radius_m = 10.0;  ///< [m] tightest turn at docking speed, > 0

  /// `name` prefixes the field in the message ("tauv.").
  Status validate(const std::string& name) const;
};

/// The SV's tether: the DS must stay within `length_m` (horizontally) of the SV.
struct TetherLimit {
  Vec2 sv_position_in_local = Vec2::Zero();  ///< [m] ENU east, north
  double length_m = 300.0;                   ///< [m] usable horizontal reach, > 0
  Status validate() const;
};

/// The mission site: docking must stay within `max_distance_m` of `centre_in_local`.
struct MissionSite {
  Vec2 centre_in_local = Vec2::Zero();  ///< [m]
  double max_distance_m = 1000.0;        ///< [m] > 0
  Status validate() const;
};

/// An area nobody may enter (a border, a shipping lane). A simple polygon of at least 3
/// finite, distinct vertices in either orientation; a closing vertex equal to the first is
/// allowed and ignored. Self-intersecting or zero-area polygons are rejected.
struct NoGoPolygon {
  std::vector<Vec2> vertices_in_local;  ///< [m]
  std::string name;                      ///< for messages ("shipping lane A"); may be empty
  /// `index` names the polygon in the message (no_go[2]).
  Status validate(int index) const;
};

/// Everything the parties contribute. The DS collects them (Sec. IV-D).
struct Restrictions {
  VehicleLimits ds;    ///< from the DS
  VehicleLimits tauv;  ///< from the TAUV
  TetherLimit tether;  ///< from the SV
  MissionSite site;    ///< from the mission (SV or operator)
  std::vector<NoGoPolygon> no_go;  ///< from the SV or operator; at most kMaxNoGo
  static constexpr int kMaxNoGo = 64;
  Status validate() const;
};

}  // namespace mobidock::planning
