// SPDX-License-Identifier: Apache-2.0
#include "mobidock/sim/contact.hpp"

#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace mobidock::sim {

namespace {

btVector3 bt(const Vec3& v) { return btVector3(v.x(), v.y(), v.z()); }
Vec3 eig(const btVector3& v) { return Vec3(v.x(), v.y(), v.z()); }
btTransform bt(const geo::Pose& p) {
  return btTransform(btQuaternion(p.orientation.x(), p.orientation.y(), p.orientation.z(), p.orientation.w()), bt(p.position));
}

}  // namespace

struct ContactWorld::Impl {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  btCompoundShape compound_a, compound_b;
  btCollisionObject obj_a, obj_b;
  ContactParams params;
  double mass_a = 1.0, mass_b = 1.0;

  void build(const VehicleDescription& v, btCompoundShape& compound) {
    for (const CollisionShape& s : v.collision) {
      std::unique_ptr<btCollisionShape> shape;
      switch (s.type) {
        case ShapeType::kBox: shape = std::make_unique<btBoxShape>(bt(0.5 * s.size)); break;
        case ShapeType::kCylinderZ:
          shape = std::make_unique<btCylinderShapeZ>(btVector3(s.size.x(), s.size.y(), 0.5 * s.size.z()));
          break;
        case ShapeType::kSphere: shape = std::make_unique<btSphereShape>(s.size.x()); break;
      }
      shape->setMargin(0.0);
      compound.addChildShape(bt(s.origin), shape.get());
      shapes.push_back(std::move(shape));
    }
  }
};

ContactWorld::ContactWorld(const VehicleDescription& a, const VehicleDescription& b, const ContactParams& p)
    : impl_(std::make_unique<Impl>()) {
  impl_->params = p;
  impl_->mass_a = a.body.mass_kg;
  impl_->mass_b = b.body.mass_kg;
  impl_->build(a, impl_->compound_a);
  impl_->build(b, impl_->compound_b);
  impl_->obj_a.setCollisionShape(&impl_->compound_a);
  impl_->obj_b.setCollisionShape(&impl_->compound_b);
  impl_->world.addCollisionObject(&impl_->obj_a);
  impl_->world.addCollisionObject(&impl_->obj_b);
}

ContactWorld::~ContactWorld() {
  impl_->world.removeCollisionObject(&impl_->obj_a);
  impl_->world.removeCollisionObject(&impl_->obj_b);
}

ContactReport ContactWorld::update(const geo::KinematicState& a, const geo::KinematicState& b) noexcept {
  ContactReport r;
  impl_->obj_a.setWorldTransform(bt(a.pose));
  impl_->obj_b.setWorldTransform(bt(b.pose));
  impl_->world.updateAabbs();
  impl_->world.performDiscreteCollisionDetection();
  const double m_eff = std::min(impl_->mass_a, impl_->mass_b);
  const double k = impl_->params.stiffness_n_per_m;
  const double c = 2.0 * impl_->params.damping_ratio * std::sqrt(k * m_eff);
  Vec3 f_a = Vec3::Zero(), m_a = Vec3::Zero(), f_b = Vec3::Zero(), m_b = Vec3::Zero();
  const int manifolds = impl_->dispatcher.getNumManifolds();
  for (int i = 0; i < manifolds; ++i) {
    const btPersistentManifold* man = impl_->dispatcher.getManifoldByIndexInternal(i);
    const bool a_first = man->getBody0() == &impl_->obj_a;
    for (int j = 0; j < man->getNumContacts(); ++j) {
      const btManifoldPoint& pt = man->getContactPoint(j);
      const double depth = -pt.getDistance();
      if (depth <= 0.0) continue;
      // Normal on body B pointing towards body 0; make it point from B to A.
      Vec3 n = eig(pt.m_normalWorldOnB);
      Vec3 p_on_a = eig(a_first ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
      Vec3 p_on_b = eig(a_first ? pt.getPositionWorldOnB() : pt.getPositionWorldOnA());
      if (!a_first) n = -n;
      const Vec3 p = 0.5 * (p_on_a + p_on_b);
      const Vec3 v_a = a.twist.linear + a.twist.angular.cross(p - a.pose.position);
      const Vec3 v_b = b.twist.linear + b.twist.angular.cross(p - b.pose.position);
      const double approach = -(v_a - v_b).dot(n);  // > 0 when closing
      r.normal_speed_mps = std::max(r.normal_speed_mps, approach);
      r.max_depth_m = std::max(r.max_depth_m, depth);
      ++r.points;
      const double fn = std::max(0.0, k * depth + c * approach);  // push apart only
      const Vec3 F = fn * n;
      f_a += F;
      m_a += (p - a.pose.position).cross(F);
      f_b -= F;
      m_b += (p - b.pose.position).cross(-F);
    }
  }
  r.in_contact = r.points > 0;
  const geo::Mat3 Rta = a.pose.orientation.toRotationMatrix().transpose();
  const geo::Mat3 Rtb = b.pose.orientation.toRotationMatrix().transpose();
  r.wrench_a_body << Rta * f_a, Rta * m_a;
  r.wrench_b_body << Rtb * f_b, Rtb * m_b;
  return r;
}

}  // namespace mobidock::sim
