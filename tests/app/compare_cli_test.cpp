// End-to-end tests of `vrf compare` and `vrf camera convert`: metrics, exit codes, files written.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <nlohmann/json.hpp>

#include "support/run_command.h"
#include "vrf/core/atomic_file.h"
#include "vrf/image/exr.h"
#include "vrf/image/png.h"
#include "vrf/image/preview.h"
#include "vrf/image/tiff.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;
using test::runVrf;

class CompareCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::makeTempDirectory("compare-cli"); }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (fs::path(dir_) / name).string(); }

  /// A w x h RGBA EXR with a dyadic gradient plus `offset` in every colour channel.
  std::string exr(const std::string& name, int w, int h, float offset) const {
    image::Image im(w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c) im.at(x, y, c) = static_cast<float>((x + 2 * y + c) % 32) / 64.0f + offset;
    im.fill(3, 1.0f);
    image::writeExr(im, path(name));
    return path(name);
  }

  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name)) << text;
    return path(name);
  }

  static nlohmann::json json(const test::CommandResult& r) {
    EXPECT_TRUE(r.err.empty()) << r.err;
    return nlohmann::json::parse(r.out);
  }

  std::string dir_;
};

bool isOneLine(const std::string& text) {
  return !text.empty() && text.back() == '\n' && text.find('\n') == text.size() - 1;
}

