// `mpirun -np P vrf render` against the one-process render: the composited image must equal the
// serial one within 1e-5 in float RGBA for P = 1, 2, 3, 4, 5, 8 (oversubscribed here), for the
// tensor and eigen models, perspective and orthographic cameras and an eye inside the mesh;
// partitioned .pvtu input read piece by piece (with and without GlobalNodeIds) renders like the
// single file; a corrupt piece ends every rank with the message printed once.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "support/run_command.h"
#include "vrf/core/atomic_file.h"
#include "vrf/image/exr.h"

namespace {

namespace fs = std::filesystem;
using vrf::test::runCommand;
using vrf::test::runVrf;

/// Largest |a - b| over the R, G, B, A channels of two EXR files of the same size.
double maxAbsDifference(const fs::path& a, const fs::path& b) {
  const vrf::image::Image x = vrf::image::readExr(a), y = vrf::image::readExr(b);
  EXPECT_EQ(x.width(), y.width());
  EXPECT_EQ(x.height(), y.height());
  double worst = 0.0;
  for (int c = 0; c < 4; ++c)
    for (int py = 0; py < x.height(); ++py)
      for (int px = 0; px < x.width(); ++px) {
        const double d = std::abs(double(x.at(px, py, c)) - double(y.at(px, py, c)));
        if (!std::isfinite(d)) return INFINITY;
        worst = std::max(worst, d);
      }
  return worst;
}

/// Fraction of pixels with alpha above 0.05: guards against comparing two empty images.
double coverage(const fs::path& file) {
  const vrf::image::Image x = vrf::image::readExr(file);
  int covered = 0;
  for (int py = 0; py < x.height(); ++py)
    for (int px = 0; px < x.width(); ++px) covered += x.at(px, py, 3) > 0.05f ? 1 : 0;
  return double(covered) / (double(x.width()) * x.height());
}

vrf::test::CommandResult runMpi(int ranks, std::vector<std::string> arguments) {
  // Root on this machine, 2 cores: allow root, oversubscribe, no binding (parallel-notes.md).
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  ::setenv("OMPI_MCA_rmaps_base_oversubscribe", "1", 1);
  ::setenv("OMPI_MCA_hwloc_base_binding_policy", "none", 1);
  std::vector<std::string> command{"-np", std::to_string(ranks), VRF_EXECUTABLE};
  command.insert(command.end(), arguments.begin(), arguments.end());
  return runCommand(VRF_MPIEXEC, command);
}

/// One camera/model configuration of the small Taylor-vortex scene.
struct View {
  std::string name;
  std::vector<std::string> sets;
};

std::vector<std::string> sceneArguments(const View& view, const fs::path& output) {
  std::vector<std::string> args{"render", std::string(VRF_TEST_SOURCE_DIR) + "/../scenes/taylor-couette-tensor.json",
                                "--quiet", "--threads", "1",
                                "--set", "input.resolution=[6,40,10]",
                                "--set", "image.width=48", "--set", "image.height=48",
                                // Early termination stops a rank's partial ray, not the whole ray:
                                // off here, so the images must agree to round-off.
                                "--set", "sampling.early_termination=1"};
  for (const std::string& s : view.sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  args.push_back("-o");
  args.push_back(output.string());
  return args;
}

const std::vector<View>& views() {
  static const std::vector<View> all{
      {"tensor_perspective", {"model=\"tensor\"", "camera.projection=\"perspective\""}},
      {"tensor_orthographic", {"model=\"tensor\"", "camera.projection=\"orthographic\""}},
      {"eigen_perspective", {"model=\"eigen\"", "camera.projection=\"perspective\""}},
      {"eigen_orthographic", {"model=\"eigen\"", "camera.projection=\"orthographic\""}},
      // The eye inside the annulus' bounds (in the inner hole), looking out through the wall.
      {"tensor_eye_inside", {"model=\"tensor\"", "camera.projection=\"perspective\"", "camera.position=[0.2,0.1,0.5]",
                             "camera.focal_point=[0,1,0.5]", "camera.view_up=[0,0,1]", "camera.view_angle=80"}},
      {"eigen_eye_inside", {"model=\"eigen\"", "camera.projection=\"perspective\"", "camera.position=[0.2,0.1,0.5]",
                            "camera.focal_point=[0,1,0.5]", "camera.view_up=[0,0,1]", "camera.view_angle=80"}},
  };
  return all;
}

class DistributedRender : public ::testing::TestWithParam<int> {};

TEST_P(DistributedRender, EqualsOneProcessImage) {
  const int ranks = GetParam();
  const fs::path dir = vrf::test::makeTempDirectory("distributed_" + std::to_string(ranks));
  for (const View& view : views()) {
    SCOPED_TRACE(view.name + ", P = " + std::to_string(ranks));
    const fs::path serial = dir / (view.name + "_serial.exr"), distributed = dir / (view.name + "_mpi.exr");
    const auto one = runVrf(sceneArguments(view, serial));
    ASSERT_EQ(one.exitCode, 0) << one.err;
    const auto many = runMpi(ranks, sceneArguments(view, distributed));
    ASSERT_EQ(many.exitCode, 0) << many.err << many.out;
    EXPECT_GT(coverage(serial), 0.1);
    EXPECT_LE(maxAbsDifference(distributed, serial), 1e-5);
  }
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Ranks, DistributedRender, ::testing::Values(1, 2, 3, 4, 5, 8),
                         [](const ::testing::TestParamInfo<int>& ranks) { return std::to_string(ranks.param) + "ranks"; });

/// A jittered Taylor-vortex mesh as one .vtu, and partitioned into pieces with and without ids.
class PartitionedInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = vrf::test::makeTempDirectory("partitioned");
    ASSERT_EQ(runVrf({"generate", "taylor-vortex", "--resolution", "6,40,10", "--jitter", "0.1", "-o",
                      (dir_ / "tv.vtu").string()})
                  .exitCode,
              0);
    ASSERT_EQ(runVrf({"partition", (dir_ / "tv.vtu").string(), "-o", (dir_ / "ids.pvtu").string(), "--pieces", "5"})
                  .exitCode,
              0);
    ASSERT_EQ(runVrf({"partition", (dir_ / "tv.vtu").string(), "-o", (dir_ / "noids.pvtu").string(), "--pieces", "3",
                      "--no-global-ids"})
                  .exitCode,
              0);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::vector<std::string> renderArguments(const fs::path& input, const fs::path& output,
                                                  const std::string& model, bool earlyTermination = false) {
    std::vector<std::string> args{"render", "--input", input.string(), "--quiet", "--threads", "1",
                                  "--set", "image.width=40", "--set", "image.height=40",
                                  "--set", "model=\"" + model + "\"",
                                  "--set", "camera.projection=\"perspective\"", "-o", output.string()};
    if (!earlyTermination) args.insert(args.end(), {"--set", "sampling.early_termination=1"});
    return args;
  }

  static inline fs::path dir_;
};

TEST_F(PartitionedInput, PiecesRenderLikeTheSingleFileForAnyRankCount) {
  for (const std::string model : {"tensor", "eigen"}) {
    const fs::path reference = dir_ / (model + "_single.exr");
    const auto one = runVrf(renderArguments(dir_ / "tv.vtu", reference, model));
    ASSERT_EQ(one.exitCode, 0) << one.err;
    EXPECT_GT(coverage(reference), 0.1);
    for (const std::string input : {"tv.vtu", "ids.pvtu", "noids.pvtu"}) {
      // One process reading the .pvtu merges the pieces: the same mesh as the single file.
      const fs::path serialPieces = dir_ / (model + "_" + input + "_serial.exr");
      ASSERT_EQ(runVrf(renderArguments(dir_ / input, serialPieces, model)).exitCode, 0);
      EXPECT_LE(maxAbsDifference(serialPieces, reference), 1e-5) << input;
      for (const int ranks : {2, 4}) {
        SCOPED_TRACE(model + " " + input + " P = " + std::to_string(ranks));
        const fs::path out = dir_ / (model + "_" + input + "_" + std::to_string(ranks) + ".exr");
        const auto many = runMpi(ranks, renderArguments(dir_ / input, out, model));
        ASSERT_EQ(many.exitCode, 0) << many.err;
        EXPECT_LE(maxAbsDifference(out, reference), 1e-5);
      }
    }
  }
}

TEST_F(PartitionedInput, CorruptPieceEndsEveryRankWithOneMessage) {
  ASSERT_EQ(runVrf({"partition", (dir_ / "tv.vtu").string(), "-o", (dir_ / "bad.pvtu").string(), "--pieces", "4"}).exitCode, 0);
  {
    // Truncate piece 2 inside its appended data.
    const fs::path piece = dir_ / "bad_2.vtu";
    const std::string bytes = vrf::readWholeFile(piece);
    fs::resize_file(piece, bytes.size() / 2);
  }
  const auto result = runMpi(4, renderArguments(dir_ / "bad.pvtu", dir_ / "bad.exr", "tensor"));
  EXPECT_NE(result.exitCode, 0);
  const std::string all = result.err + result.out;
  std::size_t mentions = 0;
  for (std::size_t at = all.find("bad_2.vtu"); at != std::string::npos; at = all.find("bad_2.vtu", at + 1)) ++mentions;
  EXPECT_EQ(mentions, 1u) << all;
  EXPECT_FALSE(fs::exists(dir_ / "bad.exr"));
}

TEST_F(PartitionedInput, EarlyTerminationDiffersByAtMostTheResidualOpacity) {
  // With the default threshold (0.995) a rank stops its own partial ray only: the distributed
  // image keeps light that one process drops, at most 1 - 0.995 per channel.
  ASSERT_EQ(runVrf(renderArguments(dir_ / "tv.vtu", dir_ / "et_serial.exr", "tensor", true)).exitCode, 0);
  ASSERT_EQ(runMpi(4, renderArguments(dir_ / "tv.vtu", dir_ / "et_mpi.exr", "tensor", true)).exitCode, 0);
  EXPECT_LE(maxAbsDifference(dir_ / "et_mpi.exr", dir_ / "et_serial.exr"), 0.005 + 1e-5);
}

}  // namespace

