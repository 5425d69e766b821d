// Per-phase progress (issue 15): on a terminal, each phase of `vrf render` and `vrf prepare`
// gets its own line, redrawn in place and ended with its time; through a pipe, or with --quiet,
// no progress is drawn at all (no carriage returns or escape sequences in the log).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/run_command.h"
#include "support/temp_directory.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;
using test::runVrf;

/// Runs vrf under a pseudo-terminal (util-linux `script`, Essential in Debian): what a user
/// at a terminal sees, with "\r\n" line ends.
test::CommandResult runVrfOnTerminal(const std::string& arguments) {
  return test::runCommand("/usr/bin/script", {"-qec", std::string(VRF_EXECUTABLE) + " " + arguments, "/dev/null"});
}

class PhaseProgressCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto generated = runVrf({"generate", "wavy-vortex", "--resolution", "4,32,8", "-o", mesh_.string()});
    ASSERT_EQ(generated.exitCode, 0) << generated.err;
  }
  test::TemporaryDirectory dir_{"phase-progress"};
  fs::path mesh_ = dir_ / "annulus.vtu";
  std::string renderArguments_ = "render --input " + mesh_.string() + " -o " + (dir_ / "out.exr").string() +
                                 " --set image.width=32 --set image.height=32 --threads 2";
};

/// Whether `log` holds the final line of `phase` ("vrf: <phase> <seconds> s"), drawn over its
/// progress line ("\r\033[K" first): the last drawing of the phase ends the line.
bool hasFinalLine(const std::string& log, const std::string& phase) {
  const std::size_t at = log.rfind("\r\033[Kvrf: " + phase + " ");
  if (at == std::string::npos) return false;
  const std::size_t end = log.find("\r\n", at);
  const std::string line = log.substr(at + 4, end - at - 4);
  // "vrf: <phase> 0.01 s": the phase, a number, " s".
  return end != std::string::npos && line.size() > 2 && line.compare(line.size() - 2, 2, " s") == 0 &&
         line.find('%') == std::string::npos;
}

TEST_F(PhaseProgressCli, EveryPhaseOfARenderHasItsLineOnATerminal) {
  const auto result = runVrfOnTerminal(renderArguments_);
  ASSERT_EQ(result.exitCode, 0) << result.out;
  for (const std::string phase : {"load", "face topology + BVH", "pipeline (gradient)", "render", "write"})
    EXPECT_TRUE(hasFinalLine(result.out, phase)) << phase << " in:\n" << result.out;
}

TEST_F(PhaseProgressCli, EveryPhaseOfPrepareHasItsLineOnATerminal) {
  const auto result = runVrfOnTerminal("prepare " + mesh_.string() + " -o " + (dir_ / "a.vrfcache").string());
  ASSERT_EQ(result.exitCode, 0) << result.out;
  for (const std::string phase : {"load", "gradient", "face topology", "write"})
    EXPECT_TRUE(hasFinalLine(result.out, phase)) << phase << " in:\n" << result.out;
  const auto cached = runVrfOnTerminal("render --input " + (dir_ / "a.vrfcache").string() + " -o " +
                                       (dir_ / "c.exr").string() + " --set image.width=32 --set image.height=32");
  ASSERT_EQ(cached.exitCode, 0) << cached.out;
  EXPECT_TRUE(hasFinalLine(cached.out, "load (prepared cache)")) << cached.out;
}

TEST_F(PhaseProgressCli, NoProgressThroughAPipeOrWhenQuiet) {
  auto result = runVrf({"render", "--input", mesh_.string(), "-o", (dir_ / "p.exr").string(), "--set",
                        "image.width=32", "--set", "image.height=32", "--threads", "2"});
  ASSERT_EQ(result.exitCode, 0) << result.err;
  EXPECT_EQ(result.err.find('\r'), std::string::npos) << result.err;
  EXPECT_EQ(result.err.find('\033'), std::string::npos) << result.err;
  EXPECT_EQ(result.err.rfind("vrf: 1024 cells, 1 frame(s)", 0), 0u) << result.err;  // the summary comes first
  result = runVrfOnTerminal(renderArguments_ + " --quiet");
  ASSERT_EQ(result.exitCode, 0) << result.out;
  EXPECT_EQ(result.out, "");
}

}  // namespace
}  // namespace vrf
