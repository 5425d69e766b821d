// The Exodus II and CGNS files of tests/data/real/ render as the same mesh written by VTK as
// .vtu (box_t0.vtu, make_exodus_cgns_fixtures.py): equal to float round-off. Node and cell order
// differ between the files (Exodus block order, merged CGNS zones), which changes only the
// order of the gradient's sums.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "vrf/accel/cell_traversal.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/render/volume_renderer.h"

namespace vrf::render {
namespace {

const std::filesystem::path kReal = std::filesystem::path(VRF_TEST_SOURCE_DIR) / "data" / "real";

image::Image renderFile(const std::filesystem::path& path, const char* model) {
  const io::LoadedMesh loaded = io::readMesh(path);
  SceneDesc scene = parseScene(
      std::string(R"({"input": {"file": "unused.vtu", "velocity_array": "Velocity"}, "model": ")") + model + "\"}", "test");
  scene.optics.sigma0 = 4.0;
  const auto traversal = accel::makeCellTraversal(loaded.mesh);
  const PreparedField field = prepareField(loaded.mesh, scene, path.string());
  RenderParameters p = resolveParameters(scene, field);
  p.step = 0.02;
  const VolumeRenderer renderer(field, *traversal, p);
  CameraDesc d;
  d.position = {2.6, -3.0, 2.4};
  d.focalPoint = {0.75, 0.69, 0.75};
  d.viewAngle = 40.0;
  FrameStats stats;
  return renderer.render(Camera(d, 64, 56), stats, [](double) {});
}

/// Largest absolute difference over all channels, and the largest alpha of `a`.
std::pair<float, float> compare(const image::Image& a, const image::Image& b) {
  float worst = 0.0f, alpha = 0.0f;
  for (int c = 0; c < a.channelCount(); ++c)
    for (int y = 0; y < a.height(); ++y)
      for (int x = 0; x < a.width(); ++x) worst = std::max(worst, std::abs(a.at(x, y, c) - b.at(x, y, c)));
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) alpha = std::max(alpha, a.at(x, y, a.channel("A")));
  return {worst, alpha};
}

TEST(ExodusCgnsRender, EachFileRendersAsTheSameMeshAsVtu) {
  for (const char* model : {"tensor", "eigen"}) {
    SCOPED_TRACE(model);
    const image::Image reference = renderFile(kReal / "box_t0.vtu", model);
    for (const char* name : {"box.exo", "box.cgns", "box_zones.cgns"}) {
      SCOPED_TRACE(name);
      const image::Image image = renderFile(kReal / name, model);
      ASSERT_EQ(image.width(), reference.width());
      ASSERT_EQ(image.channelNames(), reference.channelNames());
      const auto [worst, alpha] = compare(reference, image);
      EXPECT_GT(alpha, 0.2f) << "the box covers part of the picture";
      // The float32 gradient summed in another order: a few units in the last place.
      EXPECT_LE(worst, 2e-5f);
    }
  }
}

}  // namespace
}  // namespace vrf::render
