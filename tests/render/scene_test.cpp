#include "vrf/render/scene.h"

#include <gtest/gtest.h>

#include <cmath>

#include "support/error_capture.h"

#include "vrf/core/error.h"

namespace vrf::render {
namespace {

std::string errorOf(const std::string& json, const std::vector<std::string>& overrides = {}) {
  const std::string error = test::inputErrorOf([&] { parseScene(json, "s.json", overrides); });
  return error == test::kNoInputError ? std::string() : error;
}

TEST(Scene, DefaultsWhenOnlyInputIsGiven) {
  const SceneDesc s = parseScene(R"({"input": "mesh.vtu"})", "s.json");
  EXPECT_EQ(s.input.file, "mesh.vtu");
  EXPECT_EQ(s.model, VisualModel::Tensor);
  EXPECT_EQ(s.placement, orientation::Placement::Sample);
  EXPECT_TRUE(s.camera.automatic);
  EXPECT_EQ(s.image.width, 512);
  EXPECT_DOUBLE_EQ(s.optics.ambient, 0.1);
  EXPECT_DOUBLE_EQ(s.optics.shininess, 20.0);
  EXPECT_EQ(s.light.kind, LightKind::Directional);
  EXPECT_NEAR((s.light.direction - Vec3d(0, -0.5, std::sqrt(0.75))).norm(), 0.0, 1e-15);
  EXPECT_FALSE(s.image.exposure.has_value());  // automatic preview exposure
  EXPECT_EQ(s.sampling.traversal, accel::TraversalKind::FaceWalk);
}

TEST(Scene, ReadsEveryDocumentedSection) {
  const SceneDesc s = parseScene(R"({
    "input": {"generator": "abc", "resolution": [4, 5, 6], "jitter": 0.1, "parameters": {"A": 1}},
    "model": "eigen", "placement": "node", "preset": "paper2012",
    "camera": {"position": [1, 2, 3], "focal_point": [0, 0, 0], "view_up": [0, 1, 0],
               "view_angle": 45, "parallel_scale": 2, "projection": "orthographic"},
    "image": {"width": 64, "height": 32, "half": true, "depth": true, "sample_count": true},
    "sampling": {"step": 0.01, "traversal": "all-hits"},
    "light": {"type": "directional", "direction": [0, 0, 2]},
    "optics": {"sigma0": 80, "albedo": [1, 0.5, 0.25], "eigen_direction": "light"},
    "transfer_function": {"array": "p", "colors": [[0, 0, 0, 1], [1, 1, 0, 0]],
                          "opacities": [[0, 0], [1, 0.5]], "unit_distance": 0.1},
    "frames": {"orbit": 12},
    "output": "a.exr", "threads": 2})",
                                 "s.json");
  EXPECT_EQ(s.input.generator, "abc");
  EXPECT_EQ(s.input.resolution, (std::vector<int>{4, 5, 6}));
  EXPECT_EQ(s.input.parameters.at("A"), "1");
  EXPECT_EQ(s.model, VisualModel::Eigen);
  EXPECT_EQ(s.placement, orientation::Placement::Node);
  EXPECT_EQ(s.preset, Preset::Paper2012);
  EXPECT_FALSE(s.camera.automatic);
  EXPECT_EQ(s.camera.desc.position, Vec3d(1, 2, 3));
  EXPECT_EQ(s.camera.desc.projection, Projection::Orthographic);
  EXPECT_DOUBLE_EQ(s.camera.desc.viewAngle, 45.0);
  EXPECT_TRUE(s.image.half);
  EXPECT_EQ(s.sampling.traversal, accel::TraversalKind::AllHits);
  EXPECT_EQ(s.light.direction, Vec3d(0, 0, 1));  // normalised
  EXPECT_EQ(s.optics.eigenDirection, EigenDirection::Light);
  ASSERT_EQ(s.transferFunction.opacities.size(), 2u);
  EXPECT_DOUBLE_EQ(s.transferFunction.opacities[1][1], 0.5);
  EXPECT_EQ(s.frames.orbitFrames, 12);
  EXPECT_EQ(s.threads, 2);
}

