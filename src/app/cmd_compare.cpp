// `vrf compare A B`: image metrics between a vrf render and a reference (another vrf render, a
// ParaView or VisIt screenshot). Exit codes: 0 within every given threshold, 3 past one, 1 bad
// input or usage (unreadable image, size mismatch, bad option), 2 internal error.
//
// Both images are brought into one space first (--space, default display: EXR and float TIFF
// values are clamped to [0, 1] and sRGB-encoded, PNG/PPM/8-16-bit TIFF codes are used as stored) with alpha handled per --alpha
// (default composite-black: colour over black, alpha dropped, so an EXR with coverage compares
// with an opaque screenshot; premultiplying is done in linear light).
// B may be resampled to A's size (--resize-reference, bilinear, in the comparison space) and both
// may be cropped to one rectangle (--crop, after any resampling). Metrics: RMSE and max |A - B|
// over the compared channels, PSNR with peak 1 (inf / JSON null for identical images), SSIM on
// the luminance with an 11 x 11 Gaussian window (see vrf/image/image_compare.h), and the number of
// pixels whose largest channel difference exceeds --pixel-threshold.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "vrf/core/atomic_file.h"
#include "vrf/core/output_plan.h"
#include "vrf/core/error.h"
#include "vrf/image/image_compare.h"
#include "vrf/image/image_file.h"
#include "vrf/image/png.h"

namespace vrf::app {
namespace {

/// Exit status of a comparison that ran but is past a threshold.
constexpr int kExitPastThreshold = 3;

struct CompareOptions {
  std::string a, b;
  double minPsnr = std::nan("");
  double maxRmse = std::nan("");
  double minSsim = std::nan("");
  double pixelThreshold = 1.0 / 255.0;
  std::string alpha = "composite-black";
  std::string space = "display";
  std::string crop;
  bool resizeReference = false;
  std::string diff;
  double diffScale = 0.0;
  bool json = false;
};

/// Thresholds are compared with `<` and `>`: a NaN would pass every comparison and an infinity
/// make one meaningless, so only finite numbers are accepted.
const CLI::Validator kFiniteNumber(
    [](std::string& text) -> std::string {
      char* end = nullptr;
      const double value = std::strtod(text.c_str(), &end);
      if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value))
        return "must be a finite number, not '" + text + "'";
      return {};
    },
    "FINITE");

image::PixelRect parseCrop(const std::string& text) {
  image::PixelRect r;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &r.x, &r.y, &r.width, &r.height, &tail) != 4)
    throwInputError("--crop", text, "expected x,y,width,height in pixels");
  return r;
}

image::AlphaMode alphaMode(const std::string& name) {
  if (name == "straight") return image::AlphaMode::Straight;
  if (name == "ignore") return image::AlphaMode::Ignore;
  if (name == "composite-black") return image::AlphaMode::CompositeBlack;
  return image::AlphaMode::Premultiplied;
}

/// One side of the comparison, read and converted.
struct Side {
  image::Image image;
  image::SampleEncoding encoding{};
  std::string format;  ///< "exr", "png", "tiff" or "ppm".
  std::size_t nonFinite = 0;
  int fileWidth = 0, fileHeight = 0;
};

Side readSide(const std::string& path, const CompareOptions& o) {
  Side s;
  const image::Image raw = image::readImageFile(path);
  s.encoding = image::fileSampleEncoding(path);
  s.format = image::imageFileFormat(path);
  s.fileWidth = raw.width();
  s.fileHeight = raw.height();
  const auto space = o.space == "linear" ? image::CompareSpace::Linear : image::CompareSpace::Display;
  s.image = image::prepareForComparison(raw, s.encoding, space, alphaMode(o.alpha), path, &s.nonFinite);
  return s;
}

std::string sizeText(int w, int h) { return std::to_string(w) + " x " + std::to_string(h); }

