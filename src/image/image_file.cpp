#include "vrf/image/image_file.h"

#include <fstream>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/image/png.h"
#include "vrf/image/ppm.h"
#include "vrf/image/tiff.h"

namespace vrf::image {

namespace {

std::string formatOf(std::string_view bytes) {
  if (bytes.starts_with("\x76\x2f\x31\x01")) return "exr";
  if (bytes.starts_with("\x89PNG")) return "png";
  if (hasTiffSignature(bytes)) return "tiff";
  if (bytes.starts_with("P6")) return "ppm";
  return "";
}

}  // namespace

std::string imageFileFormat(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwInputError(path.string(), "", "cannot open");
  char magic[4] = {0, 0, 0, 0};
  in.read(magic, 4);
  return formatOf(std::string_view(magic, static_cast<std::size_t>(in.gcount())));
}

Image readImageFile(const std::filesystem::path& path, ExrAttributes* attributes) {
  const std::string bytes = readWholeFile(path);
  const std::string source = path.string();
  const std::string_view view(bytes);
  if (attributes != nullptr) attributes->clear();
  const std::string format = formatOf(view);
  if (format == "exr") return decodeExr(view, source, attributes);
  if (format == "png") return decodePng(view, source);
  if (format == "tiff") return decodeTiff(view, source);
  if (format == "ppm") return decodePpm(view, source);
  throwInputError(source, "", "unknown image format (expected EXR, PNG, TIFF or binary PPM)");
}

}  // namespace vrf::image
