// Derived kinematic quantities: D, W, vorticity, Q-criterion, speed, and their point arrays.
#include "vrf/field/kinematics.h"

#include <gtest/gtest.h>

#include "vrf/core/error.h"

namespace vrf::field {
namespace {

Mat3d sample() {
  Mat3d j;
  j << 1.0, 3.0, -2.0, 0.5, -1.0, 4.0, 2.0, -3.0, 0.25;
  return j;
}

TEST(Kinematics, StrainSpinVorticity) {
  const Mat3d j = sample();
  EXPECT_EQ(strainRate(j) + spin(j), j);
  EXPECT_EQ(strainRate(j), strainRate(j).transpose());
  EXPECT_EQ(spin(j), -spin(j).transpose());
  // omega = curl u = (J21 - J12, J02 - J20, J10 - J01) and W v = omega x v / 2.
  const Vec3d w = vorticity(j);
  EXPECT_EQ(w, Vec3d(-3.0 - 4.0, -2.0 - 2.0, 0.5 - 3.0));
  const Vec3d v(0.3, -0.7, 1.1);
  EXPECT_LT((spin(j) * v - 0.5 * w.cross(v)).norm(), 1e-15);
}

TEST(Kinematics, QCriterion) {
  Mat3d rotation;  // solid-body rotation about z: Q = Omega^2
  rotation << 0.0, -2.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  EXPECT_DOUBLE_EQ(qCriterion(rotation), 4.0);
  Mat3d strain = Mat3d::Zero();
  strain.diagonal() << 2.0, -0.5, -1.5;
  EXPECT_DOUBLE_EQ(qCriterion(strain), -0.5 * (4.0 + 0.25 + 2.25));
  Mat3d shear = Mat3d::Zero();
  shear(0, 1) = 3.0;  // simple shear: |W| = |D|, Q = 0
  EXPECT_DOUBLE_EQ(qCriterion(shear), 0.0);
  // For traceless J, Q = -tr(J^2)/2.
  Mat3d j = sample();
  j.diagonal().array() -= j.trace() / 3.0;
  EXPECT_NEAR(qCriterion(j), -0.5 * (j * j).trace(), 1e-12);
}

TEST(Kinematics, DerivedArrays) {
  const Mat3d j = sample();
  mesh::DataArray gradient{"velocity_gradient", 9, {}, ScalarType::Float32};
  mesh::DataArray velocity{"velocity", 3, {}, ScalarType::Float32};
  for (int n = 0; n < 3; ++n) {
    for (Eigen::Index r = 0; r < 3; ++r)
      for (Eigen::Index c = 0; c < 3; ++c) gradient.values.push_back(float(j(r, c)) * float(n + 1));
    velocity.values.insert(velocity.values.end(), {3.0f * float(n), 4.0f * float(n), 0.0f});
  }
  DerivedSelection all = parseDerivedSelection("strain6,vorticity,q,speed", "cli");
  const auto arrays = deriveKinematics(gradient, &velocity, all);
  ASSERT_EQ(arrays.size(), 4u);
  EXPECT_EQ(arrays[0].name, "strain_rate");
  ASSERT_EQ(arrays[0].components, 6);
  // Node 1 has J scaled by 2. XX, YY, ZZ, XY, YZ, XZ.
  const std::array<double, 6> d{2.0, -2.0, 0.5, 3.5, 1.0, 0.0};
  for (int k = 0; k < 6; ++k) EXPECT_FLOAT_EQ(arrays[0].at(1, k), float(d[std::size_t(k)])) << k;
  EXPECT_EQ(arrays[1].name, "vorticity");
  EXPECT_FLOAT_EQ(arrays[1].at(2, 0), -21.0f);
  EXPECT_EQ(arrays[2].name, "q_criterion");
  EXPECT_NEAR(arrays[2].at(1, 0), 4.0 * qCriterion(j), 1e-4);
  EXPECT_EQ(arrays[3].name, "speed");
  EXPECT_FLOAT_EQ(arrays[3].at(2, 0), 10.0f);

  const auto nine = deriveKinematics(gradient, nullptr, parseDerivedSelection("strain", "cli"));
  ASSERT_EQ(nine.size(), 1u);
  EXPECT_EQ(nine[0].components, 9);
  EXPECT_FLOAT_EQ(nine[0].at(0, 1), 1.75f);
  EXPECT_FLOAT_EQ(nine[0].at(0, 3), 1.75f);
}

TEST(Kinematics, ParseRejectsUnknownNames) {
  const DerivedSelection none = parseDerivedSelection("", "cli");
  EXPECT_FALSE(none.strainRate || none.vorticity || none.qCriterion || none.speed);
  try {
    parseDerivedSelection("q,helicity", "vrf derive");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "vrf derive: --derived: unknown quantity 'helicity' (expected strain, strain6, vorticity, q, speed)");
  }
}

}  // namespace
}  // namespace vrf::field
