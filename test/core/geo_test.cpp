// SPDX-License-Identifier: Apache-2.0
#include "mobidock/geo/geodetic.hpp"
#include "mobidock/geo/pose.hpp"

#include <gtest/gtest.h>

#include <random>

namespace mobidock::geo {
namespace {

constexpr double kEarthA = 6378137.0;  // WGS-84 semi-major axis [m]

TEST(Frames, WrapAngleStaysInHalfOpenRange) {
  EXPECT_NEAR(wrapAngle(3.0 * kPi / 2.0), -kPi / 2.0, 1e-12);
  EXPECT_NEAR(wrapAngle(-3.0 * kPi / 2.0), kPi / 2.0, 1e-12);
  EXPECT_NEAR(wrapAngle(kPi), -kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(0.25), 0.25, 1e-15);
}

TEST(Frames, RpyRoundTripAwayFromGimbalLock) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ang(-3.0, 3.0), pitch(-1.4, 1.4);
  for (int i = 0; i < 200; ++i) {
    const Vec3 rpy(ang(rng), pitch(rng), ang(rng));
    const Vec3 back = rpyFromQuat(quatFromRpy(rpy.x(), rpy.y(), rpy.z()));
    EXPECT_NEAR(wrapAngle(back.x() - rpy.x()), 0.0, 1e-9);
    EXPECT_NEAR(back.y(), rpy.y(), 1e-9);
    EXPECT_NEAR(wrapAngle(back.z() - rpy.z()), 0.0, 1e-9);
  }
}

TEST(Frames, YawIsCounterClockwiseFromEastAboutUp) {
  const Quat q = quatFromRpy(0.0, 0.0, kPi / 2.0);
  // Body forward (x) points north (local +y) at ENU yaw 90 deg; body left points west.
  EXPECT_TRUE((q * Vec3::UnitX()).isApprox(Vec3::UnitY(), 1e-12));
  EXPECT_TRUE((q * Vec3::UnitY()).isApprox(-Vec3::UnitX(), 1e-12));
}

TEST(Frames, NedAndFrdSwapsAreSelfInverse) {
  const Vec3 v(1.0, 2.0, 3.0);
  EXPECT_EQ(nedFromEnu(v), Vec3(2.0, 1.0, -3.0));
  EXPECT_EQ(nedFromEnu(nedFromEnu(v)), v);
  EXPECT_EQ(frdFromFlu(v), Vec3(1.0, -2.0, -3.0));
}

TEST(Frames, HeadingAndEnuYawConvert) {
  EXPECT_NEAR(enuYawFromHeading(0.0), kPi / 2.0, 1e-12);        // north
  EXPECT_NEAR(enuYawFromHeading(kPi / 2.0), 0.0, 1e-12);        // east
  EXPECT_NEAR(headingFromEnuYaw(kPi), 1.5 * kPi, 1e-12);        // west
  EXPECT_NEAR(headingFromEnuYaw(enuYawFromHeading(4.0)), 4.0, 1e-12);
}

TEST(Frames, RotationErrorIsTheShortestRotationVector) {
  const Quat a = quatFromRpy(0.1, -0.2, 0.3);
  const Vec3 rv(0.2, -0.1, 0.4);
  const Quat b = Quat(Eigen::AngleAxisd(rv.norm(), rv.normalized())) * a;
  EXPECT_TRUE(rotationError(a, b).isApprox(rv, 1e-12));
  EXPECT_NEAR(rotationError(a, Quat(-b.coeffs())).norm(), rv.norm(), 1e-12);  // q and -q alike
  EXPECT_NEAR(rotationError(a, a).norm(), 0.0, 1e-15);
}

TEST(Pose, ComposeAndInverseAreConsistent) {
  Pose a, b;
  a.position = Vec3(1, 2, 3);
  a.orientation = quatFromRpy(0.1, 0.2, 0.3);
  b.position = Vec3(-0.5, 0.4, 2.0);
  b.orientation = quatFromRpy(-0.3, 0.1, 1.0);
  const Vec3 p(0.3, -0.7, 1.1);
  EXPECT_TRUE((a * b).transformPoint(p).isApprox(a.transformPoint(b.transformPoint(p)), 1e-12));
  EXPECT_TRUE((a * a.inverse()).position.isZero(1e-12));
  EXPECT_NEAR((a.inverse() * a).orientation.angularDistance(Quat::Identity()), 0.0, 1e-12);
}

TEST(KinematicState, PointVelocityIncludesRotation) {
  KinematicState s;
  s.twist.linear = Vec3(1, 0, 0);
  s.twist.angular = Vec3(0, 0, 0.5);
  // A point 2 m left of the body moves backwards at 1 m/s from the yaw rate: 1 - 0.5*2 = 0.
  EXPECT_TRUE(s.pointVelocity(Vec3(0, 2, 0)).isZero(1e-12));
  // Centripetal acceleration of a point at 2 m: omega^2 r = 0.5 m/s^2 towards the axis.
  EXPECT_TRUE(s.pointAcceleration(Vec3(0, 2, 0)).isApprox(Vec3(0, -0.5, 0), 1e-12));
}

TEST(Geodetic, OriginMapsToZero) {
  const LocalTangentPlane ltp({53.0793, 8.8017, 0.0});  // Bremen
  EXPECT_TRUE(ltp.toLocal({53.0793, 8.8017, 0.0}).isZero(1e-9));
}

TEST(Geodetic, RoundTripOverManyRandomPoints) {
  const LocalTangentPlane ltp({-33.9, 151.2, 12.0});
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> xy(-5000.0, 5000.0), z(-500.0, 10.0);
  for (int i = 0; i < 500; ++i) {
    const Vec3 p(xy(rng), xy(rng), z(rng));
    EXPECT_LT((ltp.toLocal(ltp.toGeodetic(p)) - p).norm(), 1e-6);
  }
}

TEST(Geodetic, KnownPointOneArcMinuteNorthAtEquator) {
  // On the equator the meridian radius of curvature is a(1 - e^2): 1 arc-minute of
  // latitude is 6335439.327 m * pi / 10800 = 1842.9 m.
  const LocalTangentPlane ltp({0.0, 0.0, 0.0});
  const Vec3 p = ltp.toLocal({1.0 / 60.0, 0.0, 0.0});
  EXPECT_NEAR(p.y(), 6335439.327 * kPi / 10800.0, 0.05);
  EXPECT_NEAR(p.x(), 0.0, 1e-6);
  EXPECT_LT(p.z(), 0.0);  // the ellipsoid curves away below the tangent plane
  // One arc-minute of longitude at the equator: a * pi / 10800 = 1855.3 m east.
  const Vec3 q = ltp.toLocal({0.0, 1.0 / 60.0, 0.0});
  EXPECT_NEAR(q.x(), kEarthA * std::sin(kPi / 10800.0), 0.01);
}

TEST(Geodetic, OneKilometreOffsetIsOneKilometre) {
  const LocalTangentPlane ltp({45.0, 10.0, 0.0});
  const GeodeticPoint g = ltp.toGeodetic(Vec3(1000.0, 0.0, 0.0));
  EXPECT_NEAR(g.latitude_deg, 45.0, 1e-4);  // due east stays (almost) on the parallel
  EXPECT_GT(g.longitude_deg, 10.0);
  const Vec3 back = ltp.toLocal(g);
  EXPECT_NEAR(back.norm(), 1000.0, 1e-6);
  // The tangent plane drops below the sphere: height of a point 1 km away is about
  // -d^2 / (2R) = -0.0785 m on the ellipsoid.
  const Vec3 on_ellipsoid = ltp.toLocal({g.latitude_deg, g.longitude_deg, 0.0});
  EXPECT_NEAR(on_ellipsoid.z(), -1000.0 * 1000.0 / (2.0 * 6.37e6), 0.01);
}

TEST(Geodetic, LocalFromEnuMatchesFiniteDifferences) {
  const LocalTangentPlane ltp({45.0, 10.0, 0.0});
  const GeodeticPoint p = ltp.toGeodetic(Vec3(3000.0, 2000.0, -20.0));
  const Quat q = ltp.localFromEnuAt(p);
  // 1 m north of p in p's own ENU frame, expressed in the origin's frame.
  const double dlat = 1.0 / 111132.0;
  const Vec3 north = ltp.toLocal({p.latitude_deg + dlat, p.longitude_deg, p.altitude_m}) - ltp.toLocal(p);
  EXPECT_LT(((q * Vec3::UnitY()) - north.normalized()).norm(), 1e-5);
  EXPECT_GT(rotationError(Quat::Identity(), q).norm(), 1e-4);  // convergence is not zero here
}

TEST(Geodetic, RejectsBadOriginWithItsName) {
  EXPECT_THROW(LocalTangentPlane({91.0, 0.0, 0.0}), std::invalid_argument);
  try {
    LocalTangentPlane ltp({0.0, std::nan(""), 0.0});
    FAIL() << "NaN longitude accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("longitude_deg"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mobidock::geo