TEST(Scene, OverridesApplyOnTopAndParseAsJsonOrText) {
  const SceneDesc s = parseScene(R"({"input": "m.vtu"})", "s.json",
                                 {"model=eigen", "image.width=100", "camera.position=[0,-5,0]",
                                  "camera.focal_point=[0,0,0]", "input.velocity_array=U"});
  EXPECT_EQ(s.model, VisualModel::Eigen);
  EXPECT_EQ(s.image.width, 100);
  EXPECT_EQ(s.camera.desc.position, Vec3d(0, -5, 0));
  EXPECT_EQ(s.input.file, "m.vtu");
  EXPECT_EQ(s.input.velocityArray, "U");
}

TEST(Scene, ErrorsNameTheKeyAndTheProblem) {
  EXPECT_EQ(errorOf(R"({"input": "m.vtu", "camra": {}})"),
            "s.json: camra: unknown key (see docs/scene.md for the schema)");
  EXPECT_EQ(errorOf(R"({"input": "m.vtu", "camera": {"fov": 3}})"),
            "s.json: camera.fov: unknown key (see docs/scene.md for the schema)");
  EXPECT_EQ(errorOf(R"({"input": "m.vtu", "model": "vector"})"),
            "s.json: model: must be one of tensor, eigen, scalar, got \"vector\"");
  EXPECT_EQ(errorOf(R"({"input": "m.vtu", "image": {"width": 0}})"),
            "s.json: image.width: must be in [1, 32768], got 0");
  EXPECT_EQ(errorOf(R"({"input": "m.vtu", "camera": {"position": [1, 2]}})"),
            "s.json: camera.position: must be an array of 3 numbers");
  EXPECT_EQ(errorOf(R"({"model": "tensor"})"), "s.json: input: missing: give a mesh file or a generator");
  EXPECT_EQ(errorOf(R"({"input": "m.vtu",)"), "s.json: byte 19: invalid JSON");
  EXPECT_EQ(errorOf(R"({"input": "m.vtu"})", {"novalue"}), "s.json: --set novalue: expected key=value");
  EXPECT_EQ(errorOf(R"({"input": "m.vtu", "transfer_function": {"opacities": [[1, 0], [0, 1]]}})"),
            "s.json: transfer_function.opacities: values must increase");
}

TEST(Scene, HostileNestingIsRefusedWhileParsing) {
  // 100,000 levels used to crash (stack overflow in the recursive dump of the parsed document).
  const std::string deep = R"({"input": "m.vtu", "optics": )" + std::string(100000, '[') + std::string(100000, ']') + "}";
  EXPECT_EQ(errorOf(deep), "s.json: line 1, column 93: nested deeper than 64 levels");
  EXPECT_NE(errorOf(R"({"input": "m.vtu"})", {"optics.albedo=" + std::string(100000, '[')}).find("nested deeper than 64 levels"),
            std::string::npos);
  std::string longKey = "frames";
  for (int i = 0; i < 100; ++i) longKey += ".x";
  EXPECT_EQ(errorOf(R"({"input": "m.vtu"})", {longKey + "=1"}),
            "s.json: --set " + longKey + ": more than 64 key components");
}

TEST(Scene, NumbersOutOfRangeAreInputErrors) {
  EXPECT_EQ(errorOf(R"({"input": "m.vtu", "sampling": {"step": 1e400}})"),
            "s.json: sampling.step: number out of range: 1e400");
  EXPECT_EQ(errorOf(R"({"input": "m.vtu"})", {"sampling.step=1e400"}),
            "s.json: --set sampling.step: value: number out of range: 1e400");
}

