#pragma once
// A scene rendered the way `vrf render` renders it (render/render_job.h, to an EXR in a temporary
// folder, read back), for the image-quality tests that compare whole frames.
#include <string>
#include <vector>

#include "vrf/image/image.h"

namespace vrf::test {

/// Renders the scene `text` (read as if from `source`) with `overrides` (`key=value`, as
/// `vrf render --set`) and no PNG, and returns the EXR's image.
image::Image renderSceneText(const std::string& text, const std::string& source,
                             const std::vector<std::string>& overrides);

}  // namespace vrf::test
