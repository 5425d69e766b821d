#include "vrf/render/scene.h"

#include <cmath>
#include <cstdio>

#include "vrf/core/error.h"
#include "vrf/json/object_reader.h"
#include "vrf/json/strict_parser.h"
#include "vrf/render/frame_selection.h"

namespace vrf::render {
namespace {

using json::Json;
using json::ObjectReader;

constexpr const char* kSchemaHint = "(see docs/scene.md for the schema)";

// The names of each choice, shared by the parser and the documented defaults.
constexpr std::array<std::pair<const char*, VisualModel>, 3> kModels{
    {{"tensor", VisualModel::Tensor}, {"eigen", VisualModel::Eigen}, {"scalar", VisualModel::Scalar}}};
constexpr std::array<std::pair<const char*, orientation::Placement>, 2> kPlacements{
    {{"sample", orientation::Placement::Sample}, {"node", orientation::Placement::Node}}};
constexpr std::array<std::pair<const char*, Preset>, 2> kPresets{
    {{"physical", Preset::Physical}, {"paper2012", Preset::Paper2012}}};
constexpr std::array<std::pair<const char*, Projection>, 2> kProjections{
    {{"perspective", Projection::Perspective}, {"orthographic", Projection::Orthographic}}};
constexpr std::array<std::pair<const char*, accel::TraversalKind>, 2> kTraversals{
    {{"walk", accel::TraversalKind::FaceWalk}, {"all-hits", accel::TraversalKind::AllHits}}};
constexpr std::array<std::pair<const char*, LatticeOffset>, 2> kLatticeOffsets{
    {{"per-pixel", LatticeOffset::PerPixel}, {"fixed", LatticeOffset::Fixed}}};
constexpr std::array<std::pair<const char*, MeshOrder>, 2> kMeshOrders{
    {{"spatial", MeshOrder::Spatial}, {"none", MeshOrder::None}}};
constexpr std::array<std::pair<const char*, LightKind>, 2> kLights{
    {{"headlight", LightKind::Headlight}, {"directional", LightKind::Directional}}};
constexpr std::array<std::pair<const char*, EigenDirection>, 2> kEigenDirections{
    {{"half", EigenDirection::Half}, {"light", EigenDirection::Light}}};

void readInput(ObjectReader& root, InputDesc& input, const std::string& source) {
  const Json* v = root.get("input");
  if (!v) return;
  if (v->is_string()) {
    root.nameOrPath("input", input.file);
    return;
  }
  ObjectReader in(*v, "input", source, kSchemaHint);
  in.nameOrPath("file", input.file);
  in.nameOrPath("generator", input.generator);
  if (const Json* r = in.get("resolution")) {
    input.resolution.clear();
    const auto bad = [&] { in.fail("input.resolution", "must be a positive integer or an array of 3"); };
    if (r->is_number_integer()) {
      input.resolution.push_back(r->get<int>());
    } else if (r->is_array() && r->size() == 3) {
      for (const Json& e : *r) {
        if (!e.is_number_integer()) bad();
        input.resolution.push_back(e.get<int>());
      }
    } else {
      bad();
    }
    for (int n : input.resolution)
      if (n < 1) bad();
  }
  in.number("jitter", input.jitter, 0.0, 0.45);
  double seed = 1.0;
  in.number("seed", seed, 0.0, 9e15);
  input.seed = static_cast<std::uint64_t>(seed);
  if (const Json* p = in.get("parameters")) {
    if (!p->is_object()) in.fail("input.parameters", "must be an object of name: value");
    for (const auto& [key, value] : p->items()) {
      if (!value.is_primitive()) in.fail(in.keyPath("parameters") + "." + json::printable(key), "must be a number or a string");
      input.parameters[key] = value.is_string() ? value.get<std::string>() : value.dump();
    }
  }
  in.nameOrPath("velocity_array", input.velocityArray);
  in.nameOrPath("gradient_array", input.gradientArray);
  if (const Json* t = in.get("timesteps")) {
    if (!t->is_array()) in.fail("input.timesteps", "must be an array of file names");
    for (const Json& e : *t) {
      if (!e.is_string()) in.fail("input.timesteps", "must be an array of file names");
      if (e.get_ref<const std::string&>().find('\0') != std::string::npos)
        in.fail("input.timesteps", "must not contain a NUL character (a name or path ends there), got \"" +
                                       json::printable(e.get_ref<const std::string&>()) + "\"");
      input.timesteps.push_back(e.get<std::string>());
    }
  }
  in.finish();
  if (input.file.empty() == input.generator.empty())
    in.fail("input", "give exactly one of input.file and input.generator");
}

void checkPointCount(const Json& points, const ObjectReader& tf, const char* key) {
  if (points.size() > kMaxTransferFunctionPoints)
    tf.fail(key, "at most " + std::to_string(kMaxTransferFunctionPoints) + " control points, got " +
                     std::to_string(points.size()));
}

std::vector<std::array<double, 4>> readColorPoints(const Json& v, const ObjectReader& tf) {
  std::vector<std::array<double, 4>> points;
  if (!v.is_array()) tf.fail("transfer_function.colors", "must be an array of [value, r, g, b]");
  checkPointCount(v, tf, "transfer_function.colors");
  for (const Json& e : v) {
    if (!e.is_array() || e.size() != 4) tf.fail("transfer_function.colors", "must be an array of [value, r, g, b]");
    std::array<double, 4> p{};
    for (std::size_t i = 0; i < 4; ++i) {
      if (!e[i].is_number()) tf.fail("transfer_function.colors", "must be an array of [value, r, g, b]");
      p[i] = e[i].get<double>();
    }
    if (!points.empty() && p[0] < points.back()[0]) tf.fail("transfer_function.colors", "values must increase");
    points.push_back(p);
  }
  return points;
}

std::vector<std::array<double, 2>> readOpacityPoints(const Json& v, const ObjectReader& tf) {
  std::vector<std::array<double, 2>> points;
  const char* what = "must be an array of [value, opacity] with opacity in [0, 1]";
  if (!v.is_array()) tf.fail("transfer_function.opacities", what);
  checkPointCount(v, tf, "transfer_function.opacities");
  for (const Json& e : v) {
    if (!e.is_array() || e.size() != 2 || !e[0].is_number() || !e[1].is_number())
      tf.fail("transfer_function.opacities", what);
    const std::array<double, 2> p{e[0].get<double>(), e[1].get<double>()};
    if (p[1] < 0.0 || p[1] > 1.0) tf.fail("transfer_function.opacities", what);
    if (!points.empty() && p[0] < points.back()[0]) tf.fail("transfer_function.opacities", "values must increase");
    points.push_back(p);
  }
  return points;
}

/// Sets json[a][b]... = value for a dotted key.
void applyOverride(Json& root, const std::string& assignment, const std::string& source) {
  // The document is serialised into the EXR header, and JSON text is UTF-8: a byte that is not
  // would make that fail far from its cause. (Parsed values are checked by the parser itself.)
  if (const std::size_t bad = json::firstInvalidUtf8(assignment); bad != std::string::npos)
    throwInputError(source, "--set", "byte " + std::to_string(bad + 1) + " of the argument is not UTF-8");
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throwInputError(source, "--set " + assignment, "expected key=value");
  const std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  // Bare words are strings: --set model=eigen. Too deep, duplicate keys and overflow still fail.
  std::optional<Json> parsed = json::parseStrictIfJson(text, source + ": --set " + key);
  Json value = parsed ? std::move(*parsed) : Json(text);
  Json* node = &root;
  std::size_t start = 0;
  for (int depth = 1;; ++depth) {
    if (depth > json::kMaxNestingDepth)
      throwInputError(source, "--set " + json::printable(key), "more than " + std::to_string(json::kMaxNestingDepth) + " key components");
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throwInputError(source, "--set " + assignment, "empty key component");
    if (node->is_null()) *node = Json::object();
    if (!node->is_object()) {
      if (node->is_string() && node == &root["input"]) {  // "input": "file" -> {"file": ...}
        *node = Json{{"file", node->get<std::string>()}};
      } else {
        throwInputError(source, "--set " + key, "'" + part + "' is below a value that is not an object");
      }
    }
    if (dot == std::string::npos) {
      (*node)[part] = value;
      return;
    }
    node = &(*node)[part];
    start = dot + 1;
  }
}

/// "1e-8", "0.995", "20": the shortest text that reads back as the default.
std::string numberText(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  std::string s = text;
  for (const char* padded : {"e-0", "e+0"})
    if (const auto at = s.find(padded); at != std::string::npos) s.erase(at + 2, 1);
  if (const auto at = s.find("e+"); at != std::string::npos) s.erase(at + 1, 1);
  return s;
}
template <std::size_t N>
std::string arrayText(const std::array<double, N>& values) {
  std::string s = "`[";
  for (std::size_t i = 0; i < N; ++i) s += (i ? ", " : "") + numberText(values[i]);
  return s + "]`";
}
std::string vec3Text(const Vec3d& v) { return arrayText(std::array<double, 3>{v.x(), v.y(), v.z()}); }
std::string quoted(const std::string& text) { return "`\"" + text + "\"`"; }
std::string flag(bool b) { return b ? "true" : "false"; }
template <typename Enum, std::size_t N>
std::string nameOf(const std::array<std::pair<const char*, Enum>, N>& names, Enum value) {
  for (const auto& [name, v] : names)
    if (v == value) return quoted(name);
  return "?";
}

std::vector<SceneKey> makeSceneKeys() {
  const SceneDesc d;
  const CameraDesc& c = d.camera.desc;
  const OpticsSettings& o = d.optics;
  return {
      {"input", "— (required)", "a mesh file path (string), or an object:"},
      {"input.file", "—",
       "mesh file (`.vtk`, `.vtu`, `.pvtu`, `.vtm`) or time series (`.pvd`, `.vtk.series`, `.vtu.series`, `.vtm.series`: "
       "one frame per file in time order, `vrf/time` in each EXR header; so does an EnSight `.case`, Exodus II or CGNS "
       "file storing several time steps, one frame per step); a relative path is relative to the scene file's directory "
       "(`vrf render SCENE --input FILE` takes FILE relative to the current directory)"},
      {"input.generator", "—", "built-in analytic dataset instead of a file: a `vrf generate` flow name"},
      {"input.resolution", "generator default",
       "integer or `[n1, n2, n3]` cells per axis (annulus: radial, azimuthal, axial)"},
      {"input.jitter", numberText(d.input.jitter), "random node jitter, fraction of the local cell size, [0, 0.45]"},
      {"input.seed", std::to_string(d.input.seed), "jitter seed"},
      {"input.parameters", "`{}`", "flow parameters (numbers or strings), as for `vrf generate --param`"},
      {"input.velocity_array", "automatic",
       "point (or cell) array holding the velocity; without it, the first 3-component array named `velocity`, "
       "`U`, `vel` or `V` in any case (`Velocity`, OpenFOAM's `U`, `u`, ...), point data before cell data, else "
       "the only 3-component point (else cell) array; two candidates are an error that lists them. Cell data is "
       "converted to point data like ParaView's Cell Data to Point Data: each node gets the plain (unweighted) "
       "average of the cells that use it (a note on stderr says so)"},
      {"input.gradient_array", quoted(d.input.gradientArray),
       "9-component point array to use as the velocity gradient instead of computing it"},
      {"input.timesteps", "`[]`", "further files with the same mesh: one frame each, the BVH is built once"},
      {"mesh.reorder", nameOf(kMeshOrders, d.mesh.reorder),
       "`spatial`: cells renumbered along a Morton curve of their centroids and nodes in order of first use, "
       "after reading (faster rays: neighbours close in memory; images equal to `none` up to float round-off); "
       "`none`: the file's order. One-process renders and `vrf prepare` only (the cache stores the order it "
       "was prepared with); distributed ranks keep the file's order"},
      {"model", nameOf(kModels, d.model),
       "`tensor` (Barth & Burns), `eigen` (Hecht et al.) or `scalar` (volume rendering of a point array)"},
      {"placement", nameOf(kPlacements, d.placement),
       "eigen method: `sample` (classify the interpolated gradient at every sample) or `node` (classify at "
       "nodes, interpolate; the 2012 paper's way)"},
      {"preset", nameOf(kPresets, d.preset),
       "`physical` (extinction per unit length from projected flake area) or `paper2012` (opacity = abs(n·v) "
       "per sample as in Navratil et al. 2012)"},
      {"camera.position", "auto",
       "give both `camera.position` and `camera.focal_point` or neither; neither frames the mesh bounds like "
       "ParaView's reset camera, looking along +y (`vrf info --json` prints the result)"},
      {"camera.focal_point", "auto", "see `camera.position`"},
      {"camera.view_up", vec3Text(c.viewUp), ""},
      {"camera.view_angle", numberText(c.viewAngle), "vertical view angle in degrees (perspective)"},
      {"camera.parallel_scale", "auto / " + numberText(c.parallelScale),
       "half the view height in world units (orthographic); auto when the camera is automatic"},
      {"camera.projection", nameOf(kProjections, c.projection), "or `\"orthographic\"`"},
      {"image.width", std::to_string(d.image.width), "pixels"},
      {"image.height", std::to_string(d.image.height), "pixels"},
      {"image.half", flag(d.image.half), "RGBA as half floats in the EXR"},
      {"image.depth", flag(d.image.depthChannel),
       "extra EXR channel `depth`: t of the first sample where the accumulated opacity passes "
       "`image.depth_threshold`"},
      {"image.depth_threshold", numberText(d.image.depthThreshold), "accumulated opacity that defines the depth"},
      {"image.sample_count", flag(d.image.sampleCountChannel), "extra EXR channel `samples`"},
      {"image.exposure", "auto",
       "PNG preview exposure in stops (the EXR stays linear); auto puts the 99th percentile of the luminance "
       "inside the mesh (A > 0) at linear 0.8 (code 231), decided on the first frame; the EXR header's "
       "`vrf/preview_exposure` holds the value used"},
      {"image.png", flag(d.image.png), "write a PNG preview next to the EXR"},
      {"sampling.step", "auto",
       "sample spacing Δs in world units; auto = half the mean cell edge (`vrf info --json`: `default_step`)"},
      {"sampling.traversal", nameOf(kTraversals, d.sampling.traversal),
       "`walk` (face-neighbour walk) or `all-hits` (Embree enumerates every cell)"},
      {"sampling.lattice", nameOf(kLatticeOffsets, d.sampling.lattice),
       "`per-pixel`: a ray's samples at t_k = (k + o)·Δs with o in [0, 1) a hash of its pixel (no wood-grain "
       "rings where the lattice cuts thin layers); `fixed`: o = 1/2 for every ray"},
      {"sampling.early_termination", numberText(d.sampling.earlyTermination), "stop a ray at this accumulated opacity"},
      {"light.type", nameOf(kLights, d.light.kind),
       "or `\"headlight\"` (from the camera); the default `light.direction` lights the automatic camera's view "
       "from above and in front"},
      {"light.direction", vec3Text(d.light.direction), "toward the light (directional)"},
      {"light.intensity", numberText(d.light.intensity), ""},
      {"optics.sigma0", "auto",
       "extinction of facing flakes (1/length); auto = " + numberText(kDefaultOpticalDepth) +
           " / smallest bounds extent (semi-opaque: a ray sees into the flow)"},
      {"optics.albedo", arrayText(o.albedo), "flake colour"},
      {"optics.ambient", numberText(o.ambient), "k_a"},
      {"optics.diffuse", numberText(o.diffuse), "k_d"},
      {"optics.specular", numberText(o.specular), "k_s"},
      {"optics.shininess", numberText(o.shininess), "p, the glossy lobe's exponent"},
      {"optics.background", arrayText(o.background), "applied once after compositing"},
      {"optics.eigen_direction", nameOf(kEigenDirections, o.eigenDirection),
       "reference direction d̂ of the eigen-method intensities: `half` or `light`"},
      {"optics.alignment_shear", "auto", "s0 of the tensor confidence weight; auto = 1e-3 · max abs(n)"},
      {"optics.epsilon_u", numberText(o.epsilonU), "degeneracy control (docs/model.md §1.2, §2.6)"},
      {"optics.epsilon_j", numberText(o.epsilonJ), "degeneracy control (docs/model.md §1.2, §2.6)"},
      {"optics.tau", numberText(o.tau), "degeneracy control (docs/model.md §1.2, §2.6)"},
      {"transfer_function.array", "speed",
       "scalar mode: point array, or cell array converted to point data as for the velocity (default: velocity "
       "magnitude)"},
      {"transfer_function.component", std::to_string(d.transferFunction.component),
       "component of a multi-component array; -1 = magnitude"},
      {"transfer_function.colors", "grey ramp over the range",
       "`[[value, r, g, b], ...]`, values increasing; at most " + std::to_string(kMaxTransferFunctionPoints) +
           " points"},
      {"transfer_function.opacities", "linear ramp 0→1 over the range",
       "`[[value, opacity], ...]`, values increasing; at most " + std::to_string(kMaxTransferFunctionPoints) +
           " points"},
      {"transfer_function.unit_distance", "twice the default step (the mean of each cell's shortest edge)",
       "ParaView's scalar opacity unit distance"},
      {"frames.orbit", std::to_string(d.frames.orbitFrames),
       "render N frames orbiting the focal point about view-up (`out_0000.exr` ...)"},
      {"frames.orbit_degrees", numberText(d.frames.orbitDegrees), "total orbit angle"},
      {"frames.select", "all frames",
       "`\"A:B[:S]\"`: render only frames A, A+S, ... before B of the sequence (timesteps, time series or orbit), "
       "as a Python slice (either bound may be left out, negative counts from the end; `\"A\"` is frame A alone); "
       "outputs keep their frame numbers; `vrf render --frames` sets it"},
      {"output", quoted(d.output), "EXR path; the PNG preview gets the same name with `.png`"},
      {"threads", std::to_string(d.threads), "TBB threads (0 = all cores); `--threads` overrides"},
  };
}

}  // namespace

const std::vector<SceneKey>& sceneKeys() {
  static const std::vector<SceneKey> keys = makeSceneKeys();
  return keys;
}

std::string sceneKeysMarkdown() {
  std::string table = "| key | default | meaning |\n|---|---|---|\n";
  for (const SceneKey& k : sceneKeys()) table += "| `" + k.key + "` | " + k.defaultText + " | " + k.meaning + " |\n";
  return table;
}

std::string defaultSceneJson() {
  return R"({
  "input": {"generator": "wavy-vortex", "resolution": [16, 192, 64]},
  "model": "tensor",
  "camera": {"projection": "orthographic"},
  "image": {"width": 512, "height": 512},
  "output": "out/default.exr"
})";
}

