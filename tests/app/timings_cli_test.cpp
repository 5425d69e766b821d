// `vrf render --timings` (issue 15): `bvh_steps` splits `times.bvh` into the traversal's build
// steps, each present for the traversal that has it and zero for the one that does not.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "support/json_file.h"
#include "support/run_command.h"
#include "support/temp_directory.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;
using test::runVrf;

/// Renders `mesh` with `traversal` and returns the timings.
nlohmann::json timingsOf(const fs::path& dir, const fs::path& mesh, const std::string& traversal) {
  const fs::path json = dir / (traversal + ".json");
  const auto result = runVrf({"render", "--input", mesh.string(), "-o", (dir / (traversal + ".exr")).string(),
                              "--set", "image.width=16", "--set", "image.height=16", "--set", "image.png=false",
                              "--set", "sampling.traversal=" + traversal, "--threads", "2", "--quiet", "--timings",
                              json.string()});
  EXPECT_EQ(result.exitCode, 0) << result.err;
  return test::readJsonFile(json);
}

TEST(TimingsCli, BvhStepsSplitTheTraversalBuild) {
  test::TemporaryDirectory dir("timings-steps");
  const fs::path mesh = dir / "annulus.vtu";
  const auto generated = runVrf({"generate", "wavy-vortex", "--resolution", "4,32,8", "-o", mesh.string()});
  ASSERT_EQ(generated.exitCode, 0) << generated.err;

  const nlohmann::json walk = timingsOf(dir.path(), mesh, "walk");
  const nlohmann::json& steps = walk["bvh_steps"];
  EXPECT_GT(steps["triangle_codes"].get<double>(), 0.0);
  EXPECT_GT(steps["face_topology"].get<double>(), 0.0);
  EXPECT_GT(steps["boundary_bvh"].get<double>(), 0.0);
  EXPECT_EQ(steps["cell_bvh"].get<double>(), 0.0);  // the fallback is built only when a ray needs it
  const double sum = steps["triangle_codes"].get<double>() + steps["face_topology"].get<double>() +
                     steps["boundary_bvh"].get<double>();
  EXPECT_LE(sum, walk["times"]["bvh"].get<double>());  // parts of the phase, timed inside it

  const nlohmann::json all = timingsOf(dir.path(), mesh, "all-hits");
  EXPECT_GT(all["bvh_steps"]["triangle_codes"].get<double>(), 0.0);
  EXPECT_EQ(all["bvh_steps"]["face_topology"].get<double>(), 0.0);
  EXPECT_EQ(all["bvh_steps"]["boundary_bvh"].get<double>(), 0.0);
  EXPECT_GT(all["bvh_steps"]["cell_bvh"].get<double>(), 0.0);
}

}  // namespace
}  // namespace vrf
