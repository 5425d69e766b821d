#include "vrf/image/image_compare.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/image/tiff.h"

namespace vrf::image {
namespace {

constexpr double kSsimSigma = 1.5;
constexpr int kSsimWindow = 11;
constexpr double kSsimC1 = 0.01 * 0.01;  // (K1 L)^2, L = 1
constexpr double kSsimC2 = 0.03 * 0.03;  // (K2 L)^2

double toSpace(double linear, CompareSpace space) {
  return space == CompareSpace::Display ? linearToSrgb(linear) : linear;
}

double fromDisplay(double code, CompareSpace space) {
  return space == CompareSpace::Display ? code : srgbToLinear(code);
}

/// One colour sample in the comparison space. Display-encoded inputs compared in display space
/// pass through unchanged where no alpha arithmetic is needed, so identical codes stay identical.
double convertColour(double c, double alpha, SampleEncoding encoding, CompareSpace space, AlphaMode mode) {
  const bool straight = mode == AlphaMode::Straight;
  if (encoding == SampleEncoding::DisplayStraight) {
    if (mode == AlphaMode::Ignore) return fromDisplay(c, space);
    if (straight) return alpha > 0.0 ? fromDisplay(c, space) : 0.0;
    return alpha == 1.0 ? fromDisplay(c, space) : toSpace(srgbToLinear(c) * alpha, space);
  }
  if (straight) return alpha > 0.0 ? toSpace(c / alpha, space) : 0.0;
  return toSpace(c, space);
}

float finiteOrZero(float v, std::size_t& nonFinite) {
  if (std::isfinite(v)) return v;
  ++nonFinite;
  return 0.0f;
}

/// The normalised 1-D Gaussian taps of an n-tap window (the 2-D window is their outer product).
std::vector<double> gaussianTaps(int n) {
  std::vector<double> taps(static_cast<std::size_t>(n));
  const double centre = 0.5 * (n - 1);
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double d = i - centre;
    taps[static_cast<std::size_t>(i)] = std::exp(-d * d / (2.0 * kSsimSigma * kSsimSigma));
    sum += taps[static_cast<std::size_t>(i)];
  }
  for (double& t : taps) t /= sum;
  return taps;
}

/// Horizontally filtered moments of one row: mean a, mean b, mean a^2, mean b^2, mean ab.
struct RowMoments {
  std::vector<double> m[5];
};

class SsimRows {
 public:
  SsimRows(const Image& a, const Image& b, int window)
      : a_(a), b_(b), n_(window), taps_(gaussianTaps(window)),
        outWidth_(static_cast<std::size_t>(a.width() - window + 1)) {
    for (int i = 0; i < 3; ++i) {
      ca_[i] = a.channel(kRgbaChannels[static_cast<std::size_t>(i)]);
      cb_[i] = b.channel(kRgbaChannels[static_cast<std::size_t>(i)]);
    }
  }

  /// The moments of row y filtered horizontally, for every valid output column.
  void filterRow(int y, RowMoments& out) const {
    const auto width = static_cast<std::size_t>(a_.width());
    std::vector<double> ya(width), yb(width);
    for (int x = 0; x < a_.width(); ++x) {
      ya[static_cast<std::size_t>(x)] = luminance(a_, ca_, x, y);
      yb[static_cast<std::size_t>(x)] = luminance(b_, cb_, x, y);
    }
    for (auto& m : out.m) m.assign(outWidth_, 0.0);
    for (std::size_t ox = 0; ox < outWidth_; ++ox)
      for (std::size_t k = 0; k < taps_.size(); ++k) {
        const double g = taps_[k], va = ya[ox + k], vb = yb[ox + k];
        out.m[0][ox] += g * va;
        out.m[1][ox] += g * vb;
        out.m[2][ox] += g * va * va;
        out.m[3][ox] += g * vb * vb;
        out.m[4][ox] += g * va * vb;
      }
  }

