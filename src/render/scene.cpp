#include "vrf/render/scene.h"

#include <nlohmann/json.hpp>
#include <set>

#include "vrf/core/error.h"

namespace vrf::render {
namespace {

using Json = nlohmann::json;

/// Reads one JSON object, remembering which keys were used so that unknown keys are an error.
class ObjectReader {
 public:
  ObjectReader(const Json& object, std::string path, const std::string& source)
      : object_(object), path_(std::move(path)), source_(source) {
    if (!object.is_object()) fail(path_.empty() ? "scene" : path_, "must be a JSON object");
  }
  ~ObjectReader() = default;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throwInputError(source_, key, what);
  }
  std::string keyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  const Json* get(const std::string& key) {
    used_.insert(key);
    auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }

  void number(const std::string& key, double& out, double lo = -1e300, double hi = 1e300) {
    if (const Json* v = get(key)) {
      if (!v->is_number()) fail(keyPath(key), "must be a number");
      const double x = v->get<double>();
      if (!(x >= lo && x <= hi))
        fail(keyPath(key), "must be in [" + fmt(lo) + ", " + fmt(hi) + "], got " + fmt(x));
      out = x;
    }
  }
  void integer(const std::string& key, int& out, int lo, int hi) {
    if (const Json* v = get(key)) {
      if (!v->is_number_integer()) fail(keyPath(key), "must be an integer");
      const auto x = v->get<long long>();
      if (x < lo || x > hi)
        fail(keyPath(key), "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(x));
      out = static_cast<int>(x);
    }
  }
  void boolean(const std::string& key, bool& out) {
    if (const Json* v = get(key)) {
      if (!v->is_boolean()) fail(keyPath(key), "must be true or false");
      out = v->get<bool>();
    }
  }
  void string(const std::string& key, std::string& out) {
    if (const Json* v = get(key)) {
      if (!v->is_string()) fail(keyPath(key), "must be a string");
      out = v->get<std::string>();
    }
  }
  template <std::size_t N>
  bool vector(const std::string& key, std::array<double, N>& out) {
    const Json* v = get(key);
    if (!v) return false;
    if (!v->is_array() || v->size() != N) fail(keyPath(key), "must be an array of " + std::to_string(N) + " numbers");
    for (std::size_t i = 0; i < N; ++i) {
      if (!(*v)[i].is_number()) fail(keyPath(key), "must be an array of " + std::to_string(N) + " numbers");
      out[i] = (*v)[i].get<double>();
    }
    return true;
  }
  bool vec3(const std::string& key, Vec3d& out) {
    std::array<double, 3> a{};
    if (!vector(key, a)) return false;
    out = Vec3d(a[0], a[1], a[2]);
    return true;
  }
  template <typename Enum>
  void choice(const std::string& key, Enum& out, std::initializer_list<std::pair<const char*, Enum>> options) {
    const Json* v = get(key);
    if (!v) return;
    std::string allowed;
    for (const auto& [name, value] : options) {
      if (v->is_string() && v->get<std::string>() == name) {
        out = value;
        return;
      }
      allowed += (allowed.empty() ? "" : ", ") + std::string(name);
    }
    fail(keyPath(key), "must be one of " + allowed + ", got " + v->dump());
  }
  ObjectReader child(const std::string& key) {
    static const Json kEmpty = Json::object();
    const Json* v = get(key);
    return ObjectReader(v ? *v : kEmpty, keyPath(key), source_);
  }
  bool has(const std::string& key) const { return object_.contains(key); }

  /// Throws for the first key that no reader asked for.
  void finish() const {
    for (const auto& [key, value] : object_.items())
      if (!used_.count(key)) fail(keyPath(key), "unknown key (see docs/scene.md for the schema)");
  }

 private:
  static std::string fmt(double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", x);
    return text;
  }
  const Json& object_;
  std::string path_;
  const std::string& source_;
  std::set<std::string> used_;
};

void readInput(ObjectReader& root, InputDesc& input, const std::string& source) {
  const Json* v = root.get("input");
  if (!v) return;
  if (v->is_string()) {
    input.file = v->get<std::string>();
    return;
  }
  ObjectReader in(*v, "input", source);
  in.string("file", input.file);
  in.string("generator", input.generator);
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
    for (const auto& [key, value] : p->items())
      input.parameters[key] = value.is_string() ? value.get<std::string>() : value.dump();
  }
  in.string("velocity_array", input.velocityArray);
  in.string("gradient_array", input.gradientArray);
  if (const Json* t = in.get("timesteps")) {
    if (!t->is_array()) in.fail("input.timesteps", "must be an array of file names");
    for (const Json& e : *t) {
      if (!e.is_string()) in.fail("input.timesteps", "must be an array of file names");
      input.timesteps.push_back(e.get<std::string>());
    }
  }
  in.finish();
  if (input.file.empty() == input.generator.empty())
    in.fail("input", "give exactly one of input.file and input.generator");
}

std::vector<std::array<double, 4>> readColorPoints(const Json& v, const ObjectReader& tf) {
  std::vector<std::array<double, 4>> points;
  if (!v.is_array()) tf.fail("transfer_function.colors", "must be an array of [value, r, g, b]");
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
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throwInputError(source, "--set " + assignment, "expected key=value");
  const std::string key = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  Json value = Json::parse(text, nullptr, false);
  if (value.is_discarded()) value = text;  // bare words are strings: --set model=eigen
  Json* node = &root;
  std::size_t start = 0;
  while (true) {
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

}  // namespace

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
  Json root;
  try {
    root = Json::parse(jsonText);
  } catch (const Json::parse_error& e) {
    throwInputError(source, "byte " + std::to_string(e.byte), "invalid JSON");
  }
  if (!root.is_object()) throwInputError(source, "", "a scene must be a JSON object");
  for (const std::string& o : overrides) applyOverride(root, o, source);

  SceneDesc scene;
  scene.sourceText = root.dump();
  ObjectReader r(root, "", source);
  readInput(r, scene.input, source);
  r.choice("model", scene.model, {{"tensor", VisualModel::Tensor}, {"eigen", VisualModel::Eigen}, {"scalar", VisualModel::Scalar}});
  r.choice("placement", scene.placement, {{"sample", Placement::Sample}, {"node", Placement::Node}});
  r.choice("preset", scene.preset, {{"physical", Preset::Physical}, {"paper2012", Preset::Paper2012}});
  r.string("output", scene.output);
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
    c.choice("projection", d.projection, {{"perspective", Projection::Perspective}, {"orthographic", Projection::Orthographic}});
    c.finish();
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
    i.number("exposure", s.exposure, -30.0, 30.0);
    i.boolean("png", s.png);
    i.finish();
  }
  {
    ObjectReader s = r.child("sampling");
    s.number("step", scene.sampling.step, 0.0, 1e30);
    s.choice("traversal", scene.sampling.traversal, {{"walk", TraversalKind::FaceWalk}, {"all-hits", TraversalKind::AllHits}});
    s.number("early_termination", scene.sampling.earlyTermination, 0.0, 1.0);
    s.finish();
  }
  {
    ObjectReader l = r.child("light");
    l.choice("type", scene.light.kind, {{"headlight", LightKind::Headlight}, {"directional", LightKind::Directional}});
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
    o.vector("albedo", s.albedo);
    o.number("ambient", s.ambient, 0.0, 1e3);
    o.number("diffuse", s.diffuse, 0.0, 1e3);
    o.number("specular", s.specular, 0.0, 1e3);
    o.number("shininess", s.shininess, 1.0, 1e4);
    o.vector("background", s.background);
    o.choice("eigen_direction", s.eigenDirection, {{"half", EigenDirection::Half}, {"light", EigenDirection::Light}});
    o.number("alignment_shear", s.alignmentShear, -1.0, 1e30);
    o.number("epsilon_u", s.epsilonU, 0.0, 1.0);
    o.number("epsilon_j", s.epsilonJ, 0.0, 1.0);
    o.number("tau", s.tau, 1e-6, 1.0);
    o.finish();
  }
  {
    ObjectReader t = r.child("transfer_function");
    TransferFunctionSettings& s = scene.transferFunction;
    t.string("array", s.array);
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
    f.finish();
  }
  r.finish();
  if (scene.input.file.empty() && scene.input.generator.empty())
    throwInputError(source, "input", "missing: give a mesh file or a generator");
  return scene;
}

}  // namespace vrf::render
