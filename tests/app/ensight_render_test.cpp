// `vrf render` of an EnSight Gold case against the render of the same OpenFOAM case exported by
// foamToVTK. foamToEnsight writes the velocity per element only; until vrf renders cell data, the
// test adds the foamToVTK point velocity to a copy of the case as a `vector per node` variable
// (C Binary, in the geometry's node order, matched by exact coordinates), so both renders get the
// same field on the same mesh: the images must agree to float round-off. The case has three
// time steps, so the render is a sequence; its first frame is the one foamToVTK's step 0 gives.

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>

#include "support/file_text.h"
#include "support/run_command.h"
#include "support/temp_directory.h"
#include "vrf/image/exr.h"
#include "vrf/io/ensight_reader.h"
#include "vrf/io/mesh_reader.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;
using test::runVrf;

const fs::path kFoam = fs::path(VRF_TEST_SOURCE_DIR) / "data" / "openfoam";

void appendRecord(std::string& bytes, std::string_view text) {
  std::string record(text);
  record.resize(80, '\0');
  bytes += record;
}

void appendWord(std::string& bytes, std::uint32_t word) {
  for (int b = 0; b < 4; ++b) bytes += static_cast<char>((word >> (8 * b)) & 0xffu);
}

TEST(EnsightRender, CaseRendersLikeTheFoamToVtkExportOfTheSameCase) {
  test::TemporaryDirectory dir("ensight-render");
  const fs::path caseDir = dir / "ensight";
  fs::copy(kFoam / "ensight", caseDir, fs::copy_options::recursive);
  const fs::path vtk = kFoam / "vtk-legacy-ascii" / "cavity432_0.vtk";

  // foamToVTK's point U, in the order of the EnSight geometry's part 1 nodes.
  const mesh::HexMesh vtkMesh = io::readMesh(vtk).mesh;
  const mesh::HexMesh ensightMesh = io::readEnsight(caseDir / "cavity432.case").mesh;
  ASSERT_EQ(ensightMesh.nodeCount(), vtkMesh.nodeCount());
  std::map<std::tuple<float, float, float>, std::size_t> vtkNode;
  for (std::size_t n = 0; n < vtkMesh.nodeCount(); ++n)
    vtkNode[{vtkMesh.points[n].x(), vtkMesh.points[n].y(), vtkMesh.points[n].z()}] = n;
  const mesh::DataArray& u = *vtkMesh.pointData.find("U");
  std::string bytes;
  appendRecord(bytes, "foamToVTK point U");
  appendRecord(bytes, "part");
  appendWord(bytes, 1);
  appendRecord(bytes, "coordinates");
  for (int a = 0; a < 3; ++a)
    for (const Vec3f& x : ensightMesh.points) {
      const auto match = vtkNode.find({x.x(), x.y(), x.z()});
      ASSERT_NE(match, vtkNode.end()) << "node (" << x.transpose() << ") is not in the VTK export";
      appendWord(bytes, std::bit_cast<std::uint32_t>(u.at(match->second, a)));
    }
  std::ofstream(caseDir / "Unode", std::ios::binary) << bytes;
  std::string caseText = test::readFileText(caseDir / "cavity432.case");
  const std::size_t variables = caseText.find("VARIABLE\n");
  ASSERT_NE(variables, std::string::npos);
  caseText.insert(variables + 9, "vector per node:   Unode  Unode\n");
  std::ofstream(caseDir / "cavity432.case") << caseText;

  const std::vector<std::string> common{"--set", "image.width=64", "--set", "image.height=48", "--quiet"};
  auto args = [&](const fs::path& input, const char* velocity, const fs::path& out) {
    std::vector<std::string> a{"render", "--input", input.string(), "--set", std::string("input.velocity_array=") + velocity,
                               "-o", out.string()};
    a.insert(a.end(), common.begin(), common.end());
    return a;
  };
  const auto ensight = runVrf(args(caseDir / "cavity432.case", "Unode", dir / "ensight.exr"));
  ASSERT_EQ(ensight.exitCode, 0) << ensight.err;
  EXPECT_EQ(ensight.err, "");  // --quiet: not even the note on the skipped wall part
  const auto reference = runVrf(args(vtk, "U", dir / "vtk.exr"));
  ASSERT_EQ(reference.exitCode, 0) << reference.err;

  const auto compared =
      runVrf({"compare", (dir / "ensight_0000.exr").string(), (dir / "vtk.exr").string(), "--space", "linear", "--json"});
  ASSERT_EQ(compared.exitCode, 0) << compared.err;
  const nlohmann::json metrics = nlohmann::json::parse(compared.out);
  // The same mesh and field, so the same image up to the order of float sums.
  EXPECT_LE(metrics.at("max_abs_difference").get<double>(), 1e-5) << compared.out;
  // ... and not two empty frames: the box covers the middle of the automatic view.
  const image::Image frame = image::readExr(dir / "ensight_0000.exr");
  EXPECT_TRUE(std::filesystem::exists(dir / "ensight_0002.exr"));
  EXPECT_GT(frame.at(frame.width() / 2, frame.height() / 2, 3), 0.1f);

  // The notes reach stderr without --quiet.
  const auto loud = runVrf({"render", "--input", (caseDir / "cavity432.case").string(), "--set",
                            "input.velocity_array=Unode", "--set", "image.width=16", "--set", "image.height=16", "-o",
                            (dir / "loud.exr").string()});
  ASSERT_EQ(loud.exitCode, 0) << loud.err;
  EXPECT_NE(loud.err.find("part 2 \"walls\": skipped, it has no 3-D elements (52 quad4"), std::string::npos) << loud.err;
}

}  // namespace
}  // namespace vrf
