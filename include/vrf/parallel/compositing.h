#pragma once
/// \file Premultiplied RGBA compositing for sort-last rendering: a flat interleaved float image
/// (the layout that is split and sent by pixel ranges) and the OVER operator,
/// front + (1 - front.alpha) * back on all four channels. OVER is associative, so any bracketing
/// of contiguous runs of the front-to-back order gives the same image up to float round-off.

#include <cstddef>
#include <span>
#include <vector>

#include "vrf/image/image.h"

namespace vrf::parallel {

/// A width x height premultiplied RGBA image, pixels row-major (row 0 = top), 4 floats each.
struct RgbaImage {
  /// Floats per pixel.
  static constexpr std::size_t kChannels = 4;

  int width = 0;           ///< pixels per row
  int height = 0;          ///< rows
  std::vector<float> rgba;  ///< width * height * 4 floats: R, G, B, A per pixel

  /// A transparent (all zero) width x height image.
  static RgbaImage transparent(int width, int height);
  /// width * height.
  std::size_t pixelCount() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
  /// The 4 floats of pixels [begin, end).
  std::span<float> pixels(std::size_t begin, std::size_t end) {
    return std::span<float>(rgba).subspan(begin * kChannels, (end - begin) * kChannels);
  }
  /// The 4 floats of pixels [begin, end).
  std::span<const float> pixels(std::size_t begin, std::size_t end) const {
    return std::span<const float>(rgba).subspan(begin * kChannels, (end - begin) * kChannels);
  }
};

/// A copy of the R, G, B, A channels of `image` (InternalError when one is missing).
RgbaImage toRgba(const image::Image& image);
/// An image::Image with channels R, G, B, A holding `rgba`.
image::Image toImage(const RgbaImage& rgba);

/// result = front OVER back, per pixel; all three hold the same number of floats (a multiple of 4).
/// `result` may alias `front` or `back`.
void over(std::span<const float> front, std::span<const float> back, std::span<float> result);
/// front OVER back for whole images of equal size (InternalError otherwise).
RgbaImage over(const RgbaImage& front, const RgbaImage& back);
/// Serial reference: layers[0] OVER layers[1] OVER ..., folded left to right (front first).
RgbaImage compositeFrontToBack(std::span<const RgbaImage> layers);

}  // namespace vrf::parallel
