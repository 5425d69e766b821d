#include "support/scene_render.h"

#include <filesystem>

#include "support/temp_directory.h"
#include "vrf/image/exr.h"
#include "vrf/render/render_job.h"

namespace vrf::test {

image::Image renderSceneText(const std::string& text, const std::string& source,
                             const std::vector<std::string>& overrides) {
  namespace fs = std::filesystem;
  const fs::path dir = makeTempDirectory("scene-render");
  const fs::path out = dir / "frame.exr";
  std::vector<std::string> all{"output=\"" + out.string() + "\"", "image.png=false"};
  all.insert(all.end(), overrides.begin(), overrides.end());
  render::SceneDesc scene = render::parseScene(text, source, all);
  render::RenderJobOptions options;
  options.quiet = true;
  render::runRenderJob(scene, options);
  image::Image rendered = image::readExr(out);
  fs::remove_all(dir);
  return rendered;
}

}  // namespace vrf::test