// The background goes on once, after compositing: premultiplied rank images composite without
// it, rank 0 puts it under the result. A coloured background (the views above use black, where
// applying it twice changes nothing) must come out as in the one-process image, and a pixel no
// ray reaches must be exactly the scene's background colour.
namespace {

TEST(DistributedBackground, AppliedOnceAfterCompositing) {
  const fs::path dir = vrf::test::makeTempDirectory("distributed_background");
  const View view{"background", {"model=\"tensor\"", "camera.projection=\"orthographic\"",
                                 "optics.background=[0.25,0.5,0.75]"}};
  const fs::path serial = dir / "serial.exr", distributed = dir / "mpi.exr";
  const auto one = runVrf(sceneArguments(view, serial));
  ASSERT_EQ(one.exitCode, 0) << one.err;
  const auto many = runMpi(3, sceneArguments(view, distributed));
  ASSERT_EQ(many.exitCode, 0) << many.err << many.out;
  EXPECT_LE(maxAbsDifference(distributed, serial), 1e-5);
  const vrf::image::Image image = vrf::image::readExr(distributed);
  int empty = 0;
  for (int py = 0; py < image.height(); ++py)
    for (int px = 0; px < image.width(); ++px) {
      if (image.at(px, py, 3) != 0.0f) continue;
      ++empty;
      EXPECT_EQ(image.at(px, py, 0), 0.25f);
      EXPECT_EQ(image.at(px, py, 1), 0.5f);
      EXPECT_EQ(image.at(px, py, 2), 0.75f);
    }
  EXPECT_GT(empty, 0) << "no background pixel in view";
  fs::remove_all(dir);
}

}  // namespace
