// README claims about sizes, checked against numbers computed here: `vrf info`'s memory_bytes and
// bytes_per_cell, the 2^32 − 2 node/cell limit of the readers (fail fast, documented message, no
// allocation), and `vrf generate` streaming a mesh larger than the memory it uses.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/file_text.h"
#include "support/run_command.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;

/// What a child run of vrf did: its exit code, its stderr, its peak resident memory and time.
struct MeasuredRun {
  int exitCode = -1;
  std::string err;
  long maxResidentKb = 0;
  double seconds = 0.0;
};

/// Runs vrf with `arguments` under an address-space limit (so an attempt to allocate a huge
/// array fails in the child instead of succeeding lazily) and measures it with wait4's rusage.
MeasuredRun runVrfMeasured(const std::vector<std::string>& arguments, std::uint64_t addressSpaceBytes) {
  const fs::path dir = test::makeTempDirectory("measured");
  const std::string errPath = (dir / "err").string();
  const std::string program = VRF_EXECUTABLE;
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const rlimit limit{addressSpaceBytes, addressSpaceBytes};
    ::setrlimit(RLIMIT_AS, &limit);
    const int err = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int null = ::open("/dev/null", O_RDWR);
    if (err < 0 || null < 0) ::_exit(127);
    ::dup2(null, 0);
    ::dup2(null, 1);
    ::dup2(err, 2);
    std::vector<char*> argv{const_cast<char*>(program.c_str())};
    for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  ::wait4(pid, &status, 0, &usage);
  MeasuredRun run;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  run.maxResidentKb = usage.ru_maxrss;
  run.err = test::readFileText(errPath);
  fs::remove_all(dir);
  return run;
}

constexpr std::uint64_t kGiB = 1ull << 30;

TEST(InfoClaims, MemoryBytesIsTheSumOfTheArraysVrfHolds) {
  // README "Mesh model": a node costs 12 B of coordinates, a hex 32 B of connectivity, a field
  // 4 B per component and tuple (vrf holds float32 whatever the file stored).
  const fs::path dir = test::makeTempDirectory("info-memory");
  for (const char* precision : {"float32", "float64"}) {
    SCOPED_TRACE(precision);
    const std::string file = (dir / (std::string(precision) + ".vtu")).string();
    ASSERT_EQ(test::runVrf({"generate", "abc", "--resolution", "5,4,3", "--gradient", "--precision", precision,
                            "-o", file}).exitCode, 0);
    const test::CommandResult info = test::runVrf({"info", "--json", file});
    ASSERT_EQ(info.exitCode, 0) << info.err;
    const nlohmann::json j = nlohmann::json::parse(info.out);
    const std::uint64_t nodes = 6 * 5 * 4, cells = 5 * 4 * 3;
    ASSERT_EQ(j["nodes"].get<std::uint64_t>(), nodes);
    ASSERT_EQ(j["cells"].get<std::uint64_t>(), cells);
    const std::uint64_t expected = 12 * nodes + 32 * cells + 4 * (3 + 9) * nodes;  // velocity + gradient
    EXPECT_EQ(j["memory_bytes"].get<std::uint64_t>(), expected);
    EXPECT_DOUBLE_EQ(j["bytes_per_cell"].get<double>(), double(expected) / double(cells));
  }
  fs::remove_all(dir);
}

std::string vtuDeclaring(std::uint64_t points, std::uint64_t cells) {
  return R"(<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" header_type="UInt64">
<UnstructuredGrid><Piece NumberOfPoints=")" +
         std::to_string(points) + R"(" NumberOfCells=")" + std::to_string(cells) + R"(">
<Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">0 0 0</DataArray></Points>
</Piece></UnstructuredGrid></VTKFile>
)";
}

