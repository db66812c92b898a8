// SPDX-License-Identifier: Apache-2.0
#pragma once

/// @file URDF -> VehicleDescription. Standard parts through urdfdom (base_link inertial and
/// collision, fixed joints to named frames); hydrodynamics through the extension block
///
///   <mobidock:hydrodynamics fluid_density="1026" volume="0.0297" center_of_buoyancy="0 0 0.0196">
///     <added_mass diag="Xu' Yv' Zw' Kp' Mq' Nr'"> <coupling i="1" j="5" value="-1.93"/> </added_mass>
///     <linear_damping diag="..."/>  <quadratic_damping diag="..."/>
///     <thruster link="thruster_1" min="-680" max="680" time_constant="0.05"/>   (axis: link x)
///     <fin link="rudder" type="rudder|elevator" area="..." lift_slope="3.12" stall_deg="12"
///          max_deflection_deg="13.6" time_constant="0.1"/>
///     <propeller link="propeller" min="0" max="10" time_constant="0.3" torque_per_thrust="-0.14"/>
///   </mobidock:hydrodynamics>
///
/// documented in docs/vehicles.md. Errors name the file and the element or attribute.

#include "mobidock/sim/vehicle.hpp"

#include <stdexcept>
#include <string>

namespace mobidock::sim {

class UrdfError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// @throws UrdfError
VehicleDescription loadVehicleUrdf(const std::string& file);
/// @throws UrdfError; `source` names the text in errors.
VehicleDescription parseVehicleUrdf(const std::string& xml, const std::string& source);

}  // namespace mobidock::sim
