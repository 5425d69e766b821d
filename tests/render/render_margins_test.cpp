// The margins a rank of a distributed render needs: core = 1.01 step + 1e-5 of the largest
// extent; ghost = core + 1.01 largest cell diagonal; the scene step wins over the mesh default.
#include <gtest/gtest.h>

#include "vrf/render/render_margins.h"

#include <string>
#include <vector>

namespace {

using namespace vrf;

Bounds3f box(float x, float y, float z) {
  Bounds3f b;
  b.lower = Vec3f(0.0f, 0.0f, 0.0f);
  b.upper = Vec3f(x, y, z);
  return b;
}

TEST(RenderMargins, CoreCoversOneStepAndGhostAddsTheLargestCellDiagonal) {
  const distributed::DomainMargins m = render::renderMargins(0.1, 0.5, box(2.0f, 10.0f, 4.0f));
  EXPECT_NEAR(m.core, 0.101 + 1e-4, 1e-12);
  EXPECT_NEAR(m.ghost, 0.101 + 1e-4 + 0.505, 1e-12);
}

TEST(RenderMargins, TheRuleTakesTheSceneStepElseTheMeshDefault) {
  distributed::WholeMeshFacts facts;
  facts.bounds = box(1.0f, 1.0f, 1.0f);
  facts.defaultStep = 0.02;
  facts.maxCellDiagonal = 0.2;
  EXPECT_NEAR(render::renderMarginRule(0.0)(facts).core, 0.0202 + 1e-5, 1e-12);
  EXPECT_NEAR(render::renderMarginRule(0.5)(facts).core, 0.505 + 1e-5, 1e-12);
  EXPECT_NEAR(render::renderMarginRule(0.5)(facts).ghost, 0.505 + 1e-5 + 0.202, 1e-12);
}

// A velocity that exists as cell data only travels with the cells, and since its gradient reads
// the converted values at the neighbouring nodes, the ghost margin holds a second ring of cells.
TEST(RenderMargins, CellVelocityTravelsAndAddsASecondRingWhenDifferentiated) {
  distributed::WholeMeshFacts facts;
  facts.bounds = box(1.0f, 1.0f, 1.0f);
  facts.defaultStep = 0.02;
  facts.maxCellDiagonal = 0.2;
  facts.cellArrays.add(mesh::DataArray{"U", 3, {}, ScalarType::Float32});
  facts.pointArrays.add(mesh::DataArray{"p", 1, {}, ScalarType::Float32});
  render::SceneDesc scene;
  const distributed::DomainMargins tensor = render::renderMarginRule(scene)(facts);
  EXPECT_NEAR(tensor.core, 0.0202 + 1e-5, 1e-12);
  EXPECT_NEAR(tensor.ghost, 0.0202 + 1e-5 + 2 * 0.202, 1e-12);
  EXPECT_EQ(tensor.cellArrays, std::vector<std::string>{"U"});

  scene.model = render::VisualModel::Scalar;  // the speed: sampled, not differentiated
  const distributed::DomainMargins scalar = render::renderMarginRule(scene)(facts);
  EXPECT_NEAR(scalar.ghost, 0.0202 + 1e-5 + 0.202, 1e-12);
  EXPECT_EQ(scalar.cellArrays, std::vector<std::string>{"U"});

  scene.model = render::VisualModel::Tensor;
  facts.pointArrays.add(mesh::DataArray{"U", 3, {}, ScalarType::Float32});  // point data wins: nothing to carry
  const distributed::DomainMargins point = render::renderMarginRule(scene)(facts);
  EXPECT_NEAR(point.ghost, 0.0202 + 1e-5 + 0.202, 1e-12);
  EXPECT_TRUE(point.cellArrays.empty());
}

}  // namespace
