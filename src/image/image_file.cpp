#include "vrf/image/image_file.h"

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/image/png.h"
#include "vrf/image/ppm.h"

namespace vrf::image {

Image readImageFile(const std::filesystem::path& path, ExrAttributes* attributes) {
  const std::string bytes = readWholeFile(path);
  const std::string source = path.string();
  const std::string_view view(bytes);
  if (attributes != nullptr) attributes->clear();
  if (view.starts_with("\x76\x2f\x31\x01")) return decodeExr(view, source, attributes);
  if (view.starts_with("\x89PNG")) return decodePng(view, source);
  if (view.starts_with("P6")) return decodePpm(view, source);
  throwInputError(source, "", "unknown image format (expected EXR, PNG or binary PPM)");
}

}  // namespace vrf::image
