// SPDX-License-Identifier: Apache-2.0
#include "mobidock/control/rigid_body_model.hpp"

#include <Eigen/Eigenvalues>

#include <stdexcept>

namespace mobidock::control {

Status RigidBodyParams::validate(const std::string& name) const {
  auto bad = [&](const std::string& what) { return Status::invalid(name + ": " + what); };
  if (!(mass_kg > 0.0 && std::isfinite(mass_kg))) return bad("mass must be > 0, got " + formatNumber(mass_kg));
  if (!(inertia_diag.allFinite() && inertia_diag.minCoeff() > 0.0)) return bad("inertia diagonal must be > 0");
  if (!cob_in_body.allFinite()) return bad("centre of buoyancy must be finite");
  if (!(weight_n > 0.0 && std::isfinite(weight_n))) return bad("weight must be > 0");
  if (!(buoyancy_n >= 0.0 && std::isfinite(buoyancy_n))) return bad("buoyancy must be >= 0");
  if (!added_mass.allFinite()) return bad("added mass must be finite");
  if (!(added_mass - added_mass.transpose()).isZero(1e-9 * (1.0 + added_mass.cwiseAbs().maxCoeff())))
    return bad("added mass matrix must be symmetric");
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(added_mass);
  if (eig.eigenvalues().minCoeff() < -1e-9) return bad("added mass matrix must be positive semi-definite");
  if (!(linear_damping.allFinite() && linear_damping.minCoeff() >= 0.0)) return bad("linear damping must be >= 0");
  if (!(quadratic_damping.allFinite() && quadratic_damping.minCoeff() >= 0.0)) return bad("quadratic damping must be >= 0");
  return Status::ok();
}

RigidBodyModel::RigidBodyModel(const RigidBodyParams& p) : p_(p) {
  if (Status s = p.validate("rigid body"); !s) throw std::invalid_argument(s.message());
  M_rb_.setZero();
  M_rb_.topLeftCorner<3, 3>() = p.mass_kg * Mat3::Identity();
  M_rb_.bottomRightCorner<3, 3>() = p.inertia_diag.asDiagonal();
  M_ = M_rb_ + p.added_mass;
  ldlt_.compute(M_);
}

}  // namespace mobidock::control
