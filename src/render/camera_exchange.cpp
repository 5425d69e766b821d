#include "vrf/render/camera_exchange.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <pugixml.hpp>

#include "vrf/core/error.h"
#include "vrf/render/scene.h"

namespace vrf::render {
namespace {

using Json = nlohmann::ordered_json;

double radians(double degrees) { return degrees * std::numbers::pi / 180.0; }
double degrees(double radians) { return radians * 180.0 / std::numbers::pi; }

std::string fmt(double x) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", x);
  return text;
}

std::string fmtVec(const Vec3d& v, const char* open, const char* close) {
  return open + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + close;
}

Json jsonVec(const Vec3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

bool startsWithXml(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  return first != std::string_view::npos && text[first] == '<';
}

/// Reads the keys of one JSON object into typed destinations; unknown keys are an error.
class JsonFields {
 public:
  JsonFields(const nlohmann::json& object, std::string_view source) : object_(object), source_(source) {
    if (!object.is_object()) throwInputError(source_, "", "must be a JSON object");
  }

  void vec3(const std::string& key, Vec3d& out) {
    numbers(key, 3, [&](std::size_t i, double v) { out[static_cast<Eigen::Index>(i)] = v; });
  }
  void vec2(const std::string& key, std::array<double, 2>& out) {
    numbers(key, 2, [&](std::size_t i, double v) { out[i] = v; });
  }
  void number(const std::string& key, double& out) {
    if (const nlohmann::json* v = take(key)) {
      if (!v->is_number()) fail(key, "must be a number");
      out = v->get<double>();
      if (!std::isfinite(out)) fail(key, "must be finite");
    }
  }
  /// true / false, or 0 / 1 as VisIt's and ParaView's Python print them.
  void flag(const std::string& key, bool& out) {
    if (const nlohmann::json* v = take(key)) {
      if (v->is_boolean())
        out = v->get<bool>();
      else if (v->is_number_integer() && (v->get<long long>() == 0 || v->get<long long>() == 1))
        out = v->get<long long>() == 1;
      else
        fail(key, "must be true, false, 0 or 1");
    }
  }
  void finish() const {
    for (const auto& [key, value] : object_.items())
      if (!used_.count(key)) fail(key, "unknown key");
  }

 private:
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throwInputError(source_, key, what);
  }
  const nlohmann::json* take(const std::string& key) {
    used_[key] = true;
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }
  void numbers(const std::string& key, std::size_t n, const std::function<void(std::size_t, double)>& set) {
    const nlohmann::json* v = take(key);
    if (v == nullptr) return;
    const std::string what = "must be an array of " + std::to_string(n) + " finite numbers";
    if (!v->is_array() || v->size() != n) fail(key, what);
    for (std::size_t i = 0; i < n; ++i) {
      if (!(*v)[i].is_number() || !std::isfinite((*v)[i].get<double>())) fail(key, what);
      set(i, (*v)[i].get<double>());
    }
  }

  const nlohmann::json& object_;
  std::string source_;
  std::map<std::string, bool> used_;
};

nlohmann::json parseJson(std::string_view text, std::string_view source) {
  nlohmann::json root = nlohmann::json::parse(text, nullptr, false);
  if (root.is_discarded()) throwInputError(source, "", "not valid JSON or XML");
  return root;
}

pugi::xml_document parseXml(std::string_view text, std::string_view source) {
  pugi::xml_document doc;
  const pugi::xml_parse_result result = doc.load_buffer(text.data(), text.size());
  if (!result)
    throwInputError(source, "offset " + std::to_string(result.offset), std::string("XML: ") + result.description());
  return doc;
}

/// The whitespace-separated numbers of an XML text, exactly `n` of them.
std::vector<double> xmlNumbers(std::string_view text, std::size_t n, std::string_view source,
                               const std::string& place) {
  std::vector<double> values;
  std::string copy(text);
  const char* p = copy.c_str();
  while (true) {
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p) break;
    values.push_back(v);
    p = end;
  }
  const bool onlySpace = std::string_view(p).find_first_not_of(" \t\r\n") == std::string_view::npos;
  if (values.size() != n || !onlySpace)
    throwInputError(source, place, "expected " + std::to_string(n) + " numbers, got \"" + copy + "\"");
  for (double v : values)
    if (!std::isfinite(v)) throwInputError(source, place, "numbers must be finite");
  return values;
}

void checkPositive(double value, std::string_view source, const char* place) {
  if (!(value > 0.0)) throwInputError(source, place, "must be positive, got " + fmt(value));
}

