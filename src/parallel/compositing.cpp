#include "vrf/parallel/compositing.h"

#include <string>

#include "vrf/core/error.h"

namespace vrf::parallel {

RgbaImage RgbaImage::transparent(int width, int height) {
  if (width < 0 || height < 0) throw InternalError("RgbaImage: negative size");
  RgbaImage image;
  image.width = width;
  image.height = height;
  image.rgba.assign(image.pixelCount() * kChannels, 0.0f);
  return image;
}

RgbaImage toRgba(const image::Image& source) {
  RgbaImage result = RgbaImage::transparent(source.width(), source.height());
  for (std::size_t c = 0; c < RgbaImage::kChannels; ++c) {
    const std::span<const float> plane = source.plane(source.channel(image::kRgbaChannels[c]));
    for (std::size_t p = 0; p < plane.size(); ++p) result.rgba[p * RgbaImage::kChannels + c] = plane[p];
  }
  return result;
}

image::Image toImage(const RgbaImage& rgba) {
  if (rgba.rgba.size() != rgba.pixelCount() * RgbaImage::kChannels)
    throw InternalError("toImage: RGBA buffer does not match its size");
  image::Image result(rgba.width, rgba.height);
  for (std::size_t c = 0; c < RgbaImage::kChannels; ++c) {
    const std::span<float> plane = result.plane(static_cast<int>(c));
    for (std::size_t p = 0; p < plane.size(); ++p) plane[p] = rgba.rgba[p * RgbaImage::kChannels + c];
  }
  return result;
}

void over(std::span<const float> front, std::span<const float> back, std::span<float> result) {
  if (front.size() != back.size() || front.size() != result.size() ||
      front.size() % RgbaImage::kChannels != 0)
    throw InternalError("over: buffers of " + std::to_string(front.size()) + ", " +
                        std::to_string(back.size()) + " and " + std::to_string(result.size()) +
                        " floats");
  for (std::size_t p = 0; p < front.size(); p += RgbaImage::kChannels) {
    // Read alpha first: result may alias front.
    const float transmittance = 1.0f - front[p + 3];
    for (std::size_t c = 0; c < RgbaImage::kChannels; ++c)
      result[p + c] = front[p + c] + transmittance * back[p + c];
  }
}

RgbaImage over(const RgbaImage& front, const RgbaImage& back) {
  if (front.width != back.width || front.height != back.height)
    throw InternalError("over: images of different sizes");
  RgbaImage result = RgbaImage::transparent(front.width, front.height);
  over(front.rgba, back.rgba, result.rgba);
  return result;
}

RgbaImage compositeFrontToBack(std::span<const RgbaImage> layers) {
  if (layers.empty()) throw InternalError("compositeFrontToBack: no layers");
  RgbaImage result = layers.front();
  for (std::size_t i = 1; i < layers.size(); ++i) {
    if (layers[i].width != result.width || layers[i].height != result.height)
      throw InternalError("compositeFrontToBack: layers of different sizes");
    over(result.rgba, layers[i].rgba, result.rgba);
  }
  return result;
}

}  // namespace vrf::parallel
