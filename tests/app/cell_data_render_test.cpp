// Velocity held as cell data only (finite-volume output): `vrf render` with no --set finds
// OpenFOAM's cell U, converts it to point data with a note on stderr, and renders; scalar mode
// renders a cell-only scalar; `mpirun -np 2` renders what one process does (ghost cells give
// every node all its cells); `vrf info --json` names the array a render would use; a .vtu with
// unrelated Bit and String arrays renders with a note for each.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/run_command.h"
#include "vrf/core/atomic_file.h"
#include "vrf/image/exr.h"

namespace {

namespace fs = std::filesystem;
using vrf::test::runMpi;
using vrf::test::runVrf;

/// As in distributed_render_test: P ranks composite in another order than one process.
constexpr double kCompositingTolerance = 2.5e-7;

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

/// Largest alpha of the image: guards against comparing two empty images.
double maxAlpha(const fs::path& file) {
  const vrf::image::Image x = vrf::image::readExr(file);
  double alpha = 0.0;
  for (int py = 0; py < x.height(); ++py)
    for (int px = 0; px < x.width(); ++px) alpha = std::max(alpha, double(x.at(px, py, 3)));
  return alpha;
}

class CellDataRender : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = vrf::test::makeTempDirectory("cell_data_render");
    // foamToVTK's legacy file without its POINT_DATA section: U and p per cell only.
    const std::string whole =
        vrf::readWholeFile(fs::path(VRF_TEST_SOURCE_DIR) / "data/openfoam/vtk-legacy-ascii/cavity432_0.vtk");
    const std::size_t pointData = whole.find("POINT_DATA");
    ASSERT_NE(pointData, std::string::npos);
    std::ofstream(dir_ / "cells.vtk", std::ios::binary) << whole.substr(0, pointData);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::vector<std::string> render(const fs::path& input, const fs::path& output,
                                         std::vector<std::string> sets = {}) {
    std::vector<std::string> args{"render", "--input", input.string(), "--threads", "1",
                                  "--set", "image.width=40", "--set", "image.height=40",
                                  "--set", "sampling.early_termination=1", "-o", output.string()};
    for (const std::string& s : sets) args.insert(args.end(), {"--set", s});
    return args;
  }

  static inline fs::path dir_;
};

TEST_F(CellDataRender, RendersCellVelocityWithoutConfigurationAndSaysItConverted) {
  const auto result = runVrf(render(dir_ / "cells.vtk", dir_ / "tensor.exr"));
  ASSERT_EQ(result.exitCode, 0) << result.err;
  EXPECT_NE(result.err.find("cells.vtk: note: 'U' is cell data only; converted to point data"), std::string::npos)
      << result.err;
  EXPECT_GT(maxAlpha(dir_ / "tensor.exr"), 0.05);
}

TEST_F(CellDataRender, ScalarModeRendersACellOnlyScalar) {
  const auto result = runVrf(render(dir_ / "cells.vtk", dir_ / "scalar.exr",
                                    {"model=scalar", "transfer_function.array=U", "transfer_function.component=1"}));
  ASSERT_EQ(result.exitCode, 0) << result.err;
  EXPECT_NE(result.err.find("note: 'U' is cell data only"), std::string::npos) << result.err;
  EXPECT_GT(maxAlpha(dir_ / "scalar.exr"), 0.0);
}

TEST_F(CellDataRender, TwoRanksRenderWhatOneProcessDoes) {
  for (const std::string model : {"tensor", "eigen"}) {
    SCOPED_TRACE(model);
    const fs::path serial = dir_ / (model + "_1.exr"), two = dir_ / (model + "_2.exr");
    const auto one = runVrf(render(dir_ / "cells.vtk", serial, {"model=" + model}));
    ASSERT_EQ(one.exitCode, 0) << one.err;
    const auto many = runMpi(2, render(dir_ / "cells.vtk", two, {"model=" + model}));
    ASSERT_EQ(many.exitCode, 0) << many.err << many.out;
    EXPECT_GT(maxAlpha(serial), 0.05);
    EXPECT_LE(maxAbsDifference(two, serial), kCompositingTolerance);
    // The note once, from rank 0.
    const std::string note = "note: 'U' is cell data only";
    const std::size_t first = many.err.find(note);
    EXPECT_NE(first, std::string::npos) << many.err;
    EXPECT_EQ(many.err.find(note, first + 1), std::string::npos) << many.err;
  }
}

TEST_F(CellDataRender, InfoReportsTheVelocityArrayARenderUses) {
  const auto cells = runVrf({"info", "--json", (dir_ / "cells.vtk").string()});
  ASSERT_EQ(cells.exitCode, 0) << cells.err;
  const nlohmann::json a = nlohmann::json::parse(cells.out);
  EXPECT_EQ(a["velocity_array"], (nlohmann::json{{"name", "U"}, {"association", "cell"}}));
  EXPECT_TRUE(a["velocity_array_problem"].is_null());
  const auto both = runVrf(
      {"info", "--json", (fs::path(VRF_TEST_SOURCE_DIR) / "data/openfoam/vtk-legacy-ascii/cavity432_0.vtk").string()});
  ASSERT_EQ(both.exitCode, 0) << both.err;
  EXPECT_EQ(nlohmann::json::parse(both.out)["velocity_array"], (nlohmann::json{{"name", "U"}, {"association", "point"}}));
  // A scene that names an array the mesh lacks: null, and the render's message.
  std::ofstream(dir_ / "scene.json") << R"({"input": {"file": "cells.vtk", "velocity_array": "W"}})";
  const auto named = runVrf({"info", "--json", (dir_ / "cells.vtk").string(), "--scene", (dir_ / "scene.json").string()});
  ASSERT_EQ(named.exitCode, 0) << named.err;
  const nlohmann::json n = nlohmann::json::parse(named.out);
  EXPECT_TRUE(n["velocity_array"].is_null());
  EXPECT_NE(n["velocity_array_problem"].get<std::string>().find("no point or cell array named 'W'"), std::string::npos);
}

TEST_F(CellDataRender, UnrelatedBitAndStringArraysDoNotStopARender) {
  // `vrf generate`'s file with a Bit and a String array added, as VTK writes them.
  const fs::path generated = dir_ / "box.vtu";
  ASSERT_EQ(runVrf({"generate", "abc", "--resolution", "4", "-o", generated.string()}).exitCode, 0);
  std::string xml = vrf::readWholeFile(generated);
  const std::size_t points = xml.find("<PointData");
  ASSERT_NE(points, std::string::npos);
  const std::size_t open = xml.find('>', points) + 1;
  xml.insert(open, "\n<DataArray type=\"Bit\" Name=\"vtkValidPointMask\" format=\"ascii\">1 1 0</DataArray>\n"
                   "<DataArray type=\"String\" Name=\"label\" format=\"ascii\">97 0</DataArray>\n");
  std::ofstream(dir_ / "flags.vtu", std::ios::binary) << xml;
  const auto result = runVrf(render(dir_ / "flags.vtu", dir_ / "flags.exr"));
  ASSERT_EQ(result.exitCode, 0) << result.err;
  EXPECT_NE(result.err.find("note: skipped point array 'vtkValidPointMask' of type Bit"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("note: skipped point array 'label' of type String"), std::string::npos) << result.err;
}

}  // namespace