/// The reasons the metrics are past the thresholds; empty when within all of them.
std::vector<std::string> failures(const image::CompareMetrics& m, const CompareOptions& o) {
  std::vector<std::string> out;
  char text[128];
  if (!std::isnan(o.minPsnr) && m.psnr < o.minPsnr) {
    std::snprintf(text, sizeof text, "psnr %.6g dB < %.6g", m.psnr, o.minPsnr);
    out.emplace_back(text);
  }
  if (!std::isnan(o.maxRmse) && m.rmse > o.maxRmse) {
    std::snprintf(text, sizeof text, "rmse %.6g > %.6g", m.rmse, o.maxRmse);
    out.emplace_back(text);
  }
  if (!std::isnan(o.minSsim) && m.ssim < o.minSsim) {
    std::snprintf(text, sizeof text, "ssim %.6g < %.6g", m.ssim, o.minSsim);
    out.emplace_back(text);
  }
  return out;
}

nlohmann::json jsonNumberOrNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json toJson(const image::CompareMetrics& m, const CompareOptions& o, const Side& a, const Side& b,
                      const std::vector<std::string>& failed) {
  nlohmann::json thresholds = nlohmann::json::object();
  if (!std::isnan(o.minPsnr)) thresholds["psnr"] = o.minPsnr;
  if (!std::isnan(o.maxRmse)) thresholds["rmse"] = o.maxRmse;
  if (!std::isnan(o.minSsim)) thresholds["ssim"] = o.minSsim;
  return nlohmann::json{
      {"a", {{"file", o.a}, {"format", a.format}, {"width", a.fileWidth}, {"height", a.fileHeight}}},
      {"b", {{"file", o.b}, {"format", b.format}, {"width", b.fileWidth}, {"height", b.fileHeight}}},
      {"width", m.width},
      {"height", m.height},
      {"channels", m.channels},
      {"space", o.space},
      {"alpha", o.alpha},
      {"mse", m.mse},
      {"rmse", m.rmse},
      {"psnr", jsonNumberOrNull(m.psnr)},
      {"ssim", m.ssim},
      {"ssim_window", m.ssimWindow},
      {"max_abs_difference", m.maxAbsDifference},
      {"pixel_threshold", m.pixelThreshold},
      {"pixels_over_threshold", m.pixelsOverThreshold},
      {"pixel_count", static_cast<std::size_t>(m.width) * static_cast<std::size_t>(m.height)},
      {"non_finite_samples", {a.nonFinite, b.nonFinite}},
      {"thresholds", thresholds},
      {"failures", failed},
      {"pass", failed.empty()}};
}

void printText(const image::CompareMetrics& m, const CompareOptions& o, const Side& a, const Side& b,
               const std::vector<std::string>& failed) {
  std::string channels;
  for (const std::string& c : m.channels) channels += (channels.empty() ? "" : " ") + c;
  std::printf("compared: %s, channels %s, space %s, alpha %s\n", sizeText(m.width, m.height).c_str(),
              channels.c_str(), o.space.c_str(), o.alpha.c_str());
  std::printf("rmse: %.9g\n", m.rmse);
  if (std::isinf(m.psnr))
    std::printf("psnr: inf\n");
  else
    std::printf("psnr: %.6f dB\n", m.psnr);
  std::printf("ssim: %.9f (%dx%d Gaussian window)\n", m.ssim, m.ssimWindow, m.ssimWindow);
  std::printf("max_abs_difference: %.9g\n", m.maxAbsDifference);
  const double count = static_cast<double>(m.width) * m.height;
  std::printf("pixels_over_threshold: %zu of %.0f (%.4f %%, threshold %.6g)\n", m.pixelsOverThreshold, count,
              100.0 * static_cast<double>(m.pixelsOverThreshold) / count, m.pixelThreshold);
  if (a.nonFinite + b.nonFinite > 0)
    std::printf("non_finite_samples: %zu in a, %zu in b (compared as 0)\n", a.nonFinite, b.nonFinite);
  std::string verdict = failed.empty() ? "pass" : "FAIL";
  for (std::size_t i = 0; i < failed.size(); ++i) verdict += (i == 0 ? " (" : ", ") + failed[i];
  std::printf("result: %s%s\n", verdict.c_str(), failed.empty() ? "" : ")");
}

/// The --diff output, checked before the images are read: not one of them, not a device or FIFO.
std::optional<std::size_t> planDiff(OutputPlan& plan, const CompareOptions& o) {
  if (o.diff.empty()) return std::nullopt;
  plan.addInput(o.a);
  plan.addInput(o.b);
  return plan.addOutput(o.diff, "--diff");
}

