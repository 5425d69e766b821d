// The CLI against hostile input under a watchdog: every file of tests/corpus/, generated memory
// and work bombs, hostile .pvtu files and scenes. Each case runs in a child limited to 500 MB of
// address space (RLIMIT_AS) and 10 s (SIGALRM; RLIMIT_CPU as a backstop) and must end with exit
// 1, exactly one "vrf: error: " line on stderr and no file left in its output folder.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/run_command.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;

constexpr rlim_t kAddressSpaceBytes = rlim_t{500} << 20;
constexpr unsigned kWatchdogSeconds = 10;

struct Outcome {
  int exitCode = -1;  ///< Exit status, or 128 + signal.
  std::string err;
  double seconds = 0.0;
};

/// Runs vrf with `arguments` in `workDir` under the limits; stderr captured through a file.
Outcome runGuarded(const std::vector<std::string>& arguments, const fs::path& workDir) {
  const fs::path errPath = workDir.parent_path() / (workDir.filename().string() + ".stderr");
  const auto start = std::chrono::steady_clock::now();
  const pid_t child = ::fork();
  if (child == 0) {
    const rlimit memory{kAddressSpaceBytes, kAddressSpaceBytes};
    ::setrlimit(RLIMIT_AS, &memory);
    const rlimit cpu{kWatchdogSeconds + 2, kWatchdogSeconds + 2};
    ::setrlimit(RLIMIT_CPU, &cpu);
    ::alarm(kWatchdogSeconds);  // SIGALRM survives exec and ends a blocked read too
    if (::chdir(workDir.c_str()) != 0) ::_exit(120);
    const int fd = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) ::_exit(121);
    ::dup2(fd, 2);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    std::vector<std::string> args{VRF_EXECUTABLE};
    args.insert(args.end(), arguments.begin(), arguments.end());
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(122);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  Outcome outcome;
  outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  outcome.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (std::FILE* in = std::fopen(errPath.c_str(), "rb")) {
    char buffer[4096];
    for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, in)) > 0;) outcome.err.append(buffer, n);
    std::fclose(in);
  }
  fs::remove(errPath);
  return outcome;
}

class HostileInput : public ::testing::Test {
 protected:
  void SetUp() override { root_ = test::makeTempDirectory("hostile"); }
  void TearDown() override { fs::remove_all(root_); }

  /// A fresh empty folder for one case's outputs (the child's working directory).
  fs::path caseDir(const std::string& name) {
    const fs::path dir = root_ / ("case_" + name);
    fs::create_directories(dir);
    return dir;
  }

  /// Runs one case and checks the contract; `expected` must appear in the message.
  void expectRejected(const std::string& name, const std::vector<std::string>& arguments,
                      const std::string& expected = "") {
    SCOPED_TRACE(name);
    const fs::path dir = caseDir(name);
    const Outcome outcome = runGuarded(arguments, dir);
    EXPECT_EQ(outcome.exitCode, 1) << outcome.err;
    EXPECT_LT(outcome.seconds, kWatchdogSeconds);
    EXPECT_EQ(outcome.err.rfind("vrf: error: ", 0), 0u) << outcome.err;
    EXPECT_EQ(std::count(outcome.err.begin(), outcome.err.end(), '\n'), 1) << outcome.err;
    if (!expected.empty()) {
      EXPECT_NE(outcome.err.find(expected), std::string::npos) << outcome.err;
    }
    EXPECT_TRUE(fs::is_empty(dir)) << "files left behind in " << dir;
    fs::remove_all(dir);
  }

  fs::path write(const std::string& name, const std::string& bytes) {
    const fs::path path = root_ / name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }

  /// A small valid mesh (4 x 8 x 4 Taylor-vortex hexes) for the scene cases.
  fs::path smallMesh() {
    const fs::path path = root_ / "small.vtu";
    if (!fs::exists(path)) {
      const auto result = test::runVrf({"generate", "taylor-vortex", "--resolution", "4,8,4", "-o", path.string()});
      EXPECT_EQ(result.exitCode, 0) << result.err;
    }
    return path;
  }

  fs::path root_;
};

