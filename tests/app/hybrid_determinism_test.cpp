// Ranks x threads: `mpirun -np 2 vrf render --threads T` for T = 2 and 3 against the one-process,
// one-thread render. Within a rank the image is the same bits for any thread count, so the two
// MPI runs must be bitwise equal to each other; against one process they agree within the
// distributed bound of distributed_render_test.cpp (1e-5: a rank composites its partial rays in
// a different summation order than one process integrating the whole ray).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "support/run_command.h"
#include "vrf/image/exr.h"
#include "vrf/image/image.h"

namespace {

namespace fs = std::filesystem;
using vrf::test::runCommand;
using vrf::test::runVrf;

using vrf::test::runMpi;

std::vector<std::string> renderArguments(const std::string& model, int threads, const fs::path& output) {
  return {"render", std::string(VRF_TEST_SOURCE_DIR) + "/../scenes/taylor-couette-tensor.json", "--quiet",
          "--threads", std::to_string(threads), "--set", "input.resolution=[6,40,10]", "--set", "image.width=64",
          "--set", "image.height=64",
          // Early termination stops a rank's partial ray, not the whole ray: off, as in
          // distributed_render_test.cpp, so that the images agree to round-off.
          "--set", "sampling.early_termination=1", "--set", "model=\"" + model + "\"", "-o", output.string()};
}

double coverage(const vrf::image::Image& x) {
  int covered = 0;
  for (int py = 0; py < x.height(); ++py)
    for (int px = 0; px < x.width(); ++px) covered += x.at(px, py, 3) > 0.05f ? 1 : 0;
  return double(covered) / (double(x.width()) * x.height());
}

TEST(HybridDeterminism, TwoRanksOfSeveralThreadsMatchOneProcessOfOneThread) {
  const fs::path dir = vrf::test::makeTempDirectory("hybrid");
  for (const char* model : {"tensor", "eigen"}) {
    SCOPED_TRACE(model);
    const fs::path serial = dir / (std::string(model) + "_1x1.exr");
    const auto one = runVrf(renderArguments(model, 1, serial));
    ASSERT_EQ(one.exitCode, 0) << one.err;
    const vrf::image::Image reference = vrf::image::readExr(serial);
    EXPECT_GT(coverage(reference), 0.1);
    std::vector<vrf::image::Image> hybrid;
    for (const int threads : {2, 3}) {
      const fs::path out = dir / (std::string(model) + "_2x" + std::to_string(threads) + ".exr");
      const auto many = runMpi(2, renderArguments(model, threads, out));
      ASSERT_EQ(many.exitCode, 0) << many.err << many.out;
      hybrid.push_back(vrf::image::readExr(out));
      EXPECT_LE(vrf::image::maxAbsDifference(hybrid.back(), reference), 1e-5) << "2 ranks x " << threads << " threads";
    }
    EXPECT_TRUE(vrf::image::identical(hybrid[0], hybrid[1])) << vrf::image::firstDifference(hybrid[0], hybrid[1]);
  }
  fs::remove_all(dir);
}

}  // namespace