VisItView3D visItFromJson(const nlohmann::json& root, std::string_view source) {
  const nlohmann::json& object =
      root.is_object() && root.contains("View3DAttributes") ? root["View3DAttributes"] : root;
  VisItView3D v;
  JsonFields f(object, source);
  f.vec3("viewNormal", v.viewNormal);
  f.vec3("focus", v.focus);
  f.vec3("viewUp", v.viewUp);
  f.number("viewAngle", v.viewAngle);
  f.number("parallelScale", v.parallelScale);
  f.number("nearPlane", v.nearPlane);
  f.number("farPlane", v.farPlane);
  f.vec2("imagePan", v.imagePan);
  f.number("imageZoom", v.imageZoom);
  f.flag("perspective", v.perspective);
  f.number("eyeAngle", v.eyeAngle);
  f.flag("centerOfRotationSet", v.centerOfRotationSet);
  f.vec3("centerOfRotation", v.centerOfRotation);
  f.flag("axis3DScaleFlag", v.axis3DScaleFlag);
  f.vec3("axis3DScales", v.axis3DScales);
  f.vec3("shear", v.shear);
  f.flag("windowValid", v.windowValid);
  f.finish();
  return v;
}

VisItView3D visItFromXml(std::string_view text, std::string_view source) {
  const pugi::xml_document doc = parseXml(text, source);
  const pugi::xml_node object = doc.select_node("//Object[@name='View3DAttributes']").node();
  if (!object) throwInputError(source, "", "no <Object name=\"View3DAttributes\"> element");
  VisItView3D v;
  const auto field = [&](const char* name, std::size_t n, const std::function<void(const std::vector<double>&)>& set) {
    const pugi::xml_node node = object.find_child_by_attribute("Field", "name", name);
    if (!node) return;  // VisIt omits fields that have their default value
    const std::string place = std::string("View3DAttributes.") + name;
    const std::string_view content = node.child_value();
    if (std::string_view(node.attribute("type").value()) == "bool") {
      const std::string word(content.substr(0, content.find_last_not_of(" \t\r\n") + 1));
      const std::string trimmed = word.substr(std::min(word.size(), word.find_first_not_of(" \t\r\n")));
      if (trimmed != "true" && trimmed != "false")
        throwInputError(source, place, "expected true or false, got \"" + trimmed + "\"");
      set({trimmed == "true" ? 1.0 : 0.0});
      return;
    }
    set(xmlNumbers(content, n, source, place));
  };
  const auto vec3 = [](Vec3d& out) { return [&out](const std::vector<double>& x) { out = Vec3d(x[0], x[1], x[2]); }; };
  const auto scalar = [](double& out) { return [&out](const std::vector<double>& x) { out = x[0]; }; };
  const auto flag = [](bool& out) { return [&out](const std::vector<double>& x) { out = x[0] != 0.0; }; };
  field("viewNormal", 3, vec3(v.viewNormal));
  field("focus", 3, vec3(v.focus));
  field("viewUp", 3, vec3(v.viewUp));
  field("viewAngle", 1, scalar(v.viewAngle));
  field("parallelScale", 1, scalar(v.parallelScale));
  field("nearPlane", 1, scalar(v.nearPlane));
  field("farPlane", 1, scalar(v.farPlane));
  field("imagePan", 2, [&](const std::vector<double>& x) { v.imagePan = {x[0], x[1]}; });
  field("imageZoom", 1, scalar(v.imageZoom));
  field("perspective", 1, flag(v.perspective));
  field("eyeAngle", 1, scalar(v.eyeAngle));
  field("centerOfRotationSet", 1, flag(v.centerOfRotationSet));
  field("centerOfRotation", 3, vec3(v.centerOfRotation));
  field("axis3DScaleFlag", 1, flag(v.axis3DScaleFlag));
  field("axis3DScales", 3, vec3(v.axis3DScales));
  field("shear", 3, vec3(v.shear));
  field("windowValid", 1, flag(v.windowValid));
  return v;
}

ParaViewCamera paraViewFromJson(const nlohmann::json& root, std::string_view source) {
  ParaViewCamera c;
  JsonFields f(root, source);
  f.vec3("CameraPosition", c.position);
  f.vec3("CameraFocalPoint", c.focalPoint);
  f.vec3("CameraViewUp", c.viewUp);
  f.number("CameraViewAngle", c.viewAngle);
  f.number("CameraParallelScale", c.parallelScale);
  f.flag("CameraParallelProjection", c.parallelProjection);
  f.finish();
  return c;
}