TEST(InfoClaims, VtuPastThe32BitLimitFailsFastWithTheDocumentedMessage) {
  const fs::path dir = test::makeTempDirectory("info-limit");
  const std::uint64_t limit = (1ull << 32) - 2;  // README: at most 2^32 − 2 nodes and cells
  struct Case {
    std::uint64_t points, cells;
    std::string message;
  };
  const std::string tail = " exceeds the 32-bit limit of 4294967294; split the mesh into pieces (.pvtu)\n";
  for (const Case& c : {Case{limit + 1, 1, "Piece (line 3): NumberOfPoints 4294967295" + tail},
                        Case{1, limit + 1, "Piece (line 3): NumberOfCells 4294967295" + tail}}) {
    const fs::path file = dir / "big.vtu";
    std::ofstream(file) << vtuDeclaring(c.points, c.cells);
    // 1 GiB of address space: reserving 12 B x 2^32 points (48 GiB) would fail, not pass lazily.
    const MeasuredRun run = runVrfMeasured({"info", file.string()}, kGiB);
    EXPECT_EQ(run.exitCode, 1);
    EXPECT_EQ(run.err, "vrf: error: " + file.string() + ": " + c.message);
    EXPECT_LT(run.maxResidentKb, 64 * 1024);
    EXPECT_LT(run.seconds, 5.0);
  }
  // At the limit the limit check passes and the reader goes on to find the real problem.
  const fs::path file = dir / "at_limit.vtu";
  std::ofstream(file) << vtuDeclaring(limit, 1);
  const MeasuredRun run = runVrfMeasured({"info", file.string()}, kGiB);
  EXPECT_EQ(run.exitCode, 1);
  EXPECT_EQ(run.err.find("32-bit limit"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("expected 12884901882"), std::string::npos) << run.err;
  fs::remove_all(dir);
}

// A binary legacy file whose POINTS count is past the limit and whose bytes are all there (a
// sparse file): the reader checks the count its head declares before reading the file, instead
// of failing in the allocator ("vrf: internal error: out of memory", exit 2).
TEST(InfoClaims, LegacyPastThe32BitLimitFailsWithTheDocumentedMessage) {
  const fs::path dir = test::makeTempDirectory("info-legacy-limit");
  const fs::path file = dir / "big.vtk";
  const std::uint64_t points = 1ull << 32;
  std::ofstream(file, std::ios::binary) << "# vtk DataFile Version 3.0\nbig\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS "
                                        << points << " float\n";
  fs::resize_file(file, 12 * points + 4096);  // sparse: no disk used
  const MeasuredRun run = runVrfMeasured({"info", file.string()}, kGiB);
  EXPECT_EQ(run.exitCode, 1);
  EXPECT_NE(run.err.find("exceed the 32-bit limit of 4294967294"), std::string::npos) << run.err;
  EXPECT_LT(run.seconds, 5.0);
  fs::remove_all(dir);
}

TEST(InfoClaims, GenerateStreamsAMeshLargerThanTheMemoryItUses) {
  // README "Input formats": `vrf generate` streams. 176^3 cells of the ABC box would take
  // 12 + 12 B per node and 32 B per cell in memory: 306 MB plus the velocity, 372 MB.
  const fs::path dir = test::makeTempDirectory("generate-stream");
  const fs::path file = dir / "big.vtu";
  const std::uint64_t n = 176, nodes = (n + 1) * (n + 1) * (n + 1), cells = n * n * n;
  const std::uint64_t inMemory = 24 * nodes + 32 * cells;
  const MeasuredRun run = runVrfMeasured({"generate", "abc", "--resolution", "176,176,176", "--no-compress", "-o",
                                          file.string()}, 4 * kGiB);
  ASSERT_EQ(run.exitCode, 0) << run.err;
  // Uncompressed, the file holds at least what memory would: every array in full.
  EXPECT_GE(fs::file_size(file), inMemory);
  // Measured here: 16.7 MB peak resident. The bound is a tenth of the mesh, far below holding it.
  EXPECT_LT(static_cast<std::uint64_t>(run.maxResidentKb) * 1024, inMemory / 10)
      << run.maxResidentKb << " KB peak for a " << inMemory / 1000000 << " MB mesh";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vrf
