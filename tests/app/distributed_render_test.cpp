// `mpirun -np P vrf render` against the one-process render: the composited image must equal the
// serial one to a few float ulps in RGBA (kCompositingTolerance) for P = 1, 2, 3, 4, 5, 8 (oversubscribed here), for the
// tensor and eigen models, perspective and orthographic cameras and an eye inside the mesh;
// partitioned .pvtu input read piece by piece (with and without GlobalNodeIds) renders like the
// single file; a corrupt piece ends every rank with the message printed once.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/json_file.h"
#include "support/run_command.h"
#include "vrf/core/atomic_file.h"
#include "vrf/image/exr.h"

namespace {

namespace fs = std::filesystem;

/// Largest |ΔRGBA| allowed between a P-rank and the one-process image. Measured (2026-12-17, every
/// view and P = 2, 3, 4, 5, 8, the .pvtu cases, the timestep frames): at most 5.96e-8 = 2^-24, one
/// float ulp of a channel in [0.5, 1); P = 1 and the .pvtu cases measured 0. A rank composites its
/// partial rays and binary swap adds them in another order than one process's single sum, so
/// float rounding may differ by an ulp or so per compositing step: 4x the measured maximum.
constexpr double kCompositingTolerance = 2.5e-7;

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

using vrf::test::runMpi;

/// The lines of `text` that start with "vrf: error:".
std::vector<std::string> errorLines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.starts_with("vrf: error:")) lines.push_back(line);
  return lines;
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
    EXPECT_LE(maxAbsDifference(distributed, serial), kCompositingTolerance);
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
      EXPECT_LE(maxAbsDifference(serialPieces, reference), kCompositingTolerance) << input;
      for (const int ranks : {2, 4}) {
        SCOPED_TRACE(model + " " + input + " P = " + std::to_string(ranks));
        const fs::path out = dir_ / (model + "_" + input + "_" + std::to_string(ranks) + ".exr");
        const auto many = runMpi(ranks, renderArguments(dir_ / input, out, model));
        ASSERT_EQ(many.exitCode, 0) << many.err;
        EXPECT_LE(maxAbsDifference(out, reference), kCompositingTolerance);
      }
    }
  }
}

