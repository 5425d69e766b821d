// End-to-end tests of the `vrf` executable: exit codes, one-line errors, `vrf info --json`.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "support/run_command.h"
#include "vrf/io/vtu_writer.h"
#include "vrf/mesh/hex_mesh.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;
using test::runVrf;

using test::isOneLine;

TEST(Cli, HelpListsSubcommands) {
  const auto result = runVrf({"--help"});
  EXPECT_EQ(result.exitCode, 0);
  EXPECT_NE(result.out.find("info"), std::string::npos);
  EXPECT_NE(result.out.find("generate"), std::string::npos);
}

TEST(Cli, UsageErrorsExitWithOne) {
  EXPECT_EQ(runVrf({}).exitCode, 1);
  EXPECT_EQ(runVrf({"no-such-command"}).exitCode, 1);
  const auto result = runVrf({"info", "--no-such-flag", "x.vtu"});
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_TRUE(isOneLine(result.err)) << result.err;
}

TEST(Cli, MissingFileIsOneLineError) {
  const auto result = runVrf({"info", "/nonexistent/mesh.vtu"});
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_TRUE(isOneLine(result.err)) << result.err;
  EXPECT_EQ(result.err.rfind("vrf: error: /nonexistent/mesh.vtu: ", 0), 0u) << result.err;
}

TEST(Cli, EveryCorpusFileFailsWithOneLineNamingIt) {
  const fs::path corpus = fs::path(VRF_TEST_SOURCE_DIR) / "corpus";
  int files = 0;
  for (const auto& entry : fs::directory_iterator(corpus)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".vtk" && ext != ".vtu" && ext != ".pvtu") continue;
    // Piece files that a malformed .pvtu points at are not themselves malformed.
    if (entry.path().filename().string().find("_piece") != std::string::npos) continue;
    ++files;
    const auto result = runVrf({"info", entry.path().string()});
    EXPECT_EQ(result.exitCode, 1) << entry.path() << "\n" << result.out << result.err;
    EXPECT_TRUE(isOneLine(result.err)) << entry.path() << ": " << result.err;
    EXPECT_NE(result.err.find(entry.path().filename().string()), std::string::npos)
        << entry.path() << ": " << result.err;
  }
  EXPECT_GE(files, 25);
}

/// A jittered 3x2x2 box with a velocity and a scalar, and ids that force 5.1-style typing.
mesh::HexMesh sampleMesh() {
  mesh::HexMesh m;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-0.1f, 0.1f);
  const int nx = 3, ny = 2, nz = 2;
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) {
        const bool interior = i > 0 && i < nx && j > 0 && j < ny && k > 0 && k < nz;
        m.points.emplace_back(float(i) + (interior ? jitter(rng) : 0.0f), float(j) * 0.5f,
                              float(k) * 0.25f + (interior ? jitter(rng) * 0.25f : 0.0f));
      }
  const auto id = [&](int i, int j, int k) { return static_cast<mesh::NodeId>((k * (ny + 1) + j) * (nx + 1) + i); };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        mesh::Hex h{};
        for (std::size_t c = 0; c < 8; ++c)
          h[c] = id(i + mesh::kHexCorner[c][0], j + mesh::kHexCorner[c][1], k + mesh::kHexCorner[c][2]);
        m.cells.push_back(h);
      }
  mesh::DataArray velocity{"velocity", 3, {}, ScalarType::Float32};
  mesh::DataArray pressure{"pressure", 1, {}, ScalarType::Float32};
  for (const Vec3f& p : m.points) {
    velocity.values.insert(velocity.values.end(), {p.y() - 0.5f * p.z(), -p.x(), 0.125f * p.x() * p.z()});
    pressure.values.push_back(p.squaredNorm());
  }
  m.pointData.add(velocity);
  m.pointData.add(pressure);
  mesh::DataArray material{"material", 1, {}, ScalarType::Float32};
  for (std::size_t c = 0; c < m.cells.size(); ++c) material.values.push_back(float(c % 3));
  m.cellData.add(material);
  return m;
}