TEST_F(HostileInput, EveryCorpusFileIsOneLineErrorWithinLimits) {
  const fs::path corpus = fs::path(VRF_TEST_SOURCE_DIR) / "corpus";
  int cases = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(corpus)) {
    // The .tsv lists hold the expected messages; vtu_pieces/ holds pieces that .pvtu cases name.
    if (!entry.is_regular_file() || entry.path().extension() == ".tsv") continue;
    for (const char* command : {"info", "derive", "partition"}) {
      std::vector<std::string> args{command, entry.path().string()};
      if (std::string(command) != "info") args.insert(args.end(), {"-o", "out.vtu"});
      if (std::string(command) == "partition") args.back() = "out.pvtu";
      expectRejected(entry.path().filename().string() + "_" + command, args);
    }
    expectRejected(entry.path().filename().string() + "_render",
                   {"render", "--input", entry.path().string(), "--threads", "1", "--set", "image.width=32", "--set",
                    "image.height=32", "-o", "out.exr"});
    ++cases;
  }
  EXPECT_GE(cases, 50);  // the corpus as committed: 29 legacy files, 24 XML files
}

/// Appended raw data of one Float32 Points array in `blocks` zlib blocks of `blockBytes` zeros:
/// one compressed block repeated, so the file stays small while it claims blocks * blockBytes.
std::string zlibBombVtu(std::uint64_t points, std::uint64_t blockBytes) {
  const std::uint64_t total = points * 12;
  const std::uint64_t blocks = (total + blockBytes - 1) / blockBytes;
  const std::uint64_t last = total - (blocks - 1) * blockBytes;
  std::vector<unsigned char> zeros(static_cast<std::size_t>(blockBytes), 0);
  uLongf size = compressBound(static_cast<uLong>(blockBytes));
  std::vector<unsigned char> packed(size);
  EXPECT_EQ(compress2(packed.data(), &size, zeros.data(), static_cast<uLong>(blockBytes), 9), Z_OK);
  packed.resize(size);
  std::string header;
  const auto word = [&](std::uint64_t v) { header.append(reinterpret_cast<const char*>(&v), 8); };
  word(blocks);
  word(blockBytes);
  word(last == blockBytes ? 0 : last);
  for (std::uint64_t b = 0; b < blocks; ++b) word(size);  // the last block inflates short: never reached
  std::string text = "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
                     "header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"" +
                     std::to_string(points) +
                     "\" NumberOfCells=\"0\">\n<Points>\n<DataArray type=\"Float32\" Name=\"Points\" NumberOfComponents=\"3\" "
                     "format=\"appended\" offset=\"0\"/>\n</Points>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_";
  text += header;
  for (std::uint64_t b = 0; b < blocks; ++b) text.append(reinterpret_cast<const char*>(packed.data()), packed.size());
  text += "\n</AppendedData>\n</VTKFile>\n";
  return text;
}

TEST_F(HostileInput, ZlibBombFailsEarlyWithTheEstimate) {
  // 100 M points claimed (1.2 GB of coordinates) in about 1.2 MB: before the memory budget this
  // allocated past the 500 MB limit and ended as an internal error (exit 2).
  const fs::path bomb = write("bomb.vtu", zlibBombVtu(100'000'000, 1u << 20));
  ASSERT_LT(fs::file_size(bomb), 4u << 20);
  expectRejected("zlib_bomb_info", {"info", bomb.string()}, "memory budget");
  expectRejected("zlib_bomb_explicit_budget", {"info", bomb.string(), "--max-memory", "64M"}, "64.0 MiB");
  expectRejected("zlib_bomb_render", {"render", "--input", bomb.string(), "-o", "out.exr"}, "memory budget");
}

