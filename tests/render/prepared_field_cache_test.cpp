// What a prepared cache stores of the field's preparation besides arrays (render/prepared_cache.h):
// the bounds, the default step and the calibration scales, taken by a cached render instead of a
// pass over the data. The stored numbers are checked against the analytic ones of a sheared box,
// and a header that lacks them leaves them to be computed.
#include <gtest/gtest.h>

#include <filesystem>

#include "support/temp_directory.h"
#include "support/test_meshes.h"
#include "vrf/io/prepared_cache.h"
#include "vrf/io/vtu_writer.h"
#include "vrf/mesh/mesh_validation.h"
#include "vrf/orientation/orientation_model.h"
#include "vrf/render/prepared_cache.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;

/// A 4 x 3 x 2 box of [0,2] x [0,1.5] x [0,0.5] (edges 0.5, 0.5, 0.25) in the simple shear
/// u = (y, 0, 0): J = [[0,1,0],[0,0,0],[0,0,0]] exactly (the nodal gradient of a linear field),
/// trace-free, so |J_dev|_F = 1, and max |u| = 1.5.
fs::path writeShearedBox(const fs::path& dir) {
  mesh::HexMesh mesh = test::structuredMesh(4, 3, 2, [](double s, double t, double w) { return Vec3d(2 * s, 1.5 * t, 0.5 * w); });
  mesh::DataArray velocity{"velocity", 3, {}};
  for (const Vec3f& p : mesh.points) velocity.values.insert(velocity.values.end(), {p.y(), 0.0f, 0.0f});
  mesh.pointData.add(velocity);
  const fs::path path = dir / "shear.vtu";
  io::writeVtu(mesh, path);
  return path;
}

TEST(PreparedFieldCache, TheStoredBoundsStepAndScalesAreTheAnalyticOnes) {
  test::TemporaryDirectory dir{"prepared-field-cache"};
  render::SceneDesc scene;
  scene.input.file = writeShearedBox(dir.path()).string();
  const fs::path cache = dir / "shear.vrfcache";
  render::prepareCache(scene, dir.path(), cache, mesh::ValidationPolicy{}, true);

  const io::PreparedCacheHeader header = io::readPreparedCacheHeader(cache);
  const render::StoredFieldPreparation stored = render::storedFieldPreparation(header);
  ASSERT_TRUE(stored.bounds && stored.defaultStep && stored.scales);
  EXPECT_EQ(stored.bounds->lower, Vec3f(0.0f, 0.0f, 0.0f));
  EXPECT_EQ(stored.bounds->upper, Vec3f(2.0f, 1.5f, 0.5f));
  // Half the mean shortest edge: every cell's shortest edge is 0.25.
  EXPECT_NEAR(*stored.defaultStep, 0.125, 1e-7);
  EXPECT_NEAR(stored.scales->uMax, 1.5, 1e-6);
  EXPECT_NEAR(stored.scales->sMax, 1.0, 1e-6);
  // nMax has no closed form here: it must be what measuring the stored arrays gives.
  const io::PreparedCacheContents contents = io::readPreparedCache(cache);
  const orientation::ReferenceScales measured = orientation::measureScales(
      *contents.mesh.pointData.find(io::kCachedGradientName), contents.mesh.pointData.find("velocity"));
  EXPECT_EQ(stored.scales->nMax, measured.nMax);
  EXPECT_GT(measured.nMax, 0.0);
}

TEST(PreparedFieldCache, WhatTheHeaderLacksIsLeftToCompute) {
  io::PreparedCacheHeader header;
  header.derivedValues = {{"bounds.lower.x", 0.0}, {"bounds.lower.y", 0.0}, {"bounds.upper.x", 1.0},
                          {"bounds.upper.y", 1.0}, {"bounds.upper.z", 1.0}, {"scales.u_max", 2.0},
                          {"scales.n_max", 3.0},   {"scales.s_max", 4.0}};
  // No bounds.lower.z, no default step, and no stored gradient for the scales to belong to.
  render::StoredFieldPreparation stored = render::storedFieldPreparation(header);
  EXPECT_FALSE(stored.bounds);
  EXPECT_FALSE(stored.defaultStep);
  EXPECT_FALSE(stored.scales);
  header.derivedValues.emplace_back("bounds.lower.z", -1.0);
  header.derivedValues.emplace_back("default_step", 0.5);
  header.pointArrays.push_back(std::string(io::kCachedGradientName));
  stored = render::storedFieldPreparation(header);
  ASSERT_TRUE(stored.bounds && stored.defaultStep && stored.scales);
  EXPECT_EQ(stored.bounds->lower, Vec3f(0.0f, 0.0f, -1.0f));
  EXPECT_EQ(*stored.defaultStep, 0.5);
  EXPECT_EQ(stored.scales->nMax, 3.0);
}

}  // namespace
}  // namespace vrf