TEST_F(CompareCli, IdenticalImagesPass) {
  const std::string a = exr("a.exr", 24, 16, 0.0f);
  const auto r = runVrf({"compare", a, a, "--json", "--threshold-psnr", "100"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto j = json(r);
  EXPECT_EQ(j["rmse"], 0.0);
  EXPECT_TRUE(j["psnr"].is_null());  // infinite
  EXPECT_EQ(j["ssim"], 1.0);
  EXPECT_EQ(j["max_abs_difference"], 0.0);
  EXPECT_EQ(j["pixels_over_threshold"], 0);
  EXPECT_EQ(j["pass"], true);
  EXPECT_EQ(j["channels"], (nlohmann::json{"R", "G", "B"}));
  EXPECT_EQ(j["alpha"], "composite-black");
  EXPECT_EQ(j["space"], "display");
  const auto text = runVrf({"compare", a, a});
  EXPECT_NE(text.out.find("psnr: inf\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("result: pass\n"), std::string::npos) << text.out;
}

TEST_F(CompareCli, ConstantOffsetAndThresholdExitCodes) {
  const std::string a = exr("a.exr", 24, 16, 0.0f), b = exr("b.exr", 24, 16, 1.0f / 64.0f);
  const std::vector<std::string> base{"compare", a, b, "--space", "linear", "--json"};
  const auto run = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = base;
    args.insert(args.end(), extra.begin(), extra.end());
    return runVrf(args);
  };
  const auto r = run({});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto j = json(r);
  EXPECT_EQ(j["rmse"].get<double>(), 1.0 / 64.0);
  EXPECT_NEAR(j["psnr"].get<double>(), -20.0 * std::log10(1.0 / 64.0), 1e-12);
  EXPECT_EQ(j["max_abs_difference"].get<double>(), 1.0 / 64.0);
  EXPECT_EQ(j["pixels_over_threshold"], 24 * 16);
  // PSNR = 36.12 dB, RMSE = 0.015625.
  EXPECT_EQ(run({"--threshold-psnr", "36"}).exitCode, 0);
  const auto fail = run({"--threshold-psnr", "37"});
  EXPECT_EQ(fail.exitCode, 3);
  EXPECT_EQ(json(fail)["pass"], false);
  EXPECT_EQ(run({"--max-rmse", "0.016"}).exitCode, 0);
  EXPECT_EQ(run({"--max-rmse", "0.015"}).exitCode, 3);
  EXPECT_EQ(run({"--pixel-threshold", "0.02"}).exitCode, 0);
  EXPECT_EQ(json(run({"--pixel-threshold", "0.02"}))["pixels_over_threshold"], 0);
  const auto text = runVrf({"compare", a, b, "--space", "linear", "--max-rmse", "0.01"});
  EXPECT_EQ(text.exitCode, 3);
  EXPECT_NE(text.out.find("result: FAIL (rmse 0.015625 > 0.01)\n"), std::string::npos) << text.out;
}

TEST_F(CompareCli, ExrComparesWithItsPngPreviewInDisplaySpace) {
  const std::string a = exr("a.exr", 24, 16, 0.0f);
  image::writePngPreview(image::readExr(a), path("a.png"));
  const auto j = json(runVrf({"compare", a, path("a.png"), "--json"}));
  // Only 8-bit quantisation separates them: at most half a code.
  EXPECT_LE(j["max_abs_difference"].get<double>(), 0.5 / 255.0 + 1e-7);
  EXPECT_EQ(j["pixels_over_threshold"], 0);
  EXPECT_GT(j["ssim"].get<double>(), 0.999);
}

TEST_F(CompareCli, SizeMismatchNeedsResizeOrCrop) {
  const std::string a = exr("a.exr", 24, 16, 0.0f), b = exr("b.exr", 12, 8, 0.0f);
  const auto r = runVrf({"compare", a, b});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(isOneLine(r.err)) << r.err;
  EXPECT_NE(r.err.find("b.exr: size: is 12 x 8"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--resize-reference"), std::string::npos) << r.err;
  const auto resized = runVrf({"compare", a, b, "--resize-reference", "--json"});
  ASSERT_EQ(resized.exitCode, 0) << resized.err;
  EXPECT_EQ(json(resized)["width"], 24);
  const auto cropped = runVrf({"compare", a, b, "--crop", "0,0,12,8", "--json"});
  ASSERT_EQ(cropped.exitCode, 0) << cropped.err;
  EXPECT_EQ(json(cropped)["rmse"], 0.0);  // the same gradient on the shared corner
  EXPECT_EQ(runVrf({"compare", a, b, "--crop", "0,0,13,8"}).exitCode, 1);
  EXPECT_EQ(runVrf({"compare", a, b, "--crop", "0,0,12"}).exitCode, 1);
}

TEST_F(CompareCli, BadInputIsExitOne) {
  const std::string a = exr("a.exr", 4, 4, 0.0f);
  const auto missing = runVrf({"compare", a, path("missing.png")});
  EXPECT_EQ(missing.exitCode, 1);
  EXPECT_TRUE(isOneLine(missing.err)) << missing.err;
  EXPECT_EQ(runVrf({"compare", a, write("junk.png", "not an image")}).exitCode, 1);
  EXPECT_EQ(runVrf({"compare", a, a, "--alpha", "multiply"}).exitCode, 1);
}

TEST_F(CompareCli, WritesAHeatMap) {
  const std::string a = exr("a.exr", 24, 16, 0.0f);
  image::Image b = image::readExr(a);
  b.at(5, 3, 1) += 0.25f;  // one bad pixel
  image::writeExr(b, path("b.exr"));
  const auto r = runVrf({"compare", a, path("b.exr"), "--diff", path("diff.png"), "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(json(r)["pixels_over_threshold"], 1);
  const image::Image map = image::readPng(path("diff.png"));
  ASSERT_EQ(map.width(), 24);
  ASSERT_EQ(map.height(), 16);
  EXPECT_EQ(map.at(5, 3, 0), 253.0f / 255.0f);  // the worst pixel: top of the ramp
  EXPECT_EQ(map.at(5, 3, 2), 37.0f / 255.0f);
  EXPECT_EQ(map.at(0, 0, 0), 68.0f / 255.0f);  // no difference: bottom of the ramp
  EXPECT_EQ(map.at(0, 0, 2), 84.0f / 255.0f);
}

TEST_F(CompareCli, FloatTiffIsLinearLikeExr) {
  // A float TIFF (how tools/paraview_render.py hands over ParaView's linear framebuffer) against
  // an EXR: both linear, so a constant offset of 1/64 gives RMSE 1/64, PSNR 20 log10(64) dB.
  const std::string a = exr("a.exr", 24, 16, 0.0f);
  image::Image b = image::readExr(exr("b.exr", 24, 16, 1.0f / 64.0f));
  image::TiffWriteOptions options;
  options.bitsPerSample = 32;
  image::writeTiff(b, path("b.tif"), options);  // RGB only: alpha 1, as the EXR's
  const auto r = runVrf({"compare", a, path("b.tif"), "--space", "linear", "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto j = json(r);
  EXPECT_EQ(j["b"]["format"], "tiff");
  EXPECT_EQ(j["a"]["format"], "exr");
  EXPECT_EQ(j["rmse"].get<double>(), 1.0 / 64.0);
  EXPECT_NEAR(j["psnr"].get<double>(), 20.0 * std::log10(64.0), 1e-12);
  EXPECT_EQ(j["pixels_over_threshold"], 24 * 16);
  // The same file against the EXR it was made from: identical in either space.
  const auto same = json(runVrf({"compare", path("b.exr"), path("b.tif"), "--json"}));
  EXPECT_EQ(same["rmse"], 0.0);
  EXPECT_TRUE(same["psnr"].is_null());
}

TEST_F(CompareCli, EightBitTiffIsDisplayCodesLikePng) {
  // Black opaque EXR against an 8/16-bit TIFF that is black except every fourth row white, in
  // display space: MSE = 1/4, so RMSE = 1/2 and PSNR = 10 log10(4) dB, whatever the bit depth.
  image::Image black(20, 12);
  black.fill(3, 1.0f);
  image::writeExr(black, path("black.exr"));
  image::Image shot(20, 12, {"R", "G", "B"});
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 20; ++x)
      for (int c = 0; c < 3; ++c) shot.at(x, y, c) = y % 4 == 0 ? 1.0f : 0.0f;
  for (const int bits : {8, 16}) {
    image::TiffWriteOptions options;
    options.bitsPerSample = bits;
    image::writeTiff(shot, path("shot.tif"), options);
    const auto r = runVrf({"compare", path("black.exr"), path("shot.tif"), "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = json(r);
    EXPECT_EQ(j["rmse"].get<double>(), 0.5) << bits;
    EXPECT_NEAR(j["psnr"].get<double>(), 10.0 * std::log10(4.0), 1e-12) << bits;
    EXPECT_EQ(j["max_abs_difference"].get<double>(), 1.0);
    EXPECT_EQ(j["pixels_over_threshold"], 20 * 3);
  }
  // A corrupt TIFF is a one-line error, exit 1.
  std::ofstream(path("bad.tif"), std::ios::binary) << std::string("II*\0\x08\0\0\0\xff\xff", 10);
  const auto bad = runVrf({"compare", path("black.exr"), path("bad.tif")});
  EXPECT_EQ(bad.exitCode, 1);
  EXPECT_TRUE(isOneLine(bad.err)) << bad.err;
  EXPECT_NE(bad.err.find("bad.tif: "), std::string::npos) << bad.err;
}

TEST_F(CompareCli, CameraConvertVisItToParaViewAndBack) {
  const std::string view = write("view.json", R"({"viewNormal": [0, -1, 0], "focus": [0, 0, 0.5],
      "viewUp": [0, 0, 1], "viewAngle": 30, "parallelScale": 2, "nearPlane": -3, "farPlane": 4,
      "imageZoom": 1, "perspective": 1})");
  const auto pv = runVrf({"camera", "convert", view, "--from", "visit", "--to", "paraview"});
  ASSERT_EQ(pv.exitCode, 0) << pv.err;
  const auto c = json(pv);
  EXPECT_NEAR(c["CameraPosition"][1].get<double>(), -2.0 / std::tan(std::numbers::pi / 12.0), 1e-12);
  EXPECT_EQ(c["CameraViewAngle"], 30.0);
  EXPECT_EQ(c["CameraParallelProjection"], 0);

  // VisIt -> vrf -> VisIt through files.
  ASSERT_EQ(runVrf({"camera", "convert", view, "--from", "visit", "--to", "vrf", "-o", path("cam.json")}).exitCode, 0);
  const auto back = runVrf({"camera", "convert", path("cam.json"), "--from", "vrf", "--to", "visit"});
  ASSERT_EQ(back.exitCode, 0) << back.err;
  const auto v = json(back);
  EXPECT_NEAR(v["viewNormal"][1].get<double>(), -1.0, 1e-12);
  EXPECT_NEAR(v["parallelScale"].get<double>(), 2.0, 1e-12);
  EXPECT_EQ(v["viewAngle"], 30.0);

  ASSERT_EQ(runVrf({"camera", "convert", view, "--from", "visit", "--to", "paraview", "-o", path("c.pvcc")}).exitCode, 0);
  const auto fromPvcc = runVrf({"camera", "convert", path("c.pvcc"), "--from", "paraview", "--to", "vrf"});
  ASSERT_EQ(fromPvcc.exitCode, 0) << fromPvcc.err;
  EXPECT_EQ(json(fromPvcc)["projection"], "perspective");
  ASSERT_EQ(runVrf({"camera", "convert", view, "--from", "visit", "--to", "visit", "-o", path("v.py")}).exitCode, 0);
  EXPECT_NE(readWholeFile(path("v.py")).find("v.nearPlane = -3\n"), std::string::npos);  // kept VisIt to VisIt
}

TEST_F(CompareCli, CameraConvertErrors) {
  const std::string pan = write("pan.json", R"({"imagePan": [0.1, 0]})");
  const auto r = runVrf({"camera", "convert", pan, "--from", "visit", "--to", "vrf"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(isOneLine(r.err)) << r.err;
  EXPECT_NE(r.err.find("pan.json: imagePan: "), std::string::npos) << r.err;
  EXPECT_EQ(runVrf({"camera", "convert", pan, "--from", "blender", "--to", "vrf"}).exitCode, 1);
  EXPECT_EQ(runVrf({"camera", "convert", pan, "--from", "visit", "--to", "vrf", "--format", "pvcc"}).exitCode, 1);
  const std::string parallel = write("up.json", R"({"CameraPosition": [0, 0, 5], "CameraViewUp": [0, 0, 1]})");
  const auto up = runVrf({"camera", "convert", parallel, "--from", "paraview", "--to", "vrf"});
  EXPECT_EQ(up.exitCode, 1);
  EXPECT_NE(up.err.find("up.json: converted camera: "), std::string::npos) << up.err;
}

}  // namespace
}  // namespace vrf