ParaViewCamera paraViewFromPvcc(std::string_view text, std::string_view source) {
  const pugi::xml_document doc = parseXml(text, source);
  const pugi::xml_node proxy = doc.select_node("//PVCameraConfiguration/Proxy").node();
  if (!proxy) throwInputError(source, "", "no <PVCameraConfiguration><Proxy> element");
  ParaViewCamera c;
  const auto property = [&](const char* name, std::size_t n) {
    std::vector<double> values;
    const pugi::xml_node node = proxy.find_child_by_attribute("Property", "name", name);
    if (!node) return values;
    const std::string place = std::string("Property ") + name;
    values.assign(n, std::nan(""));
    for (const pugi::xml_node element : node.children("Element")) {
      const long long index = element.attribute("index").as_llong(-1);
      if (index < 0 || static_cast<std::size_t>(index) >= n)
        throwInputError(source, place, "Element index must be in [0, " + std::to_string(n) + ")");
      values[static_cast<std::size_t>(index)] =
          xmlNumbers(element.attribute("value").value(), 1, source, place)[0];
    }
    for (double v : values)
      if (std::isnan(v)) throwInputError(source, place, "needs " + std::to_string(n) + " Element values");
    return values;
  };
  const auto vec3 = [&](const char* name, Vec3d& out) {
    if (const auto x = property(name, 3); !x.empty()) out = Vec3d(x[0], x[1], x[2]);
  };
  vec3("CameraPosition", c.position);
  vec3("CameraFocalPoint", c.focalPoint);
  vec3("CameraViewUp", c.viewUp);
  if (const auto x = property("CameraViewAngle", 1); !x.empty()) c.viewAngle = x[0];
  if (const auto x = property("CameraParallelScale", 1); !x.empty()) c.parallelScale = x[0];
  if (const auto x = property("CameraParallelProjection", 1); !x.empty()) c.parallelProjection = x[0] != 0.0;
  return c;
}

}  // namespace

CameraDesc toCameraDesc(const VisItView3D& view, std::string_view source) {
  const double normalLength = view.viewNormal.norm();
  if (!(normalLength > 0.0)) throwInputError(source, "viewNormal", "must be a non-zero vector");
  if (!(view.viewAngle > 0.0 && view.viewAngle < 180.0))
    throwInputError(source, "viewAngle", "must be in (0, 180) degrees, got " + fmt(view.viewAngle));
  checkPositive(view.parallelScale, source, "parallelScale");
  checkPositive(view.imageZoom, source, "imageZoom");
  if (view.imagePan[0] != 0.0 || view.imagePan[1] != 0.0)
    throwInputError(source, "imagePan",
                    "a non-zero image pan (an off-axis window shift) is not supported: pan the camera "
                    "itself in VisIt, or set imagePan to (0, 0)");
  if (view.shear != Vec3d(0.0, 0.0, 1.0))
    throwInputError(source, "shear", "an oblique (sheared) projection is not supported");
  if (view.axis3DScaleFlag && view.axis3DScales != Vec3d(1.0, 1.0, 1.0))
    throwInputError(source, "axis3DScales", "3D axis scaling is not supported");
  const Vec3d normal = view.viewNormal / normalLength;
  if (!(normal.cross(view.viewUp).norm() > 1e-9 * view.viewUp.norm()))
    throwInputError(source, "viewUp", "must be non-zero and not parallel to viewNormal");

  const double halfTan = std::tan(radians(view.viewAngle) / 2.0);
  CameraDesc desc;
  desc.focalPoint = view.focus;
  desc.position = view.focus + normal * (view.parallelScale / halfTan);
  desc.viewUp = view.viewUp;
  // The zoom scales the projected image: the visible half-height shrinks by the zoom.
  desc.viewAngle = view.imageZoom == 1.0 ? view.viewAngle : 2.0 * degrees(std::atan(halfTan / view.imageZoom));
  desc.parallelScale = view.parallelScale / view.imageZoom;
  desc.projection = view.perspective ? Projection::Perspective : Projection::Orthographic;
  return desc;
}

VisItView3D toVisItView(const CameraDesc& desc, const VisItView3D* base) {
  VisItView3D v = base != nullptr ? *base : VisItView3D{};
  const Vec3d offset = desc.position - desc.focalPoint;
  const double distance = offset.norm();
  if (!(distance > 0.0) || !std::isfinite(distance))
    throwInputError("camera", "camera.focal_point", "must differ from camera.position");
  const double zoom = v.imageZoom > 0.0 ? v.imageZoom : 1.0;
  v.imageZoom = zoom;
  v.viewNormal = offset / distance;
  v.focus = desc.focalPoint;
  v.viewUp = desc.viewUp;
  v.perspective = desc.projection == Projection::Perspective;
  if (v.perspective) {
    const double halfTan = std::tan(radians(desc.viewAngle) / 2.0) * zoom;
    v.viewAngle = zoom == 1.0 ? desc.viewAngle : 2.0 * degrees(std::atan(halfTan));
    v.parallelScale = distance * halfTan;  // so that VisIt puts the camera at `distance`
  } else {
    v.parallelScale = desc.parallelScale * zoom;
    v.viewAngle = 2.0 * degrees(std::atan(v.parallelScale / distance));
  }
  if (base == nullptr) {
    // vrf does not clip; VisIt clips at these distances from the focus. Clip just in front of the
    // camera (VisIt raises the near distance to (far - near) / 5000) and at 2 distances behind the focus.
    v.nearPlane = -distance;
    v.farPlane = 2.0 * distance;
  }
  return v;
}

