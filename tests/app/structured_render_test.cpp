// `vrf render --input` on every structured format gives the image of the same grid as VTK itself
// converts it to a .vtu (vtkAppendFilter, tests/data/real/make_structured_fixtures.py): the
// structured readers must produce the same hexahedra, node data and all.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "support/run_command.h"
#include "support/temp_directory.h"
#include "vrf/image/exr.h"

namespace vrf {
namespace {

const std::filesystem::path kDir = std::filesystem::path(VRF_TEST_SOURCE_DIR) / "data" / "real" / "structured";

image::Image render(const std::filesystem::path& input, const test::TemporaryDirectory& dir, const std::string& name) {
  const std::filesystem::path out = dir / (name + ".exr");
  const test::CommandResult result =
      test::runVrf({"render", "--input", input.string(), "--set", "input.velocity_array=U", "--set", "image.width=48",
                    "--set", "image.height=40", "--set", "image.png=false", "-o", out.string()});
  EXPECT_EQ(result.exitCode, 0) << input << ": " << result.err;
  return image::readExr(out);
}

TEST(StructuredRender, EachFormatRendersAsTheVtuOfTheSameGrid) {
  test::TemporaryDirectory dir("structured-render");
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases{
      {"grid.vtu", {"grid.vts", "grid_pieces.pvts", "grid_legacy_binary.vtk"}},
      {"rect.vtu", {"rect.vtr", "rect_pieces.pvtr", "rect_legacy_ascii.vtk"}},
      {"image.vtu", {"image.vti", "image_pieces.pvti", "image_legacy_binary.vtk"}}};
  for (const auto& [reference, inputs] : cases) {
    const image::Image expected = render(kDir / reference, dir, reference);
    ASSERT_EQ(expected.width(), 48);
    // The grid covers part of the frame: a blank image would make the comparison empty.
    const int alpha = expected.channel("A");
    const auto covered = std::count_if(expected.plane(alpha).begin(), expected.plane(alpha).end(),
                                       [](float a) { return a > 0.01f; });
    EXPECT_GT(covered, 100) << reference;
    for (const std::string& input : inputs) {
      const image::Image actual = render(kDir / input, dir, input);
      ASSERT_EQ(actual.width(), expected.width()) << input;
      ASSERT_EQ(actual.height(), expected.height()) << input;
      float largest = 0.0f;
      for (const char* name : {"R", "G", "B", "A"}) {
        const auto a = actual.plane(actual.channel(name));
        const auto e = expected.plane(expected.channel(name));
        for (std::size_t i = 0; i < a.size(); ++i) largest = std::max(largest, std::abs(a[i] - e[i]));
      }
      // The same hexahedra and node data: equal to float round-off.
      EXPECT_LE(largest, 1e-6f) << input << " against " << reference;
    }
  }
}

}  // namespace
}  // namespace vrf
