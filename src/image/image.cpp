#include "vrf/image/image.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <sstream>

#include "vrf/core/error.h"

namespace vrf::image {
namespace {

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

double sampleDifference(float a, float b) {
  if (std::isnan(a) || std::isnan(b))
    return std::isnan(a) && std::isnan(b) ? 0.0 : std::numeric_limits<double>::infinity();
  if (a == b) return 0.0;  // also equal infinities, whose difference would be NaN
  return std::abs(static_cast<double>(a) - static_cast<double>(b));
}

std::set<std::string> nameSet(const Image& image) {
  return {image.channelNames().begin(), image.channelNames().end()};
}

bool sameShape(const Image& a, const Image& b) {
  return a.width() == b.width() && a.height() == b.height() && nameSet(a) == nameSet(b);
}

}  // namespace

Image::Image(int width, int height, std::vector<std::string> channels)
    : width_(width), height_(height), names_(std::move(channels)) {
  if (width < 0 || height < 0) throw InternalError("Image: negative size");
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i].empty()) throw InternalError("Image: empty channel name");
    if (std::find(names_.begin(), names_.begin() + static_cast<std::ptrdiff_t>(i), names_[i]) !=
        names_.begin() + static_cast<std::ptrdiff_t>(i))
      throw InternalError("Image: duplicate channel name '" + names_[i] + "'");
  }
  planes_.assign(names_.size(), std::vector<float>(pixelCount(), 0.0f));
}

int Image::findChannel(std::string_view name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  return it == names_.end() ? -1 : static_cast<int>(it - names_.begin());
}

int Image::channel(std::string_view name) const {
  const int c = findChannel(name);
  if (c < 0) throw InternalError("Image: no channel '" + std::string(name) + "'");
  return c;
}

int Image::addChannel(std::string name, float value) {
  if (const int existing = findChannel(name); existing >= 0) return existing;
  if (name.empty()) throw InternalError("Image: empty channel name");
  names_.push_back(std::move(name));
  planes_.emplace_back(pixelCount(), value);
  return channelCount() - 1;
}

void Image::fill(float value) {
  for (auto& plane : planes_) std::fill(plane.begin(), plane.end(), value);
}

void Image::fill(int c, float value) { std::fill(planes_[index(c)].begin(), planes_[index(c)].end(), value); }

bool identical(const Image& a, const Image& b) { return firstDifference(a, b).empty(); }

double maxAbsDifference(const Image& a, const Image& b) {
  if (!sameShape(a, b)) return std::numeric_limits<double>::infinity();
  double worst = 0.0;
  for (int c = 0; c < a.channelCount(); ++c) {
    const auto pa = a.plane(c);
    const auto pb = b.plane(b.channel(a.channelNames()[static_cast<std::size_t>(c)]));
    for (std::size_t i = 0; i < pa.size(); ++i) worst = std::max(worst, sampleDifference(pa[i], pb[i]));
  }
  return worst;
}

std::string firstDifference(const Image& a, const Image& b) {
  std::ostringstream out;
  if (a.width() != b.width() || a.height() != b.height()) {
    out << "size " << a.width() << "x" << a.height() << " vs " << b.width() << "x" << b.height();
    return out.str();
  }
  if (nameSet(a) != nameSet(b)) return "different channel sets";
  for (int c = 0; c < a.channelCount(); ++c) {
    const std::string& name = a.channelNames()[static_cast<std::size_t>(c)];
    const auto pa = a.plane(c);
    const auto pb = b.plane(b.channel(name));
    for (std::size_t i = 0; i < pa.size(); ++i) {
      if (sameBits(pa[i], pb[i])) continue;
      const std::size_t w = static_cast<std::size_t>(a.width());
      out.precision(9);
      out << "channel " << name << " at (" << i % w << ", " << i / w << "): " << pa[i] << " vs " << pb[i];
      return out.str();
    }
  }
  return "";
}

void requireSaneImageSize(std::string_view source, std::int64_t width, std::int64_t height,
                          std::int64_t channels) {
  const auto size = std::to_string(width) + " x " + std::to_string(height);
  if (width < 1 || height < 1) throwInputError(source, "header", "empty or negative image size " + size);
  if (width > kMaxImageDimension || height > kMaxImageDimension)
    throwInputError(source, "header",
                    "image size " + size + " exceeds the limit of " + std::to_string(kMaxImageDimension));
  if (channels < 1 || channels > 1024 || width * height * channels > kMaxImageSamples)
    throwInputError(source, "header",
                    "image of " + size + " pixels x " + std::to_string(channels) + " channels is too large");
}

}  // namespace vrf::image