CameraDesc toCameraDesc(const ParaViewCamera& camera) {
  CameraDesc desc;
  desc.position = camera.position;
  desc.focalPoint = camera.focalPoint;
  desc.viewUp = camera.viewUp;
  desc.viewAngle = camera.viewAngle;
  desc.parallelScale = camera.parallelScale;
  desc.projection = camera.parallelProjection ? Projection::Orthographic : Projection::Perspective;
  return desc;
}

ParaViewCamera toParaViewCamera(const CameraDesc& desc) {
  ParaViewCamera c;
  c.position = desc.position;
  c.focalPoint = desc.focalPoint;
  c.viewUp = desc.viewUp;
  c.viewAngle = desc.viewAngle;
  c.parallelScale = desc.parallelScale;
  c.parallelProjection = desc.projection == Projection::Orthographic;
  return c;
}

VisItView3D parseVisItView(std::string_view text, std::string_view source) {
  return startsWithXml(text) ? visItFromXml(text, source) : visItFromJson(parseJson(text, source), source);
}

std::string visItViewJson(const VisItView3D& v) {
  Json j;
  j["viewNormal"] = jsonVec(v.viewNormal);
  j["focus"] = jsonVec(v.focus);
  j["viewUp"] = jsonVec(v.viewUp);
  j["viewAngle"] = v.viewAngle;
  j["parallelScale"] = v.parallelScale;
  j["nearPlane"] = v.nearPlane;
  j["farPlane"] = v.farPlane;
  j["imagePan"] = Json::array({v.imagePan[0], v.imagePan[1]});
  j["imageZoom"] = v.imageZoom;
  j["perspective"] = v.perspective;
  j["eyeAngle"] = v.eyeAngle;
  j["centerOfRotationSet"] = v.centerOfRotationSet;
  j["centerOfRotation"] = jsonVec(v.centerOfRotation);
  j["axis3DScaleFlag"] = v.axis3DScaleFlag;
  j["axis3DScales"] = jsonVec(v.axis3DScales);
  j["shear"] = jsonVec(v.shear);
  j["windowValid"] = v.windowValid;
  return j.dump(2) + "\n";
}

std::string visItViewPython(const VisItView3D& v) {
  const auto flag = [](bool b) { return b ? "1" : "0"; };
  std::string s = "# VisIt CLI: run with visit -cli -s FILE, or paste into the VisIt command window\n";
  s += "v = View3DAttributes()\n";
  s += "v.viewNormal = " + fmtVec(v.viewNormal, "(", ")") + "\n";
  s += "v.focus = " + fmtVec(v.focus, "(", ")") + "\n";
  s += "v.viewUp = " + fmtVec(v.viewUp, "(", ")") + "\n";
  s += "v.viewAngle = " + fmt(v.viewAngle) + "\n";
  s += "v.parallelScale = " + fmt(v.parallelScale) + "\n";
  s += "v.nearPlane = " + fmt(v.nearPlane) + "\n";
  s += "v.farPlane = " + fmt(v.farPlane) + "\n";
  s += "v.imagePan = (" + fmt(v.imagePan[0]) + ", " + fmt(v.imagePan[1]) + ")\n";
  s += "v.imageZoom = " + fmt(v.imageZoom) + "\n";
  s += std::string("v.perspective = ") + flag(v.perspective) + "\n";
  s += "v.eyeAngle = " + fmt(v.eyeAngle) + "\n";
  s += std::string("v.centerOfRotationSet = ") + flag(v.centerOfRotationSet) + "\n";
  s += "v.centerOfRotation = " + fmtVec(v.centerOfRotation, "(", ")") + "\n";
  s += std::string("v.axis3DScaleFlag = ") + flag(v.axis3DScaleFlag) + "\n";
  s += "v.axis3DScales = " + fmtVec(v.axis3DScales, "(", ")") + "\n";
  s += "v.shear = " + fmtVec(v.shear, "(", ")") + "\n";
  s += std::string("v.windowValid = ") + flag(v.windowValid) + "\n";
  s += "SetView3D(v)\n";
  return s;
}