TEST_F(PartitionedInput, CorruptPieceOnOneRankEndsEveryRankQuicklyWithOneMessage) {
  ASSERT_EQ(runVrf({"partition", (dir_ / "tv.vtu").string(), "-o", (dir_ / "bad.pvtu").string(), "--pieces", "4"}).exitCode, 0);
  {
    // Truncate piece 3 inside its appended data: with 4 ranks only rank 3 reads it.
    const fs::path piece = dir_ / "bad_3.vtu";
    const std::string bytes = vrf::readWholeFile(piece);
    fs::resize_file(piece, bytes.size() / 2);
  }
  const auto start = std::chrono::steady_clock::now();
  const auto result = runMpi(4, renderArguments(dir_ / "bad.pvtu", dir_ / "bad.exr", "tensor"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_NE(result.exitCode, 0);
  const std::string all = result.err + result.out;
  // The failing rank's message, once (runWithMpi's "vrf: rank R: " form), before MPI_Abort
  // ends the others; no other rank adds one.
  std::size_t mentions = 0;
  for (std::size_t at = all.find("bad_3.vtu"); at != std::string::npos; at = all.find("bad_3.vtu", at + 1)) ++mentions;
  EXPECT_EQ(mentions, 1u) << all;
  std::size_t vrfLines = 0;
  std::istringstream lines(all);
  for (std::string line; std::getline(lines, line);) {
    if (!line.starts_with("vrf: ")) continue;
    ++vrfLines;
    // The one-line form of every error, with the failing rank at the end.
    EXPECT_TRUE(line.starts_with("vrf: error: ")) << line;
    EXPECT_TRUE(line.ends_with(" (rank 3)")) << line;
    EXPECT_NE(line.find("bad_3.vtu"), std::string::npos) << line;
  }
  EXPECT_EQ(vrfLines, 1u) << all;
  EXPECT_FALSE(fs::exists(dir_ / "bad.exr"));
  // Measured 2.1-3.0 s wall for the whole mpirun on 2 loaded cores (start-up included): MPI_Abort
  // from the failing rank, not a timeout, ends the others.
  EXPECT_LT(seconds, 15.0);
}

TEST_F(PartitionedInput, EarlyTerminationDiffersByAtMostTheResidualOpacity) {
  // With the default threshold (0.995) a rank stops its own partial ray only: the distributed
  // image keeps light that one process drops, at most 1 - 0.995 per channel.
  ASSERT_EQ(runVrf(renderArguments(dir_ / "tv.vtu", dir_ / "et_serial.exr", "tensor", true)).exitCode, 0);
  ASSERT_EQ(runMpi(4, renderArguments(dir_ / "tv.vtu", dir_ / "et_mpi.exr", "tensor", true)).exitCode, 0);
  EXPECT_LE(maxAbsDifference(dir_ / "et_mpi.exr", dir_ / "et_serial.exr"), 0.005 + kCompositingTolerance);
}

TEST(DistributedRenderChecks, DepthAndSampleCountChannelsAreRefusedForSeveralRanks) {
  const fs::path dir = vrf::test::makeTempDirectory("distributed_channels");
  for (const std::string key : {"image.depth", "image.sample_count"}) {
    SCOPED_TRACE(key);
    std::vector<std::string> args = sceneArguments(views().front(), dir / "out.exr");
    args.insert(args.end() - 2, {"--set", key + "=true"});
    const auto many = runMpi(2, args);
    EXPECT_EQ(many.exitCode, 1) << many.err;
    const std::vector<std::string> errors = errorLines(many.err + many.out);
    ASSERT_EQ(errors.size(), 1u) << many.err << many.out;
    EXPECT_NE(errors[0].find(": " + key + ": "), std::string::npos) << errors[0];
    EXPECT_NE(errors[0].find("more than one MPI rank"), std::string::npos) << errors[0];
    EXPECT_FALSE(fs::exists(dir / "out.exr"));
    // One rank may: the channel is the one process's.
    const auto one = runMpi(1, args);
    EXPECT_EQ(one.exitCode, 0) << one.err;
    EXPECT_TRUE(fs::exists(dir / "out.exr"));
    fs::remove(dir / "out.exr");
  }
  fs::remove_all(dir);
}

TEST_F(PartitionedInput, TimestepSequenceEqualsOneProcessPerFrameAndBuildsTheTraversalOnce) {
  // Three timesteps on one jittered mesh (same resolution, jitter and seed): the vortices'
  // amplitude changes the velocity only (scaling the speed alone would not change the image).
  std::vector<std::string> steps;
  for (const std::string eps : {"0.3", "0.02"}) {
    const fs::path step = dir_ / ("tv_eps" + eps + ".vtu");
    ASSERT_EQ(runVrf({"generate", "taylor-vortex", "--resolution", "6,40,10", "--jitter", "0.1", "--param",
                      "eps=" + eps, "-o", step.string()})
                  .exitCode,
              0);
    steps.push_back(nlohmann::json(step.string()).dump());  // a JSON string, quoted
  }
  const auto sequenceArguments = [&](const fs::path& output, const fs::path& timings) {
    std::vector<std::string> args = renderArguments(dir_ / "tv.vtu", output, "tensor");
    args.insert(args.end(), {"--set", "input.timesteps=[" + steps[0] + "," + steps[1] + "]", "--timings",
                             timings.string()});
    return args;
  };
  const auto one = runVrf(sequenceArguments(dir_ / "seq_serial.exr", dir_ / "seq_serial.json"));
  ASSERT_EQ(one.exitCode, 0) << one.err;
  const auto many = runMpi(2, sequenceArguments(dir_ / "seq_mpi.exr", dir_ / "seq_mpi.json"));
  ASSERT_EQ(many.exitCode, 0) << many.err;
  for (int frame = 0; frame < 3; ++frame) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    const std::string suffix = "_000" + std::to_string(frame) + ".exr";
    const fs::path serial = dir_ / ("seq_serial" + suffix), distributed = dir_ / ("seq_mpi" + suffix);
    EXPECT_GT(coverage(serial), 0.1);
    EXPECT_LE(maxAbsDifference(distributed, serial), kCompositingTolerance);
    // The frames differ from each other: the sequence really changed the field.
    if (frame > 0) {
      EXPECT_GT(maxAbsDifference(serial, dir_ / "seq_serial_0000.exr"), 1e-3);
    }
  }
  const nlohmann::json timings = vrf::test::readJsonFile(dir_ / "seq_mpi.json");
  EXPECT_EQ(timings["ranks"], 2);
  EXPECT_EQ(timings["frames"], 3);
  EXPECT_EQ(timings["traversal_builds"], 1);
  EXPECT_EQ(vrf::test::readJsonFile(dir_ / "seq_serial.json")["traversal_builds"], 1);
}

TEST_F(PartitionedInput, TimestepWithAnotherMeshIsRefusedOnceLikeInOneProcess) {
  // Another jitter seed moves the interior nodes: the same cells on other points.
  const fs::path moved = dir_ / "tv_seed2.vtu";
  ASSERT_EQ(runVrf({"generate", "taylor-vortex", "--resolution", "6,40,10", "--jitter", "0.1", "--seed", "2", "-o",
                    moved.string()})
                .exitCode,
            0);
  std::vector<std::string> args = renderArguments(dir_ / "tv.vtu", dir_ / "moved.exr", "tensor");
  args.insert(args.end(), {"--set", "input.timesteps=[" + nlohmann::json(moved.string()).dump() + "]"});
  const auto one = runVrf(args);
  EXPECT_EQ(one.exitCode, 1);
  EXPECT_NE(one.err.find("tv_seed2.vtu: mesh: differs from the first timestep's mesh"), std::string::npos) << one.err;
  const auto many = runMpi(2, args);
  EXPECT_NE(many.exitCode, 0);
  const std::string all = many.err + many.out;
  std::size_t mentions = 0;
  for (std::size_t at = all.find("differs from the first"); at != std::string::npos;
       at = all.find("differs from the first", at + 1))
    ++mentions;
  EXPECT_EQ(mentions, 1u) << all;
  EXPECT_NE(all.find("tv_seed2.vtu: mesh: differs from the first timestep's mesh"), std::string::npos) << all;
}

TEST(DistributedRenderMemory, PerRankPeakShrinksWithTheRankCount) {
  const fs::path dir = vrf::test::makeTempDirectory("distributed_memory");
  // The peak of a rank above that of the same job on a tiny mesh (libraries, MPI, thread pool).
  const auto peaks = [&](const std::string& resolution, int ranks) {
    const std::string tag = resolution + "_" + std::to_string(ranks);
    const fs::path mesh = dir / ("m" + resolution + ".vtu"), pieces = dir / ("m" + resolution + ".pvtu");
    if (!fs::exists(pieces)) {
      EXPECT_EQ(runVrf({"generate", "taylor-vortex", "--resolution", resolution, "-o", mesh.string()}).exitCode, 0);
      EXPECT_EQ(runVrf({"partition", mesh.string(), "-o", pieces.string(), "--pieces", "8"}).exitCode, 0);
    }
    const fs::path timings = dir / (tag + ".json");
    const auto result = runMpi(ranks, {"render", "--input", pieces.string(), "--quiet", "--threads", "1", "--set",
                                       "image.width=8", "--set", "image.height=8", "-o", (dir / (tag + ".exr")).string(),
                                       "--timings", timings.string()});
    EXPECT_EQ(result.exitCode, 0) << result.err;
    return vrf::test::readJsonFile(timings)["peak_rss_bytes"].get<std::vector<double>>();
  };
  const std::vector<double> idle1 = peaks("4,20,6", 1), idle4 = peaks("4,20,6", 4);
  const std::vector<double> big1 = peaks("20,200,50", 1), big4 = peaks("20,200,50", 4);
  ASSERT_EQ(big4.size(), 4u);
  const double one = big1[0] - idle1[0];
  const double worst4 = *std::max_element(big4.begin(), big4.end()) - *std::max_element(idle4.begin(), idle4.end());
  // Measured (200k cells, 8 pieces): idle 24.5 MB (P = 1) / 25.0 MB (P = 4), the mesh adds 48.5 MB
  // to the one rank and at most 17.2 MB to any of four (0.355x, against an ideal 0.25x plus the
  // ghost cells and the messages in flight). 0.6x leaves room for allocator and timing noise.
  EXPECT_GT(one, 30e6);  // the mesh, not the libraries, dominates the one-rank peak
  EXPECT_LT(worst4, 0.6 * one);
  fs::remove_all(dir);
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