SceneDesc parseScene(const std::string& jsonText, const std::string& source,
                     const std::vector<std::string>& overrides) {
  Json root = json::parseStrict(jsonText, source);
  if (!root.is_object()) throwInputError(source, "", "a scene must be a JSON object");
  for (const std::string& o : overrides) applyOverride(root, o, source);

  SceneDesc scene;
  scene.sourceText = root.dump();
  ObjectReader r(root, "", source, kSchemaHint);
  readInput(r, scene.input, source);
  {
    ObjectReader m = r.child("mesh");
    m.choice("reorder", scene.mesh.reorder, kMeshOrders);
    m.finish();
  }
  r.choice("model", scene.model, kModels);
  r.choice("placement", scene.placement, kPlacements);
  r.choice("preset", scene.preset, kPresets);
  r.nameOrPath("output", scene.output);
  r.integer("threads", scene.threads, 0, 4096);

  {
    ObjectReader c = r.child("camera");
    CameraDesc& d = scene.camera.desc;
    const bool pos = c.vec3("position", d.position);
    const bool focal = c.vec3("focal_point", d.focalPoint);
    if (pos != focal) c.fail("camera", "give both camera.position and camera.focal_point, or neither (auto-frame)");
    scene.camera.automatic = !pos;
    c.vec3("view_up", d.viewUp);
    c.number("view_angle", d.viewAngle, 1e-3, 179.0);
    c.number("parallel_scale", d.parallelScale, 1e-30, 1e30);
    c.choice("projection", d.projection, kProjections);
    c.finish();
    // Finite coordinates can still be too far apart for a double: the view direction would
    // normalise to zero and the camera report a misleading view_up problem.
    if (pos && !std::isfinite((d.position - d.focalPoint).norm()))
      c.fail("camera.position", "too far from camera.focal_point: their distance overflows a double");
  }
  {
    ObjectReader i = r.child("image");
    ImageSettings& s = scene.image;
    i.integer("width", s.width, 1, 32768);
    i.integer("height", s.height, 1, 32768);
    i.boolean("half", s.half);
    i.boolean("depth", s.depthChannel);
    i.number("depth_threshold", s.depthThreshold, 0.0, 1.0);
    i.boolean("sample_count", s.sampleCountChannel);
    if (double stops = 0.0; i.number("exposure", stops, -30.0, 30.0)) s.exposure = stops;
    i.boolean("png", s.png);
    i.finish();
  }
  {
    ObjectReader s = r.child("sampling");
    s.number("step", scene.sampling.step, 0.0, 1e30);
    s.choice("traversal", scene.sampling.traversal, kTraversals);
    s.choice("lattice", scene.sampling.lattice, kLatticeOffsets);
    s.number("early_termination", scene.sampling.earlyTermination, 0.0, 1.0);
    s.finish();
  }
  {
    ObjectReader l = r.child("light");
    l.choice("type", scene.light.kind, kLights);
    if (l.vec3("direction", scene.light.direction) && !(scene.light.direction.norm() > 0.0))
      l.fail("light.direction", "must be a non-zero vector");
    scene.light.direction.normalize();
    l.number("intensity", scene.light.intensity, 0.0, 1e6);
    l.finish();
  }
  {
    ObjectReader o = r.child("optics");
    OpticsSettings& s = scene.optics;
    o.number("sigma0", s.sigma0, 0.0, 1e30);
    o.numbers("albedo", s.albedo);
    o.number("ambient", s.ambient, 0.0, 1e3);
    o.number("diffuse", s.diffuse, 0.0, 1e3);
    o.number("specular", s.specular, 0.0, 1e3);
    o.number("shininess", s.shininess, 1.0, 1e4);
    o.numbers("background", s.background);
    o.choice("eigen_direction", s.eigenDirection, kEigenDirections);
    o.number("alignment_shear", s.alignmentShear, -1.0, 1e30);
    o.number("epsilon_u", s.epsilonU, 0.0, 1.0);
    o.number("epsilon_j", s.epsilonJ, 0.0, 1.0);
    o.number("tau", s.tau, 1e-6, 1.0);
    o.finish();
  }
  {
    ObjectReader t = r.child("transfer_function");
    TransferFunctionSettings& s = scene.transferFunction;
    t.nameOrPath("array", s.array);
    t.integer("component", s.component, -1, 8);
    if (const Json* v = t.get("colors")) s.colors = readColorPoints(*v, t);
    if (const Json* v = t.get("opacities")) s.opacities = readOpacityPoints(*v, t);
    t.number("unit_distance", s.unitDistance, 0.0, 1e30);
    t.finish();
  }
  {
    ObjectReader f = r.child("frames");
    f.integer("orbit", scene.frames.orbitFrames, 0, 100000);
    f.number("orbit_degrees", scene.frames.orbitDegrees, -36000.0, 36000.0);
    if (f.string("select", scene.frames.select)) (void)parseFrameSelection(scene.frames.select, source, "frames.select");
    f.finish();
  }
  r.finish();
  if (scene.input.file.empty() && scene.input.generator.empty())
    throwInputError(source, "input", "missing: give a mesh file or a generator");
  return scene;
}

}  // namespace vrf::render