/// Writes `m` as a legacy ASCII file; %.9g round-trips float32 exactly.
void writeLegacyAscii(const mesh::HexMesh& m, const fs::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fprintf(f, "# vtk DataFile Version 3.0\nsame mesh\nASCII\nDATASET UNSTRUCTURED_GRID\n");
  std::fprintf(f, "POINTS %zu float\n", m.points.size());
  for (const Vec3f& p : m.points) std::fprintf(f, "%.9g %.9g %.9g\n", double(p.x()), double(p.y()), double(p.z()));
  std::fprintf(f, "CELLS %zu %zu\n", m.cells.size(), m.cells.size() * 9);
  for (const mesh::Hex& h : m.cells) {
    std::fprintf(f, "8");
    for (mesh::NodeId n : h) std::fprintf(f, " %u", n);
    std::fprintf(f, "\n");
  }
  std::fprintf(f, "CELL_TYPES %zu\n", m.cells.size());
  for (std::size_t c = 0; c < m.cells.size(); ++c) std::fprintf(f, "12\n");
  std::fprintf(f, "CELL_DATA %zu\nSCALARS material float 1\nLOOKUP_TABLE default\n", m.cells.size());
  for (float v : m.cellData.find("material")->values) std::fprintf(f, "%.9g\n", double(v));
  std::fprintf(f, "POINT_DATA %zu\nVECTORS velocity float\n", m.points.size());
  const auto& vel = m.pointData.find("velocity")->values;
  for (std::size_t i = 0; i < vel.size(); i += 3)
    std::fprintf(f, "%.9g %.9g %.9g\n", double(vel[i]), double(vel[i + 1]), double(vel[i + 2]));
  std::fprintf(f, "SCALARS pressure float 1\nLOOKUP_TABLE default\n");
  for (float v : m.pointData.find("pressure")->values) std::fprintf(f, "%.9g\n", double(v));
  std::fclose(f);
}

TEST(Cli, InfoJsonAgreesBetweenLegacyAndXmlFilesOfOneMesh) {
  const fs::path dir = test::makeTempDirectory("info");
  const mesh::HexMesh m = sampleMesh();
  writeLegacyAscii(m, dir / "mesh.vtk");
  io::writeVtu(m, dir / "mesh.vtu");
  const auto legacy = runVrf({"info", "--json", (dir / "mesh.vtk").string()});
  const auto xml = runVrf({"info", "--json", (dir / "mesh.vtu").string()});
  ASSERT_EQ(legacy.exitCode, 0) << legacy.err;
  ASSERT_EQ(xml.exitCode, 0) << xml.err;
  nlohmann::json a = nlohmann::json::parse(legacy.out), b = nlohmann::json::parse(xml.out);
  EXPECT_EQ(a["format"], "vtk-legacy-ascii");
  EXPECT_EQ(b["format"], "vtu");
  EXPECT_EQ(a["nodes"], 36);
  EXPECT_EQ(a["cells"], 12);
  EXPECT_EQ(a["cell_types"]["VTK_HEXAHEDRON"], 12);
  for (const char* key : {"nodes", "cells", "cell_types", "bounds", "point_arrays", "cell_arrays", "validation"})
    EXPECT_EQ(a[key], b[key]) << key;
  EXPECT_EQ(a["bounds"]["max"][0], 3.0);
  EXPECT_EQ(a["validation"]["clean"], true);
  // velocity_y = -x spans exactly [-3, 0].
  EXPECT_EQ(a["point_arrays"][0]["name"], "velocity");
  EXPECT_EQ(a["point_arrays"][0]["range"][1], nlohmann::json({-3.0, 0.0}));
  fs::remove_all(dir);
}

TEST(Cli, InfoReportsInvalidCellsAndStrictFails) {
  const fs::path dir = test::makeTempDirectory("invalid");
  mesh::HexMesh m = sampleMesh();
  std::swap(m.cells[5][0], m.cells[5][4]);  // invert one cell
  io::writeVtu(m, dir / "inverted.vtu");
  const auto report = runVrf({"info", "--json", (dir / "inverted.vtu").string()});
  ASSERT_EQ(report.exitCode, 0) << report.err;
  const auto info = nlohmann::json::parse(report.out);
  EXPECT_EQ(info["validation"]["inverted_cells"], 1);
  EXPECT_EQ(info["validation"]["clean"], false);
  const auto strict = runVrf({"info", "--strict", (dir / "inverted.vtu").string()});
  EXPECT_EQ(strict.exitCode, 1);
  EXPECT_NE(strict.err.find("inverted cell"), std::string::npos) << strict.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vrf