  /// Sum of SSIM over output rows [begin, end).
  double sumRows(int begin, int end) const {
    std::vector<RowMoments> ring(static_cast<std::size_t>(n_));
    for (int y = begin; y < begin + n_ - 1; ++y) filterRow(y, ring[static_cast<std::size_t>(y % n_)]);
    double sum = 0.0;
    for (int oy = begin; oy < end; ++oy) {
      const int last = oy + n_ - 1;
      filterRow(last, ring[static_cast<std::size_t>(last % n_)]);
      for (std::size_t ox = 0; ox < outWidth_; ++ox) {
        double m[5] = {0, 0, 0, 0, 0};
        for (int k = 0; k < n_; ++k) {
          const RowMoments& row = ring[static_cast<std::size_t>((oy + k) % n_)];
          const double g = taps_[static_cast<std::size_t>(k)];
          for (int j = 0; j < 5; ++j) m[j] += g * row.m[j][ox];
        }
        sum += ssimOf(m);
      }
    }
    return sum;
  }

  std::size_t outWidth() const { return outWidth_; }

 private:
  static double luminance(const Image& image, const int* c, int x, int y) {
    const auto v = [&](int k) { return static_cast<double>(image.at(x, y, c[k])); };
    return 0.2126 * v(0) + 0.7152 * v(1) + 0.0722 * v(2);
  }
  static double ssimOf(const double* m) {
    const double muA = m[0], muB = m[1];
    const double varA = m[2] - muA * muA, varB = m[3] - muB * muB, cov = m[4] - muA * muB;
    return ((2.0 * muA * muB + kSsimC1) * (2.0 * cov + kSsimC2)) /
           ((muA * muA + muB * muB + kSsimC1) * (varA + varB + kSsimC2));
  }

  const Image& a_;
  const Image& b_;
  int n_;
  std::vector<double> taps_;
  std::size_t outWidth_;
  int ca_[3] = {0, 0, 0}, cb_[3] = {0, 0, 0};
};

void requireComparable(const Image& a, const Image& b) {
  if (a.width() != b.width() || a.height() != b.height() || a.channelCount() != b.channelCount())
    throw InternalError("compareImages: images differ in size or channel count");
  for (const std::string& name : a.channelNames())
    if (!b.hasChannel(name)) throw InternalError("compareImages: channel " + name + " missing in b");
}

/// Per pixel, the largest |a - b| over the channels of a.
std::vector<float> pixelMaxDifference(const Image& a, const Image& b) {
  requireComparable(a, b);
  std::vector<float> out(a.pixelCount(), 0.0f);
  for (int c = 0; c < a.channelCount(); ++c) {
    const auto pa = a.plane(c);
    const auto pb = b.plane(b.channel(a.channelNames()[static_cast<std::size_t>(c)]));
    for (std::size_t p = 0; p < out.size(); ++p)
      out[p] = std::max(out[p], std::abs(pa[p] - pb[p]));
  }
  return out;
}

}  // namespace

SampleEncoding fileSampleEncoding(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throwInputError(path.string(), "", "cannot open");
  char magic[4] = {0, 0, 0, 0};
  in.read(magic, 4);
  const bool exr = in.gcount() == 4 && magic[0] == 0x76 && magic[1] == 0x2f && magic[2] == 0x31 && magic[3] == 0x01;
  if (exr) return SampleEncoding::LinearPremultiplied;
  // A float TIFF holds linear light like EXR (readTiff premultiplies it); 8/16-bit TIFFs hold codes.
  if (in.gcount() == 4 && hasTiffSignature(std::string_view(magic, 4)))
    return decodeTiffLayout(readWholeFile(path), path.string()).floatSamples ? SampleEncoding::LinearPremultiplied
                                                                             : SampleEncoding::DisplayStraight;
  return SampleEncoding::DisplayStraight;
}

