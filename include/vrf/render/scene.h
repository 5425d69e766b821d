#pragma once
/// \file Scene description: everything a render needs, read from a JSON scene file and/or
/// `--set key=value` overrides. The defaults are the member initialisers below; sceneKeys() is the
/// one table of keys with those defaults and their meaning, and docs/scene.md's table is tested
/// to be exactly sceneKeysMarkdown(). Unknown keys are an error.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "vrf/accel/cell_traversal.h"
#include "vrf/gen/flow.h"
#include "vrf/orientation/orientation_model.h"
#include "vrf/render/camera.h"

namespace vrf::render {

enum class VisualModel { Tensor, Eigen, Scalar };
enum class Preset { Physical, Paper2012 };
enum class LightKind { Headlight, Directional };
enum class EigenDirection { Half, Light };

/// Where the mesh comes from: a file, or a built-in generator.
struct InputDesc {
  std::string file;                  ///< Mesh file (.vtk/.vtu/.pvtu); empty when a generator is used.
  std::string generator;             ///< Flow name for `vrf generate` (e.g. "wavy-vortex").
  std::vector<int> resolution;       ///< Generator resolution (1 or 3 values; empty = its default).
  double jitter = 0.0;
  std::uint64_t seed = 1;
  gen::FlowParameters parameters;
  std::string velocityArray;               ///< Array holding the velocity; empty = field/velocity_array.h's rule.
  std::string gradientArray;               ///< Use this 9-component point array as J instead of computing it.
  std::vector<std::string> timesteps;      ///< Further files with the same mesh (frame sequence).
};

/// How the mesh is laid out in memory before rendering (mesh/spatial_order.h).
enum class MeshOrder {
  Spatial,  ///< Cells along a Morton curve of their centroids, nodes in order of first use.
  None,     ///< The input's order.
};

struct MeshSettings {
  /// The file's order by default: the spatial order was not shown to pay end to end on this
  /// project's measurements (docs/performance.md, "Spatial order of cells and nodes").
  MeshOrder reorder = MeshOrder::None;
};

struct CameraSettings {
  CameraDesc desc;
  bool automatic = true;  ///< No camera.position/focal_point given: frame the mesh bounds.
};

struct ImageSettings {
  int width = 512;
  int height = 512;
  bool half = false;               ///< Store RGBA as half floats in the EXR.
  bool depthChannel = false;       ///< Add "depth": t of the first sample past depth_threshold.
  double depthThreshold = 0.5;
  bool sampleCountChannel = false; ///< Add "samples": samples taken per pixel.
  /// PNG preview exposure in stops; unset = automatic (image/auto_exposure.h), decided on the
  /// first frame and kept for the whole run so that a sequence does not flicker.
  std::optional<double> exposure;
  bool png = true;                 ///< Write a PNG preview beside the EXR.
};

/// Where a ray's sample lattice starts (sample_lattice.h).
enum class LatticeOffset {
  PerPixel,  ///< t_k = (k + o)·Δs, o a hash of the pixel in [0, 1): no wood-grain rings.
  Fixed,     ///< t_k = (k + 1/2)·Δs for every ray (vrf before 2026-12-17).
};

struct SamplingSettings {
  double step = 0.0;  ///< Δs in world units; 0 = half the mean cell edge.
  LatticeOffset lattice = LatticeOffset::PerPixel;
  accel::TraversalKind traversal = accel::TraversalKind::FaceWalk;
  double earlyTermination = 0.995;  ///< Stop a ray when accumulated opacity reaches this.
};

struct LightSettings {
  // Directional by default, from above and in front of the automatic camera (which looks along
  // +y with +z up): 30° from +z toward -y. Raking light shows the flakes' orientation as light
  // and shade; a headlight lights the flakes it sees face-on, the same ones that are most opaque,
  // and flattens the picture.
  LightKind kind = LightKind::Directional;
  Vec3d direction{0.0, -0.5, 0.8660254037844386};  ///< Toward the light (unit; directional only).
  double intensity = 1.0;
};

/// The default optical depth of facing flakes across the mesh's thinnest extent (optics.sigma0 =
/// this / extent). Low enough that a ray sees several layers of flakes before it is opaque (the
/// semi-opaque structure of a rheoscopic fluid, not its first skin; docs/model.md §3.3), high
/// enough that the structure is not lost in a uniform haze.
inline constexpr double kDefaultOpticalDepth = 10.0;

struct OpticsSettings {
  double sigma0 = 0.0;  ///< Extinction of facing flakes [1/length]; 0 = kDefaultOpticalDepth / shortest bounds extent.
  std::array<double, 3> albedo{0.90, 0.92, 0.95};
  double ambient = 0.1, diffuse = 0.6, specular = 0.3, shininess = 20.0;
  std::array<double, 3> background{0.0, 0.0, 0.0};
  EigenDirection eigenDirection = EigenDirection::Half;
  double alignmentShear = -1.0;  ///< s0 of the tensor confidence; < 0 = 1e-3 · max|n|.
  double epsilonU = 1e-8, epsilonJ = 1e-6, tau = 0.05;
};

/// Most control points a transfer function's colors or opacities may hold (a ramp needs a
/// handful; this keeps a hostile scene from holding millions).
inline constexpr std::size_t kMaxTransferFunctionPoints = 4096;

struct TransferFunctionSettings {
  std::string array;  ///< Point array for scalar mode; empty = speed (|velocity|).
  int component = -1; ///< -1 = magnitude for multi-component arrays.
  std::vector<std::array<double, 4>> colors;     ///< (value, r, g, b), increasing values.
  std::vector<std::array<double, 2>> opacities;  ///< (value, opacity), increasing values.
  double unitDistance = 0.0;  ///< ParaView's scalar opacity unit distance; 0 = mean cell edge.
};

struct FrameSettings {
  int orbitFrames = 0;        ///< > 0: render N frames orbiting the focal point about view-up.
  double orbitDegrees = 360.0;
  std::string select;         ///< "A:B[:S]": render only these frames of the sequence (frame_selection.h); empty = all.
};

/// The whole scene.
struct SceneDesc {
  InputDesc input;
  MeshSettings mesh;
  VisualModel model = VisualModel::Tensor;
  orientation::Placement placement = orientation::Placement::Sample;
  Preset preset = Preset::Physical;
  CameraSettings camera;
  ImageSettings image;
  SamplingSettings sampling;
  LightSettings light;
  OpticsSettings optics;
  TransferFunctionSettings transferFunction;
  FrameSettings frames;
  std::string output = "out/render.exr";
  int threads = 0;
  std::string sourceText;  ///< The JSON the scene was read from, with overrides applied.
};

/// Parses scene JSON text; `source` names it in errors ("<source>: <key>: <what>").
/// `overrides` are "dotted.key=value" strings applied on top (value parsed as JSON, or taken as a
/// string when it is not valid JSON).
SceneDesc parseScene(const std::string& jsonText, const std::string& source,
                     const std::vector<std::string>& overrides = {});

/// One documented scene key: its dotted name, its default as docs/scene.md shows it (computed from
/// a default SceneDesc, so the text cannot drift from the member initialisers) and its meaning.
struct SceneKey {
  std::string key;          ///< Dotted path, e.g. "optics.albedo".
  std::string defaultText;  ///< Markdown, e.g. "`[0.9, 0.92, 0.95]`", "auto", "— (required)".
  std::string meaning;      ///< Markdown.
};

/// Every key parseScene reads, in the order docs/scene.md lists them.
const std::vector<SceneKey>& sceneKeys();

/// The markdown table of sceneKeys() ("| key | default | meaning |" and one row per key), as
/// docs/scene.md holds it.
std::string sceneKeysMarkdown();

/// The built-in default scene (wavy vortex flow, tensor method) as JSON text.
std::string defaultSceneJson();

}  // namespace vrf::render
