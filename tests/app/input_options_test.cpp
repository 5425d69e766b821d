// The input options of the CLI (issue 13): --max-memory (reported by `vrf info`),
// `derive --invalid=warn`, and short, one-line messages for out-of-range counts.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/run_command.h"
#include "vrf/io/vtu_writer.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;
using test::runVrf;

using test::isOneLine;

/// Two unit hexes along x with a velocity field; `nanAt` >= 0 puts a NaN in that node's velocity.
mesh::HexMesh twoHexes(int nanAt = -1) {
  mesh::HexMesh m;
  for (int k = 0; k <= 1; ++k)
    for (int j = 0; j <= 1; ++j)
      for (int i = 0; i <= 2; ++i) m.points.emplace_back(float(i), float(j), float(k));
  const auto id = [](int i, int j, int k) { return static_cast<mesh::NodeId>((k * 2 + j) * 3 + i); };
  for (int i = 0; i < 2; ++i) {
    mesh::Hex h{};
    for (std::size_t c = 0; c < 8; ++c)
      h[c] = id(i + mesh::kHexCorner[c][0], mesh::kHexCorner[c][1], mesh::kHexCorner[c][2]);
    m.cells.push_back(h);
  }
  mesh::DataArray velocity{"velocity", 3, {}, ScalarType::Float32};
  for (const Vec3f& p : m.points) velocity.values.insert(velocity.values.end(), {p.y(), -p.x(), 0.0f});
  if (nanAt >= 0) velocity.values[static_cast<std::size_t>(3 * nanAt)] = std::nanf("");
  m.pointData.add(std::move(velocity));
  return m;
}

TEST(InputOptions, InfoReportsTheMemoryBudget) {
  const fs::path dir = test::makeTempDirectory("budget");
  io::writeVtu(twoHexes(), dir / "m.vtu");
  const auto json = runVrf({"info", "--json", "--max-memory", "3G", (dir / "m.vtu").string()});
  ASSERT_EQ(json.exitCode, 0) << json.err;
  EXPECT_EQ(nlohmann::json::parse(json.out)["memory_budget_bytes"], 3ull << 30);
  const auto text = runVrf({"info", "--max-memory", "512MiB", (dir / "m.vtu").string()});
  ASSERT_EQ(text.exitCode, 0) << text.err;
  EXPECT_NE(text.out.find("memory budget: 512.0 MiB"), std::string::npos) << text.out;
  // A budget below what the file needs is a one-line error with the estimate.
  const auto tight = runVrf({"info", "--max-memory", "1K", (dir / "m.vtu").string()});
  EXPECT_EQ(tight.exitCode, 1);
  EXPECT_TRUE(isOneLine(tight.err)) << tight.err;
  EXPECT_NE(tight.err.find("more than the memory budget of 1.00 KiB"), std::string::npos) << tight.err;
  for (const char* bad : {"0", "12X", "-5", "99999999999T"}) {
    const auto r = runVrf({"info", "--max-memory", bad, (dir / "m.vtu").string()});
    EXPECT_EQ(r.exitCode, 1) << bad;
    EXPECT_EQ(r.err.rfind(std::string("vrf: error: --max-memory: ") + bad + ": ", 0), 0u) << r.err;
  }
  fs::remove_all(dir);
}

TEST(InputOptions, DeriveAcceptsInvalidWarnAsDocumented) {
  const fs::path dir = test::makeTempDirectory("derive_warn");
  io::writeVtu(twoHexes(4), dir / "nan.vtu");
  const auto strict = runVrf({"derive", (dir / "nan.vtu").string(), "-o", (dir / "a.vtu").string()});
  EXPECT_EQ(strict.exitCode, 1);
  EXPECT_TRUE(isOneLine(strict.err)) << strict.err;
  EXPECT_FALSE(fs::exists(dir / "a.vtu"));
  const auto warn = runVrf({"derive", (dir / "nan.vtu").string(), "--invalid=warn", "-o", (dir / "b.vtu").string()});
  EXPECT_EQ(warn.exitCode, 0) << warn.err;
  EXPECT_NE(warn.err.find("warning"), std::string::npos) << warn.err;
  EXPECT_TRUE(fs::exists(dir / "b.vtu"));
  fs::remove_all(dir);
}

TEST(InputOptions, PartitionPieceCountMessageIsShort) {
  const fs::path dir = test::makeTempDirectory("pieces0");
  io::writeVtu(twoHexes(), dir / "m.vtu");
  const auto r = runVrf({"partition", (dir / "m.vtu").string(), "-o", (dir / "p.pvtu").string(), "--pieces", "0"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(isOneLine(r.err)) << r.err;
  EXPECT_LT(r.err.size(), 120u) << r.err;  // was a 309-digit range
  EXPECT_NE(r.err.find("--pieces"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

TEST(InputOptions, CompareRefusesNonFiniteThresholds) {
  for (const char* option : {"--threshold-psnr", "--max-rmse", "--min-ssim", "--pixel-threshold"})
    for (const char* value : {"nan", "inf", "-inf"}) {
      const auto r = runVrf({"compare", "a.png", "b.png", option, value});
      EXPECT_EQ(r.exitCode, 1) << option << " " << value;
      EXPECT_EQ(r.err.rfind(std::string("vrf: error: ") + option + ": must be a finite number", 0), 0u) << r.err;
    }
}

}  // namespace
}  // namespace vrf