double srgbToLinear(double encoded) {
  const double v = std::isnan(encoded) ? 0.0 : std::clamp(encoded, 0.0, 1.0);
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

Image prepareForComparison(const Image& image, SampleEncoding encoding, CompareSpace space,
                           AlphaMode alpha, const std::string& source, std::size_t* nonFinite) {
  const int colour[3] = {image.findChannel("R"), image.findChannel("G"), image.findChannel("B")};
  if (colour[0] < 0 || colour[1] < 0 || colour[2] < 0)
    throwInputError(source, "channels", "an R, G and B channel are needed");
  const int alphaIn = image.findChannel("A");
  const bool keepAlpha = alpha == AlphaMode::Premultiplied || alpha == AlphaMode::Straight;
  Image out(image.width(), image.height(),
            keepAlpha ? kRgbaChannels : std::vector<std::string>{"R", "G", "B"});
  std::size_t bad = 0;
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) {
      const double a = alphaIn >= 0 ? static_cast<double>(finiteOrZero(image.at(x, y, alphaIn), bad)) : 1.0;
      for (int c = 0; c < 3; ++c) {
        const double v = finiteOrZero(image.at(x, y, colour[c]), bad);
        out.at(x, y, c) = static_cast<float>(convertColour(v, a, encoding, space, alpha));
      }
      if (keepAlpha) out.at(x, y, 3) = static_cast<float>(a);
    }
  if (nonFinite != nullptr) *nonFinite = bad;
  return out;
}

Image cropImage(const Image& image, const PixelRect& rect, const std::string& source) {
  const bool inside = rect.width > 0 && rect.height > 0 && rect.x >= 0 && rect.y >= 0 &&
                      rect.width <= image.width() - rect.x && rect.height <= image.height() - rect.y;
  if (!inside)
    throwInputError(source, "crop",
                    "rectangle " + std::to_string(rect.x) + "," + std::to_string(rect.y) + "," +
                        std::to_string(rect.width) + "," + std::to_string(rect.height) +
                        " is empty or not inside the " + std::to_string(image.width()) + " x " +
                        std::to_string(image.height()) + " image");
  Image out(rect.width, rect.height, image.channelNames());
  for (int c = 0; c < image.channelCount(); ++c)
    for (int y = 0; y < rect.height; ++y)
      for (int x = 0; x < rect.width; ++x) out.at(x, y, c) = image.at(rect.x + x, rect.y + y, c);
  return out;
}

Image resizeBilinear(const Image& image, int width, int height) {
  Image out(width, height, image.channelNames());
  const auto source = [](int i, int outSize, int inSize, int& i0, int& i1) {
    const double s = std::clamp((i + 0.5) * inSize / outSize - 0.5, 0.0, inSize - 1.0);
    i0 = static_cast<int>(s);
    i1 = std::min(i0 + 1, inSize - 1);
    return s - i0;
  };
  for (int y = 0; y < height; ++y) {
    int y0 = 0, y1 = 0;
    const double fy = source(y, height, image.height(), y0, y1);
    for (int x = 0; x < width; ++x) {
      int x0 = 0, x1 = 0;
      const double fx = source(x, width, image.width(), x0, x1);
      for (int c = 0; c < image.channelCount(); ++c) {
        const auto at = [&](int px, int py) { return static_cast<double>(image.at(px, py, c)); };
        const double top = (1.0 - fx) * at(x0, y0) + fx * at(x1, y0);
        const double bottom = (1.0 - fx) * at(x0, y1) + fx * at(x1, y1);
        out.at(x, y, c) = static_cast<float>((1.0 - fy) * top + fy * bottom);
      }
    }
  }
  return out;
}