TEST(Scene, DuplicateKeysAreRefused) {
  EXPECT_EQ(errorOf("{\"input\": \"a.vtu\",\n \"input\": \"b.vtu\"}"),
            "s.json: input: duplicate key (at line 1, column 2 and at line 2, column 2)");
  EXPECT_EQ(errorOf(R"({"input": "m.vtu", "image": {"width": 8, "width": 9}})"),
            "s.json: image.width: duplicate key (at line 1, column 30 and at line 1, column 42)");
}

TEST(Scene, TransferFunctionLengthIsCapped) {
  const auto ramp = [](std::size_t n) {
    std::string points;
    for (std::size_t i = 0; i < n; ++i) points += (i ? ", [" : "[") + std::to_string(i) + ", 0.5]";
    return R"({"input": "m.vtu", "transfer_function": {"opacities": [)" + points + "]}}";
  };
  EXPECT_EQ(parseScene(ramp(kMaxTransferFunctionPoints), "s.json").transferFunction.opacities.size(), 4096u);
  EXPECT_EQ(errorOf(ramp(kMaxTransferFunctionPoints + 1)),
            "s.json: transfer_function.opacities: at most 4096 control points, got 4097");
}

TEST(Scene, PathsWithNulAreRefusedInOneLine) {
  EXPECT_EQ(errorOf(R"({"input": "mesh\u0000.vtu"})"),
            "s.json: input: must not contain a NUL character (a name or path ends there), got \"mesh\\u0000.vtu\"");
  EXPECT_EQ(errorOf(R"({"input": {"file": "a\u0000b"}})"),
            "s.json: input.file: must not contain a NUL character (a name or path ends there), got \"a\\u0000b\"");
  EXPECT_EQ(errorOf(R"({"input": "m.vtu", "output": "o\u0000.exr"})"),
            "s.json: output: must not contain a NUL character (a name or path ends there), got \"o\\u0000.exr\"");
  EXPECT_EQ(errorOf(R"({"input": "m.vtu", "transfer_function": {"array": "p\u0000"}})"),
            "s.json: transfer_function.array: must not contain a NUL character (a name or path ends there), got \"p\\u0000\"");
  EXPECT_EQ(errorOf(R"({"input": {"file": "m.vtu", "timesteps": ["t\u0000"]}})"),
            "s.json: input.timesteps: must not contain a NUL character (a name or path ends there), got \"t\\u0000\"");
}

TEST(Scene, OverridesThatAreNotUtf8AreRefused) {
  // Found by scene_fuzz: such a key reached the serialisation for the EXR header and escaped as a
  // library exception. Scene files themselves are checked by the parser.
  EXPECT_EQ(errorOf(R"({"input": "m.vtu"})", {"image.w\xa1=3"}), "s.json: --set: byte 8 of the argument is not UTF-8");
  EXPECT_EQ(errorOf(R"({"input": "m.vtu"})", {"output=o\xc0\xaf.exr"}), "s.json: --set: byte 9 of the argument is not UTF-8");
  EXPECT_EQ(errorOf("{\"input\": \"m\xa1.vtu\"}").rfind("s.json: byte ", 0), 0u);
}

TEST(Scene, CameraDistanceOverflowIsReportedAsSuch) {
  // 1e308 is a finite double, but its distance to the focal point is not: this used to surface
  // as "view_up must not be parallel" when the camera normalised the view direction to zero.
  EXPECT_EQ(errorOf(R"({"input": "m.vtu", "camera": {"position": [1e308, 1e308, 0], "focal_point": [0, 0, 0]}})"),
            "s.json: camera.position: too far from camera.focal_point: their distance overflows a double");
  EXPECT_NO_THROW(parseScene(R"({"input": "m.vtu", "camera": {"position": [1e150, 0, 0], "focal_point": [0, 0, 0]}})", "s.json"));
}

TEST(Scene, DefaultSceneParses) {
  const SceneDesc s = parseScene(defaultSceneJson(), "default");
  EXPECT_EQ(s.input.generator, "wavy-vortex");
  EXPECT_EQ(s.camera.desc.projection, Projection::Orthographic);
}

}  // namespace
}  // namespace vrf::render