void writeDiff(const image::Image& a, const image::Image& b, const CompareOptions& o, OutputPlan& plan,
               std::size_t diff) {
  const image::EncodedPreview map = image::differenceHeatMap(a, b, o.diffScale);
  plan.open(diff).write(image::encodePng(map, o.diff));
  plan.commit();
}

void runCompare(const CompareOptions& o) {
  OutputPlan plan;
  const std::optional<std::size_t> diff = planDiff(plan, o);
  Side a = readSide(o.a, o);
  Side b = readSide(o.b, o);
  const bool sameSize = a.image.width() == b.image.width() && a.image.height() == b.image.height();
  if (!sameSize && o.resizeReference)
    b.image = image::resizeBilinear(b.image, a.image.width(), a.image.height());
  if (!o.crop.empty()) {
    const image::PixelRect rect = parseCrop(o.crop);
    a.image = image::cropImage(a.image, rect, o.a);
    b.image = image::cropImage(b.image, rect, o.b);
  } else if (!sameSize && !o.resizeReference) {
    throwInputError(o.b, "size",
                    "is " + sizeText(b.image.width(), b.image.height()) + " but " + o.a + " is " +
                        sizeText(a.image.width(), a.image.height()) + " (use --resize-reference or --crop)");
  }
  const image::CompareMetrics metrics = image::compareImages(a.image, b.image, o.pixelThreshold);
  if (diff) writeDiff(a.image, b.image, o, plan, *diff);
  const std::vector<std::string> failed = failures(metrics, o);
  if (o.json)
    // Array and file names are bytes from the input: any that are not UTF-8 print as U+FFFD.
    std::cout << toJson(metrics, o, a, b, failed).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  else
    printText(metrics, o, a, b, failed);
  std::cout.flush();
  std::fflush(stdout);
  // Past a threshold is a result, not an error: a distinct status scripts can test for.
  if (!failed.empty()) std::exit(kExitPastThreshold);
}

}  // namespace

void registerCompareCommand(CLI::App& app) {
  auto options = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Compare two images (EXR, PNG, TIFF, PPM): RMSE, PSNR, SSIM, max difference; exit 3 past a threshold");
  cmd->add_option("a", options->a, "Image A (e.g. the vrf render)")->required();
  cmd->add_option("b", options->b, "Image B, the reference (e.g. a ParaView or VisIt screenshot)")->required();
  cmd->add_option("--threshold-psnr", options->minPsnr, "Fail (exit 3) when PSNR is below this (dB)")
      ->check(kFiniteNumber);
  cmd->add_option("--max-rmse", options->maxRmse, "Fail (exit 3) when RMSE is above this")
      ->check(kFiniteNumber)
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--min-ssim", options->minSsim, "Fail (exit 3) when SSIM is below this")->check(kFiniteNumber);
  cmd->add_option("--pixel-threshold", options->pixelThreshold,
                  "Count pixels whose largest channel difference exceeds this (default 1/255)")
      ->check(kFiniteNumber)
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--alpha", options->alpha, "composite-black (default: colour over black, alpha dropped), premultiplied (colour and alpha), straight or ignore (stored RGB)")
      ->check(CLI::IsMember({"premultiplied", "straight", "ignore", "composite-black"}));
  cmd->add_option("--space", options->space,
                  "display (default: EXR clamped and sRGB-encoded) or linear (PNG/PPM decoded from sRGB)")
      ->check(CLI::IsMember({"display", "linear"}));
  cmd->add_option("--crop", options->crop, "Compare only the rectangle x,y,width,height (pixels, top-left origin)");
  cmd->add_flag("--resize-reference", options->resizeReference, "Resample B bilinearly to A's size");
  cmd->add_option("--diff", options->diff, "Write a heat map PNG of the per-pixel largest difference");
  cmd->add_option("--diff-scale", options->diffScale,
                  "Difference shown as the top of the heat map ramp (default: the largest difference)")
      ->check(kFiniteNumber)
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", options->json, "Print the metrics as JSON (psnr null = infinite)");
  cmd->callback([options] { runCompare(*options); });
}

}  // namespace vrf::app
