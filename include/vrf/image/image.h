#pragma once
/// \file The float image every renderer output passes through: width x height pixels, named float
/// channels stored one plane per channel, row-major, row 0 = the TOP row of the picture (the order
/// of EXR, PNG and PPM files, so no format flips rows). Colour is premultiplied by alpha.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace vrf::image {

/// The colour and coverage channels; other channels ("depth", "samples", ...) are extras.
inline const std::vector<std::string> kRgbaChannels{"R", "G", "B", "A"};

/// Largest width or height a reader accepts: headers are untrusted, allocations must stay sane.
inline constexpr std::int64_t kMaxImageDimension = 1 << 16;
/// Largest number of float samples (pixels x channels) a reader allocates: 1 GiB of floats.
inline constexpr std::int64_t kMaxImageSamples = std::int64_t{1} << 28;

/// A planar float image with uniquely named channels.
class Image {
 public:
  /// An empty 0 x 0 image with no channels.
  Image() = default;
  /// width x height zeros in `channels` (unique, non-empty names; InternalError otherwise).
  Image(int width, int height, std::vector<std::string> channels = kRgbaChannels);

  int width() const { return width_; }
  int height() const { return height_; }
  /// width() * height().
  std::size_t pixelCount() const { return static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_); }
  int channelCount() const { return static_cast<int>(names_.size()); }
  const std::vector<std::string>& channelNames() const { return names_; }
  /// The index of channel `name`, or -1 when there is none.
  int findChannel(std::string_view name) const;
  /// The index of channel `name`; InternalError when there is none (a caller's bug).
  int channel(std::string_view name) const;
  /// True when the image has channel `name`.
  bool hasChannel(std::string_view name) const { return findChannel(name) >= 0; }
  /// Adds channel `name` filled with `value`; returns its index (the existing one, unchanged, if present).
  int addChannel(std::string name, float value = 0.0f);

  /// Sample of channel `c` at column x, row y (row 0 = top). Unchecked in release builds.
  float& at(int x, int y, int c) { return planes_[index(c)][offset(x, y)]; }
  float at(int x, int y, int c) const { return planes_[index(c)][offset(x, y)]; }
  /// All samples of channel `c`, row-major, top row first.
  std::span<float> plane(int c) { return planes_[index(c)]; }
  std::span<const float> plane(int c) const { return planes_[index(c)]; }

  /// Sets every sample of every channel to `value`.
  void fill(float value);
  /// Sets every sample of channel `c` to `value`.
  void fill(int c, float value);

 private:
  std::size_t index(int c) const { return static_cast<std::size_t>(c); }
  std::size_t offset(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x);
  }

  int width_ = 0;
  int height_ = 0;
  std::vector<std::string> names_;
  std::vector<std::vector<float>> planes_;
};

/// True when both images have the same size, the same channel names (in any order) and
/// bit-identical samples per channel (so NaN equals the same NaN, and 0 differs from -0).
bool identical(const Image& a, const Image& b);

/// The largest |a - b| over all samples of same-named channels; 0 for identical images, +inf when
/// sizes or channel sets differ or only one side of a sample is NaN (NaN vs NaN counts as 0).
double maxAbsDifference(const Image& a, const Image& b);

/// A one-line description of the first difference (for test failures and `vrf compare`); empty
/// when identical(a, b).
std::string firstDifference(const Image& a, const Image& b);

/// Throws InputError naming `source` unless width x height x channels is within the reader limits
/// (kMaxImageDimension, kMaxImageSamples) and width, height are at least 1.
void requireSaneImageSize(std::string_view source, std::int64_t width, std::int64_t height,
                          std::int64_t channels);

}  // namespace vrf::image