double ssimLuminance(const Image& a, const Image& b, int* window) {
  requireComparable(a, b);
  int n = std::min({kSsimWindow, a.width(), a.height()});
  if (n % 2 == 0) --n;
  if (window != nullptr) *window = n;
  const SsimRows rows(a, b, n);
  const auto outRows = static_cast<std::size_t>(a.height() - n + 1);
  constexpr std::size_t kGrain = 32;
  std::vector<double> partial((outRows + kGrain - 1) / kGrain, 0.0);
  parallelForChunks(outRows, kGrain, [&](std::size_t begin, std::size_t end) {
    partial[begin / kGrain] = rows.sumRows(static_cast<int>(begin), static_cast<int>(end));
  });
  double sum = 0.0;
  for (double s : partial) sum += s;  // in chunk order: independent of the thread count
  return sum / (static_cast<double>(outRows) * static_cast<double>(rows.outWidth()));
}

CompareMetrics compareImages(const Image& a, const Image& b, double pixelThreshold) {
  requireComparable(a, b);
  CompareMetrics m;
  m.width = a.width();
  m.height = a.height();
  m.channels = a.channelNames();
  m.pixelThreshold = pixelThreshold;
  double squared = 0.0;
  for (int c = 0; c < a.channelCount(); ++c) {
    const auto pa = a.plane(c);
    const auto pb = b.plane(b.channel(m.channels[static_cast<std::size_t>(c)]));
    for (std::size_t p = 0; p < pa.size(); ++p) {
      const double d = static_cast<double>(pa[p]) - static_cast<double>(pb[p]);
      squared += d * d;
      m.maxAbsDifference = std::max(m.maxAbsDifference, std::abs(d));
    }
  }
  const double samples = static_cast<double>(a.pixelCount()) * a.channelCount();
  m.mse = samples > 0.0 ? squared / samples : 0.0;
  m.rmse = std::sqrt(m.mse);
  m.psnr = m.mse > 0.0 ? -10.0 * std::log10(m.mse) : std::numeric_limits<double>::infinity();
  for (float d : pixelMaxDifference(a, b))
    if (static_cast<double>(d) > pixelThreshold) ++m.pixelsOverThreshold;
  const bool rgb = a.hasChannel("R") && a.hasChannel("G") && a.hasChannel("B");
  m.ssim = rgb && a.pixelCount() > 0 ? ssimLuminance(a, b, &m.ssimWindow) : 1.0;
  return m;
}

std::array<double, 3> heatRamp(double t) {
  // Samples of matplotlib's viridis at t = 0, 1/8, ..., 1 (sRGB codes), interpolated linearly.
  static constexpr double kKnots[9][3] = {{68, 1, 84},    {71, 44, 122},  {59, 81, 139},
                                          {44, 113, 142}, {33, 144, 141}, {39, 173, 129},
                                          {92, 200, 99},  {170, 220, 50}, {253, 231, 37}};
  const double s = (std::isnan(t) ? 0.0 : std::clamp(t, 0.0, 1.0)) * 8.0;
  const int i = std::min(static_cast<int>(s), 7);
  const double f = s - i;
  std::array<double, 3> rgb{};
  for (std::size_t c = 0; c < 3; ++c)
    rgb[c] = ((1.0 - f) * kKnots[i][c] + f * kKnots[i + 1][c]) / 255.0;
  return rgb;
}

EncodedPreview differenceHeatMap(const Image& a, const Image& b, double scale) {
  const std::vector<float> diff = pixelMaxDifference(a, b);
  if (!(scale > 0.0)) {
    scale = 0.0;
    for (float d : diff) scale = std::max(scale, static_cast<double>(d));
  }
  EncodedPreview out;
  out.width = a.width();
  out.height = a.height();
  out.channels = 3;
  out.bitDepth = 8;
  out.codes.resize(diff.size() * 3);
  for (std::size_t p = 0; p < diff.size(); ++p) {
    const auto rgb = heatRamp(scale > 0.0 ? static_cast<double>(diff[p]) / scale : 0.0);
    for (std::size_t c = 0; c < 3; ++c) out.codes[p * 3 + c] = quantize(rgb[c], 8);
  }
  return out;
}

}  // namespace vrf::image
