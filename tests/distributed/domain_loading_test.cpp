// Data-parallel loading in one process (in-process ranks, LocalGroup): for P = 1..8 every cell is
// owned by exactly one rank, the gradient at every trusted node equals the one-process gradient,
// the calibration scales and the whole-mesh facts (bounds, default step) are the serial ones, and
// a failure on one rank is reported by that rank alone.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include "vrf/core/error.h"
#include "vrf/field/gradient.h"
#include "vrf/gen/generator.h"
#include "vrf/mesh/cell_statistics.h"
#include "vrf/parallel/local_communicator.h"
#include "vrf/render/render_margins.h"
#include "vrf/distributed/domain_loading.h"
#include "vrf/render/scene.h"
#include "vrf/render/scene_input.h"
#include "vrf/render/volume_renderer.h"

namespace {

using namespace vrf;

render::SceneDesc jitteredScene(const std::string& model) {
  return render::parseScene(R"({"input": {"generator": "taylor-vortex", "resolution": [6, 36, 8], "jitter": 0.1},
                                "model": ")" + model + R"("})",
                            "test");
}

/// The scene input as the distributed load takes it (what the render job passes).
distributed::ShareSource sourceOf(const render::InputDesc& input) {
  distributed::ShareSource source;
  if (!input.generator.empty()) source.generator = render::generatorOptions(input);
  source.file = input.file;
  return source;
}

class DomainPartition : public ::testing::TestWithParam<int> {};

TEST_P(DomainPartition, TrustedNodesCarryTheSerialGradientAndEveryCellHasOneOwner) {
  const int ranks = GetParam();
  const render::SceneDesc scene = jitteredScene("tensor");
  const mesh::HexMesh whole = gen::generateMesh(render::generatorOptions(scene.input));
  const render::PreparedField serial = render::prepareField(whole, scene, "serial");

  std::atomic<std::uint64_t> owned{0}, trustedChecked{0};
  std::mutex mutex;
  double worstGradient = 0.0;
  parallel::LocalGroup::run(ranks, [&](parallel::Communicator& comm) {
    distributed::LocalDomain domain = distributed::loadDomain(sourceOf(scene.input), render::renderMarginRule(0.0), comm);
    ASSERT_EQ(domain.globalCells, whole.cellCount());
    ASSERT_EQ(domain.mesh.globalNodeIds.size(), domain.mesh.nodeCount());
    EXPECT_EQ(domain.bounds.lower, whole.bounds().lower);
    EXPECT_EQ(domain.bounds.upper, whole.bounds().upper);
    EXPECT_NEAR(domain.defaultStep, mesh::measureCells(whole).defaultStep(), 1e-12 * domain.defaultStep);
    for (std::uint8_t o : domain.ownedCells) owned += o;

    const render::DistributedFieldContext context{&comm, domain.trustedNodes, domain.bounds, domain.defaultStep};
    const render::PreparedField local = render::prepareField(domain.mesh, scene, "rank", &context);
    // Calibration from the trusted nodes of all ranks: the one-process scales exactly.
    EXPECT_EQ(local.orientation.tensor.uRef, serial.orientation.tensor.uRef);
    EXPECT_EQ(local.orientation.tensor.s0, serial.orientation.tensor.s0);
    double worst = 0.0;
    std::uint64_t checked = 0;
    for (std::size_t n = 0; n < domain.mesh.nodeCount(); ++n) {
      const auto global = static_cast<std::size_t>(domain.mesh.globalNodeIds[n]);
      ASSERT_EQ(domain.mesh.points[n], whole.points[global]);
      if (!domain.trustedNodes[n]) continue;
      const Mat3d a = field::gradientAt(local.gradient, n), b = field::gradientAt(serial.gradient, global);
      worst = std::max(worst, (a - b).norm() / std::max(b.norm(), 1e-30));
      ++checked;
    }
    trustedChecked += checked;
    std::lock_guard lock(mutex);
    worstGradient = std::max(worstGradient, worst);
  });
  EXPECT_EQ(owned.load(), whole.cellCount());
  EXPECT_GE(trustedChecked.load(), whole.nodeCount());  // every node is trusted somewhere
  // Only the summation order of the corner contributions differs.
  EXPECT_LE(worstGradient, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Ranks, DomainPartition, ::testing::Values(1, 2, 3, 5, 8),
                         [](const ::testing::TestParamInfo<int>& ranks) { return std::to_string(ranks.param) + "ranks"; });

TEST(DomainPartitionFailure, AMissingFileIsReportedByTheLowestFailingRankOnly) {
  distributed::ShareSource input;
  input.file = "/nonexistent/mesh.vtu";
  std::atomic<int> reported{0};
  try {
    parallel::LocalGroup::run(3, [&](parallel::Communicator& comm) {
      try {
        (void)distributed::loadDomain(input, render::renderMarginRule(0.0), comm);
      } catch (const InputError&) {
        ++reported;
        EXPECT_EQ(comm.rank(), 0);
        throw;
      }
    });
    FAIL() << "expected the group to fail";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/mesh.vtu"), std::string::npos) << e.what();
  }
  EXPECT_EQ(reported.load(), 1);
}

}  // namespace

// The core margin (domain_loading.h: the core cells overlap block B grown by the core margin,
// and exactly their nodes are trusted), with a margin wide enough that a ring of cells lies
// outside B but inside the grown box: those cells' nodes must be trusted too.
namespace {

bool overlaps(const Bounds3f& a, const Bounds3f& b) {
  for (int axis = 0; axis < 3; ++axis)
    if (a.upper[axis] < b.lower[axis] || b.upper[axis] < a.lower[axis]) return false;
  return true;
}

TEST(DomainCoreMargin, TrustedNodesAreTheNodesOfTheCellsWithinTheCoreMarginOfTheBlock) {
  const render::SceneDesc scene = jitteredScene("tensor");
  const auto coreOf = [](const Bounds3f& bounds) { return 0.1 * static_cast<double>((bounds.upper - bounds.lower).maxCoeff()); };
  const distributed::MarginRule rule = [&](const distributed::WholeMeshFacts& facts) {
    const double core = coreOf(facts.bounds);
    return distributed::DomainMargins{core, 2.0 * core, {}};
  };
  std::atomic<std::uint64_t> ringCells{0};
  parallel::LocalGroup::run(2, [&](parallel::Communicator& comm) {
    const distributed::LocalDomain domain = distributed::loadDomain(sourceOf(scene.input), rule, comm);
    const Bounds3f block = domain.decomposition->boxes()[static_cast<std::size_t>(comm.rank())];
    Bounds3f grown = block;
    const auto margin = static_cast<float>(coreOf(domain.bounds));
    grown.lower.array() -= margin;
    grown.upper.array() += margin;
    std::vector<std::uint8_t> expected(domain.mesh.nodeCount(), 0);
    std::uint64_t ring = 0;
    for (const mesh::Hex& cell : domain.mesh.cells) {
      const Bounds3f b = mesh::cellBounds(domain.mesh, cell);
      if (!overlaps(b, grown)) continue;
      if (!overlaps(b, block)) ++ring;
      for (const mesh::NodeId n : cell) expected[n] = 1;
    }
    ringCells += ring;
    EXPECT_EQ(domain.trustedNodes, expected) << "rank " << comm.rank();
  });
  EXPECT_GT(ringCells.load(), 0u);  // the margin reaches cells outside the blocks
}

}  // namespace
