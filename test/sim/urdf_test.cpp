// SPDX-License-Identifier: Apache-2.0
#include "mobidock/sim/urdf_loader.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <fstream>
#include <sstream>
#include <vector>

namespace mobidock::sim {
namespace {

const std::string kUrdf = std::string(MOBIDOCK_SOURCE_DIR) + "/urdf/";

std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string errorOf(const std::string& xml) {
  try {
    parseVehicleUrdf(xml, "edited.urdf");
  } catch (const UrdfError& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted";
  return "";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

TEST(Urdf, DsHasEightThrustersWithUnitAxesAndItsFrames) {
  const VehicleDescription v = loadVehicleUrdf(kUrdf + "ds.urdf");
  ASSERT_EQ(v.thrusters.size(), 8u);
  for (const auto& t : v.thrusters) EXPECT_NEAR(t.axis.norm(), 1.0, 1e-9);
  EXPECT_TRUE(v.thrusters[0].axis.isApprox(Vec3(1, 1, 0).normalized(), 1e-6));
  EXPECT_TRUE(v.thrusters[4].axis.isApprox(Vec3::UnitZ(), 1e-6));
  ASSERT_TRUE(v.docking_interface && v.camera && v.usbl);
  EXPECT_NEAR(v.docking_interface->position.z(), -0.40, 1e-12);
  EXPECT_TRUE((v.camera->orientation * Vec3::UnitZ()).isApprox(-Vec3::UnitZ(), 1e-6)) << "camera looks down";
  EXPECT_NEAR(v.body.buoyancy_n, v.body.weight_n, 0.01 * v.body.weight_n);
}

TEST(Urdf, TauvCarriesPresteroCoefficients) {
  const VehicleDescription v = loadVehicleUrdf(kUrdf + "tauv.urdf");
  EXPECT_DOUBLE_EQ(v.body.mass_kg, 30.48);
  EXPECT_DOUBLE_EQ(v.body.added_mass(1, 1), 35.5);
  EXPECT_DOUBLE_EQ(v.body.added_mass(1, 5), -1.93);
  EXPECT_DOUBLE_EQ(v.body.added_mass(5, 1), -1.93);
  EXPECT_DOUBLE_EQ(v.body.quadratic_damping(0), 1.62);
  ASSERT_EQ(v.fins.size(), 2u);
  ASSERT_TRUE(v.propeller.has_value());
  ASSERT_TRUE(v.marker_board && v.docking_interface && v.usbl);
}

TEST(Urdf, ErrorsNameWhatIsWrong) {
  const std::string ds = slurp(kUrdf + "ds.urdf");
  EXPECT_NE(errorOf("<robot").find("not a valid URDF"), std::string::npos);
  EXPECT_NE(errorOf(replaced(ds, "<added_mass diag=\"141.2 158.1 414.7 33.3 23.8 39.1\"/>", "<added_mass diag=\"141.2 x\"/>")).find("added_mass"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(ds, "<thruster link=\"thruster_3\"", "<thruster link=\"thruster_33\"")).find("thruster_33"), std::string::npos);
  EXPECT_NE(errorOf(replaced(ds, "volume=\"0.29239766\"", "volume=\"nan\"")).find("volume"), std::string::npos);
  EXPECT_NE(errorOf(replaced(ds, "<inertial>\n      <origin xyz=\"0 0 0\"", "<inertial>\n      <origin xyz=\"0.1 0 0\"")).find("CG"), std::string::npos);
  EXPECT_NE(errorOf(replaced(replaced(ds, "<mobidock:hydrodynamics", "<mobidock:other"), "</mobidock:hydrodynamics>", "</mobidock:other>")).find("hydrodynamics"), std::string::npos);
  EXPECT_NE(errorOf(replaced(ds, "<linear_damping diag=\"182.2 0 438.9 0 84.0 0\"/>", "<linear_damping diag=\"-182.2 0 438.9 0 84.0 0\"/>"))
                .find("damping"),
            std::string::npos);
}

// Issue #10 item 7: urdfdom accepted the NaN and the loader then reported a missing collision shape.
TEST(Urdf, NanMassNamesTheAttributeAndTheLink) {
  const std::string e = errorOf(replaced(slurp(kUrdf + "ds.urdf"), "<mass value=\"300\"/>", "<mass value=\"nan\"/>"));
  EXPECT_NE(e.find("<mass> of link 'base_link' (line 14) attribute value='nan' is not a finite number"), std::string::npos) << e;
}

TEST(Urdf, ValuesOutsideTheirPhysicalRangeNameTheAttribute) {
  const std::string ds = slurp(kUrdf + "ds.urdf");
  std::string e = errorOf(replaced(ds, "time_constant=\"0.05\"", "time_constant=\"1e-300\""));
  EXPECT_NE(e.find("<thruster> link='thruster_1' (line 82) attribute time_constant='1e-300' must be in [0.001, 10] s"), std::string::npos) << e;
  e = errorOf(replaced(ds, "fluid_density=\"1026\"", "fluid_density=\"10\""));
  EXPECT_NE(e.find("fluid_density='10' must be in [900, 1100] kg/m^3"), std::string::npos) << e;
  const std::string tauv = slurp(kUrdf + "tauv.urdf");
  e = errorOf(replaced(tauv, "<coupling i=\"1\"", "<coupling i=\"1.5\""));
  EXPECT_NE(e.find("integers"), std::string::npos) << e;
  e = errorOf(replaced(tauv, "<coupling i=\"1\"", "<coupling i=\"1e300\""));
  EXPECT_NE(e.find("i='1e300' must be in [0, 5]"), std::string::npos) << e;
}

// Issue 10, item 7: a value near 1e308 is reported as written, with the range in 6
// significant digits, never 300 digits.
TEST(Urdf, HugeValuesArePrintedShortNamingTheAttribute) {
  const std::string e = errorOf(replaced(slurp(kUrdf + "ds.urdf"), "<mass value=\"300\"/>", "<mass value=\"1.5e308\"/>"));
  EXPECT_NE(e.find("value='1.5e308' must be in (0, 100000] kg"), std::string::npos) << e;
  EXPECT_LT(e.size(), 200u) << e;
}

// Every numeric attribute of both shipped URDFs, one at a time: its first number replaced by
// NaN, +1e308 or -1e308 gives an error naming that attribute (every range is bounded on both
// sides). Covers what urdfdom parses for us (inertial, geometry, joint origins) and the
// hydrodynamics block.
// The numeric attributes of a URDF text: ` name="value"` with a lower-case name and a value
// that starts with a digit or '-' and a digit. A plain scan: std::regex trips a GCC 12
// -Wmaybe-uninitialized false positive in the sanitizer build.
struct NumericAttribute {
  std::string name, value;
  std::size_t value_at = 0;
};
std::vector<NumericAttribute> numericAttributes(const std::string& xml) {
  std::vector<NumericAttribute> out;
  for (std::size_t eq = xml.find("=\""); eq != std::string::npos; eq = xml.find("=\"", eq + 1)) {
    std::size_t b = eq;
    while (b > 0 && (std::islower(static_cast<unsigned char>(xml[b - 1])) || xml[b - 1] == '_')) --b;
    if (b == eq || b == 0 || !std::isspace(static_cast<unsigned char>(xml[b - 1]))) continue;
    const std::size_t v = eq + 2, close = xml.find('"', v);
    if (close == std::string::npos) break;
    const std::size_t digit = (v < close && xml[v] == '-') ? v + 1 : v;
    if (digit >= close || !std::isdigit(static_cast<unsigned char>(xml[digit]))) continue;
    out.push_back({xml.substr(b, eq - b), xml.substr(v, close - v), v});
  }
  return out;
}

TEST(Urdf, EveryNumericAttributeRejectsNonFiniteAndHugeValues) {
  int checked = 0;
  for (const char* file : {"ds.urdf", "tauv.urdf"}) {
    const std::string xml = slurp(kUrdf + file);
    for (const NumericAttribute& a : numericAttributes(xml)) {
      const std::string& name = a.name;
      if (name == "version") continue;  // <?xml version="1.0"?>
      const std::string& value = a.value;
      const std::size_t first_end = value.find(' ');
      for (const char* bad : {"nan", "1e308", "-1e308"}) {
        std::string mutated = xml;
        mutated.replace(a.value_at, first_end == std::string::npos ? value.size() : first_end, bad);
        SCOPED_TRACE(std::string(file) + ": " + name + "=\"" + value + "\" -> " + bad);
        const std::string e = errorOf(mutated);
        EXPECT_NE(e.find(name + "='"), std::string::npos) << e;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 3 * 60) << "the scan found too few attributes";
}

TEST(Urdf, UrdfdomReasonIsInTheError) {
  const std::string ds = slurp(kUrdf + "ds.urdf");
  const std::string e = errorOf(replaced(ds, "<child link=\"thruster_3\"/>", "<child link=\"thruster_9\"/>"));
  EXPECT_NE(e.find("thruster_9"), std::string::npos) << e;
}

TEST(Urdf, MissingFileIsReported) {
  EXPECT_THROW(loadVehicleUrdf("/nonexistent/ds.urdf"), UrdfError);
}

}  // namespace
}  // namespace mobidock::sim
