// The naming rule that joins per-component scalars of Exodus II and CGNS files into vectors
// (io/component_vectors.h): each family of suffixes, the order of the result, and the names that
// must stay scalars.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "vrf/io/component_vectors.h"

namespace vrf::io {
namespace {

mesh::DataArray scalar(const std::string& name, std::vector<float> values) {
  mesh::DataArray a;
  a.name = name;
  a.values = std::move(values);
  return a;
}

std::vector<std::string> names(const std::vector<mesh::DataArray>& arrays) {
  std::vector<std::string> out;
  for (const auto& a : arrays) out.push_back(a.name + "/" + std::to_string(a.components));
  return out;
}

TEST(ComponentVectors, EachSuffixFamilyMakesAVectorInComponentOrder) {
  for (const auto& [x, y, z, base] : std::vector<std::array<std::string, 4>>{{"vel_x", "vel_y", "vel_z", "vel"},
                                                                            {"vel_X", "vel_Y", "vel_Z", "vel"},
                                                                            {"Ux", "Uy", "Uz", "U"},
                                                                            {"VelocityX", "VelocityY", "VelocityZ", "Velocity"}}) {
    SCOPED_TRACE(base);
    // Given in the order z, x, y: the vector sits where its x component was.
    const auto result = assembleComponentVectors({scalar(z, {3, 6}), scalar("p", {7, 8}), scalar(x, {1, 4}), scalar(y, {2, 5})});
    ASSERT_EQ(names(result), (std::vector<std::string>{"p/1", base + "/3"}));
    EXPECT_EQ(result[1].values, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  }
}

TEST(ComponentVectors, IncompleteMixedOrNamelessTriplesStayScalars) {
  EXPECT_EQ(names(assembleComponentVectors({scalar("vel_x", {1}), scalar("vel_y", {2})})),
            (std::vector<std::string>{"vel_x/1", "vel_y/1"}));
  EXPECT_EQ(names(assembleComponentVectors({scalar("vel_x", {1}), scalar("velY", {2}), scalar("vel_Z", {3})})),
            (std::vector<std::string>{"vel_x/1", "velY/1", "vel_Z/1"}));
  EXPECT_EQ(names(assembleComponentVectors({scalar("x", {1}), scalar("y", {2}), scalar("z", {3})})),
            (std::vector<std::string>{"x/1", "y/1", "z/1"}));
  // A scalar already named like the vector: nothing is overwritten.
  EXPECT_EQ(names(assembleComponentVectors({scalar("U", {0}), scalar("Ux", {1}), scalar("Uy", {2}), scalar("Uz", {3})})),
            (std::vector<std::string>{"U/1", "Ux/1", "Uy/1", "Uz/1"}));
}

TEST(ComponentVectors, UnderscoreFamilyWinsOverTheBareOne) {
  // vel_x, vel_y, vel_z is "vel" (family _x), never "vel_" (family x).
  const auto result = assembleComponentVectors({scalar("vel_x", {1}), scalar("vel_y", {2}), scalar("vel_z", {3})});
  ASSERT_EQ(names(result), (std::vector<std::string>{"vel/3"}));
}

}  // namespace
}  // namespace vrf::io