ParaViewCamera parseParaViewCamera(std::string_view text, std::string_view source) {
  return startsWithXml(text) ? paraViewFromPvcc(text, source) : paraViewFromJson(parseJson(text, source), source);
}

std::string paraViewCameraJson(const ParaViewCamera& c) {
  Json j;
  j["CameraPosition"] = jsonVec(c.position);
  j["CameraFocalPoint"] = jsonVec(c.focalPoint);
  j["CameraViewUp"] = jsonVec(c.viewUp);
  j["CameraViewAngle"] = c.viewAngle;
  j["CameraParallelScale"] = c.parallelScale;
  j["CameraParallelProjection"] = c.parallelProjection ? 1 : 0;
  return j.dump(2) + "\n";
}

std::string paraViewCameraPvcc(const ParaViewCamera& c) {
  std::string s = "<?xml version=\"1.0\"?>\n"
                  "<PVCameraConfiguration description=\"ParaView camera configuration\" version=\"1.0\">\n"
                  "  <Proxy group=\"views\" type=\"RenderView\" id=\"0\" servers=\"21\">\n";
  const auto property = [&s](const std::string& name, const std::vector<std::string>& values) {
    s += "    <Property name=\"" + name + "\" id=\"0." + name + "\" number_of_elements=\"" +
         std::to_string(values.size()) + "\">\n";
    for (std::size_t i = 0; i < values.size(); ++i)
      s += "      <Element index=\"" + std::to_string(i) + "\" value=\"" + values[i] + "\"/>\n";
    s += "    </Property>\n";
  };
  const auto vec = [](const Vec3d& v) { return std::vector<std::string>{fmt(v.x()), fmt(v.y()), fmt(v.z())}; };
  property("CameraPosition", vec(c.position));
  property("CameraFocalPoint", vec(c.focalPoint));
  property("CameraViewUp", vec(c.viewUp));
  property("CenterOfRotation", vec(c.focalPoint));
  property("RotationFactor", {"1"});
  property("CameraViewAngle", {fmt(c.viewAngle)});
  property("CameraParallelScale", {fmt(c.parallelScale)});
  property("CameraParallelProjection", {c.parallelProjection ? "1" : "0"});
  s += "  </Proxy>\n</PVCameraConfiguration>\n";
  return s;
}

std::string paraViewCameraPython(const ParaViewCamera& c) {
  std::string s = "# pvpython: sets the camera of the active render view\n"
                  "from paraview.simple import *\n"
                  "view = GetActiveViewOrCreate('RenderView')\n";
  s += "view.CameraPosition = " + fmtVec(c.position, "[", "]") + "\n";
  s += "view.CameraFocalPoint = " + fmtVec(c.focalPoint, "[", "]") + "\n";
  s += "view.CameraViewUp = " + fmtVec(c.viewUp, "[", "]") + "\n";
  s += "view.CameraViewAngle = " + fmt(c.viewAngle) + "\n";
  s += "view.CameraParallelScale = " + fmt(c.parallelScale) + "\n";
  s += std::string("view.CameraParallelProjection = ") + (c.parallelProjection ? "1" : "0") + "\n";
  s += "Render(view)\n";
  return s;
}

CameraDesc parseVrfCamera(std::string_view text, std::string_view source) {
  const nlohmann::json root = parseJson(text, source);
  if (!root.is_object()) throwInputError(source, "", "must be a JSON object");
  const bool wholeScene = root.contains("camera") && root["camera"].is_object();
  // Reuse the scene parser for the schema: the camera goes into the built-in default scene.
  nlohmann::json scene = nlohmann::json::parse(defaultSceneJson());
  scene["camera"] = wholeScene ? root["camera"] : root;
  const SceneDesc parsed = parseScene(scene.dump(), std::string(source));
  if (parsed.camera.automatic)
    throwInputError(source, "camera", "position and focal_point are needed to convert a camera");
  return parsed.camera.desc;
}

std::string vrfCameraJson(const CameraDesc& d) {
  Json j;
  j["position"] = jsonVec(d.position);
  j["focal_point"] = jsonVec(d.focalPoint);
  j["view_up"] = jsonVec(d.viewUp);
  j["view_angle"] = d.viewAngle;
  j["parallel_scale"] = d.parallelScale;
  j["projection"] = d.projection == Projection::Perspective ? "perspective" : "orthographic";
  return j.dump(2) + "\n";
}

}  // namespace vrf::render
