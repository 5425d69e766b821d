#include "vrf/image/ppm.h"

#include <cctype>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"

namespace vrf::image {
namespace {

// Reads the whitespace- and comment-separated numbers of a P6 header.
class HeaderParser {
 public:
  HeaderParser(std::string_view bytes, std::string_view source) : bytes_(bytes), source_(source) {}

  std::int64_t number(std::string_view what) {
    skipSpaceAndComments();
    std::int64_t value = 0;
    std::size_t digits = 0;
    while (position_ < bytes_.size() && std::isdigit(static_cast<unsigned char>(bytes_[position_]))) {
      if (++digits > 9) throwInputError(source_, "header", std::string(what) + " is too large");
      value = value * 10 + (bytes_[position_++] - '0');
    }
    if (digits == 0) throwInputError(source_, "header", "expected " + std::string(what));
    return value;
  }

  // The one whitespace byte that ends the header; the raster starts after it.
  std::size_t rasterStart() {
    if (position_ >= bytes_.size() || !std::isspace(static_cast<unsigned char>(bytes_[position_])))
      throwInputError(source_, "header", "expected one whitespace byte after maxval");
    return position_ + 1;
  }

 private:
  void skipSpaceAndComments() {
    while (position_ < bytes_.size()) {
      if (bytes_[position_] == '#') {
        while (position_ < bytes_.size() && bytes_[position_] != '\n') ++position_;
      } else if (std::isspace(static_cast<unsigned char>(bytes_[position_]))) {
        ++position_;
      } else {
        return;
      }
    }
  }

  std::string_view bytes_;
  std::string_view source_;
  std::size_t position_ = 2;  // after "P6"
};

}  // namespace

std::string encodePpm(const EncodedPreview& preview) {
  const bool wide = preview.bitDepth == 16;
  std::string out = "P6\n" + std::to_string(preview.width) + " " + std::to_string(preview.height) + "\n" +
                    (wide ? "65535" : "255") + "\n";
  const std::size_t stride = static_cast<std::size_t>(preview.channels);
  for (std::size_t p = 0; p * stride < preview.codes.size(); ++p) {
    for (std::size_t c = 0; c < 3; ++c) {
      const std::uint16_t code = preview.codes[p * stride + c];
      if (wide) out.push_back(static_cast<char>(code >> 8));  // big-endian, as Netpbm specifies
      out.push_back(static_cast<char>(code & 0xffu));
    }
  }
  return out;
}

void writePpm(const Image& image, const std::filesystem::path& path, const PreviewOptions& options) {
  PreviewOptions rgb = options;
  rgb.writeAlpha = false;
  const std::string bytes = encodePpm(encodePreview(image, rgb));
  AtomicOutputFile file(path);
  file.write(bytes);
  file.commit();
}

Image decodePpm(std::string_view bytes, std::string_view source) {
  if (!bytes.starts_with("P6")) throwInputError(source, "", "not a binary PPM file (expected P6)");
  HeaderParser header(bytes, source);
  const std::int64_t width = header.number("width");
  const std::int64_t height = header.number("height");
  const std::int64_t maxval = header.number("maxval");
  if (maxval < 1 || maxval > 65535) throwInputError(source, "header", "maxval must be 1..65535");
  requireSaneImageSize(source, width, height, 3);
  const std::size_t start = header.rasterStart();
  const std::size_t bytesPerSample = maxval > 255 ? 2 : 1;
  const std::size_t samples = static_cast<std::size_t>(width * height * 3);
  if (bytes.size() - start < samples * bytesPerSample)
    throwInputError(source, "pixels", "file is truncated: expected " + std::to_string(samples * bytesPerSample) +
                                          " raster bytes, found " + std::to_string(bytes.size() - start));

  Image image(static_cast<int>(width), static_cast<int>(height), {"R", "G", "B"});
  const auto* raster = reinterpret_cast<const unsigned char*>(bytes.data() + start);
  for (std::size_t i = 0; i < samples; ++i) {
    const unsigned char* sample = raster + i * bytesPerSample;
    const unsigned code = bytesPerSample == 1 ? sample[0] : (unsigned{sample[0]} << 8) | sample[1];
    if (code > maxval) throwInputError(source, "pixels", "sample " + std::to_string(code) + " exceeds maxval");
    image.plane(static_cast<int>(i % 3))[i / 3] = static_cast<float>(code) / static_cast<float>(maxval);
  }
  return image;
}

Image readPpm(const std::filesystem::path& path) { return decodePpm(readWholeFile(path), path.string()); }

}  // namespace vrf::image