TEST_F(HostileInput, DuplicatedHexIsRejectedQuickly) {
  // One hex repeated 32,000 times: face matching was quadratic (104 s) before the error.
  std::string vtk = "# vtk DataFile Version 3.0\ndup\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 float\n"
                    "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\n";
  constexpr int kCopies = 32000;
  vtk += "CELLS " + std::to_string(kCopies) + " " + std::to_string(kCopies * 9) + "\n";
  for (int i = 0; i < kCopies; ++i) vtk += "8 0 1 2 3 4 5 6 7\n";
  vtk += "CELL_TYPES " + std::to_string(kCopies) + "\n";
  for (int i = 0; i < kCopies; ++i) vtk += "12\n";
  const fs::path mesh = write("dup.vtk", vtk);
  expectRejected("duplicate_hex_render",
                 {"render", "--input", mesh.string(), "--threads", "1", "--set", "image.width=32", "--set",
                  "image.height=32", "--invalid=warn", "-o", "out.exr"},
                 "face shared by more than two cells");
}

TEST_F(HostileInput, HostilePvtuFiles) {
  const fs::path piece = smallMesh();
  std::string repeated = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\">\n<PUnstructuredGrid>\n";
  for (int i = 0; i < 100000; ++i) repeated += "<Piece Source=\"small.vtu\"/>\n";
  repeated += "</PUnstructuredGrid>\n</VTKFile>\n";
  expectRejected("pvtu_same_piece_100000", {"info", write("repeat.pvtu", repeated).string()}, "piece 0");
  const auto single = [&](const std::string& source) {
    return "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\">\n<PUnstructuredGrid>\n"
           "<Piece Source=\"" + source + "\"/>\n</PUnstructuredGrid>\n</VTKFile>\n";
  };
  expectRejected("pvtu_absolute_piece", {"info", write("abs.pvtu", single("/etc/passwd")).string()},
                 "leaves the folder");
  expectRejected("pvtu_climbing_piece", {"info", write("up.pvtu", single("../../../../etc/passwd")).string()},
                 "leaves the folder");
  // Followed when allowed, and then a corrupt piece names both the .pvtu and the piece.
  expectRejected("pvtu_outside_allowed", {"info", write("abs2.pvtu", single("/etc/passwd")).string(), "--allow-outside-pieces"},
                 "abs2.pvtu: piece 0: /etc/passwd: ");
}

TEST_F(HostileInput, FifoInputsAreRefusedNotBlocking) {
  const fs::path fifo = root_ / "fifo.vtu";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expectRejected("fifo_input", {"info", fifo.string()}, "not a regular file");
  const fs::path fifoScene = root_ / "scene.json";
  ASSERT_EQ(::mkfifo(fifoScene.c_str(), 0600), 0);
  expectRejected("fifo_scene", {"render", fifoScene.string(), "-o", "out.exr"}, "not a regular file");
  const fs::path fifoPiece = root_ / "fifo_piece.vtu";
  ASSERT_EQ(::mkfifo(fifoPiece.c_str(), 0600), 0);
  const std::string pvtu = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\">\n<PUnstructuredGrid>\n"
                           "<Piece Source=\"fifo_piece.vtu\"/>\n</PUnstructuredGrid>\n</VTKFile>\n";
  expectRejected("fifo_piece", {"info", write("fifo.pvtu", pvtu).string()}, "not a regular file");
}

TEST_F(HostileInput, HostileScenesAndOptions) {
  const std::string mesh = smallMesh().string();
  const std::vector<std::string> r{"--threads", "1", "--set", "image.width=32", "--set", "image.height=32"};
  auto render = [&](std::vector<std::string> extra) {
    std::vector<std::string> args{"render", "--input", mesh};
    args.insert(args.end(), r.begin(), r.end());
    args.insert(args.end(), extra.begin(), extra.end());
    args.insert(args.end(), {"-o", "out.exr"});
    return args;
  };
  expectRejected("step_1e-30", render({"--set", "sampling.step=1e-30"}), "scene: sampling.step: ");
  expectRejected("step_1e-6", render({"--set", "sampling.step=1e-6"}), "scene: sampling.step: ");
  expectRejected("max_memory_zero", render({"--max-memory", "0"}), "--max-memory");
  expectRejected("compare_nan", {"compare", mesh, mesh, "--threshold-psnr", "nan"}, "finite");
  expectRejected("partition_zero_pieces", {"partition", mesh, "-o", "out.pvtu", "--pieces", "0"}, "--pieces");
}

}  // namespace
}  // namespace vrf
