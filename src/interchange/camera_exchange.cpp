#include "vrf/interchange/camera_exchange.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <numbers>
#include <optional>
#include <pugixml.hpp>
#include <variant>

#include "vrf/core/error.h"
#include "vrf/json/object_reader.h"
#include "vrf/json/strict_parser.h"
#include "vrf/render/scene.h"

namespace vrf::interchange {
namespace {

using Json = nlohmann::ordered_json;  // writers keep VisIt's and ParaView's field order

/// One View3DAttributes field: its VisIt name and where it lives in VisItView3D. The one table
/// every VisIt reader and writer walks.
using VisItMember = std::variant<Vec3d VisItView3D::*, std::array<double, 2> VisItView3D::*,
                                 double VisItView3D::*, bool VisItView3D::*>;
struct VisItField {
  const char* name;
  VisItMember member;
};
const std::array<VisItField, 17> kVisItFields{{
    {"viewNormal", &VisItView3D::viewNormal},
    {"focus", &VisItView3D::focus},
    {"viewUp", &VisItView3D::viewUp},
    {"viewAngle", &VisItView3D::viewAngle},
    {"parallelScale", &VisItView3D::parallelScale},
    {"nearPlane", &VisItView3D::nearPlane},
    {"farPlane", &VisItView3D::farPlane},
    {"imagePan", &VisItView3D::imagePan},
    {"imageZoom", &VisItView3D::imageZoom},
    {"perspective", &VisItView3D::perspective},
    {"eyeAngle", &VisItView3D::eyeAngle},
    {"centerOfRotationSet", &VisItView3D::centerOfRotationSet},
    {"centerOfRotation", &VisItView3D::centerOfRotation},
    {"axis3DScaleFlag", &VisItView3D::axis3DScaleFlag},
    {"axis3DScales", &VisItView3D::axis3DScales},
    {"shear", &VisItView3D::shear},
    {"windowValid", &VisItView3D::windowValid},
}};

template <class... Visitors>
struct Overloaded : Visitors... {
  using Visitors::operator()...;
};
template <class... Visitors>
Overloaded(Visitors...) -> Overloaded<Visitors...>;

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

VisItView3D visItFromJson(const json::Json& root, std::string_view source) {
  // {"View3DAttributes": {...}} (nothing else beside it) or the fields themselves.
  const bool wrapped = root.is_object() && root.contains("View3DAttributes");
  std::optional<json::ObjectReader> outer;
  const json::Json* object = &root;
  if (wrapped) {
    outer.emplace(root, "", source);
    object = outer->get("View3DAttributes");
    outer->finish();
  }
  VisItView3D v;
  json::ObjectReader f(*object, wrapped ? "View3DAttributes" : "", source);
  for (const VisItField& field : kVisItFields)
    std::visit(Overloaded{[&](Vec3d VisItView3D::*m) { f.vec3(field.name, v.*m); },
                          [&](std::array<double, 2> VisItView3D::*m) { f.numbers(field.name, v.*m); },
                          [&](double VisItView3D::*m) { f.number(field.name, v.*m); },
                          [&](bool VisItView3D::*m) { f.flag(field.name, v.*m); }},
               field.member);
  f.finish();
  return v;
}

VisItView3D visItFromXml(std::string_view text, std::string_view source) {
  const pugi::xml_document doc = parseXml(text, source);
  const pugi::xml_node object = doc.select_node("//Object[@name='View3DAttributes']").node();
  if (!object) throwInputError(source, "", "no <Object name=\"View3DAttributes\"> element");
  VisItView3D v;
  // How a field is read follows the member it sets, never the file's `type` attribute: a file that
  // calls a vector field "bool" must not yield one number where three are read.
  const auto field = [&](const char* name, std::size_t n, const std::function<void(const std::vector<double>&)>& set) {
    const pugi::xml_node node = object.find_child_by_attribute("Field", "name", name);
    if (!node) return;  // VisIt omits fields that have their default value
    const std::string place = std::string("View3DAttributes.") + name;
    const std::string_view content = node.child_value();
    if (n == 0) {  // a flag: VisIt writes true or false
      const std::string word(content.substr(0, content.find_last_not_of(" \t\r\n") + 1));
      const std::string trimmed = word.substr(std::min(word.size(), word.find_first_not_of(" \t\r\n")));
      if (trimmed != "true" && trimmed != "false")
        throwInputError(source, place, "expected true or false, got \"" + trimmed + "\"");
      set({trimmed == "true" ? 1.0 : 0.0});
      return;
    }
    set(xmlNumbers(content, n, source, place));
  };
  for (const VisItField& f : kVisItFields)
    std::visit(Overloaded{[&](Vec3d VisItView3D::*m) {
                            field(f.name, 3, [&](const std::vector<double>& x) { v.*m = Vec3d(x[0], x[1], x[2]); });
                          },
                          [&](std::array<double, 2> VisItView3D::*m) {
                            field(f.name, 2, [&](const std::vector<double>& x) { v.*m = {x[0], x[1]}; });
                          },
                          [&](double VisItView3D::*m) {
                            field(f.name, 1, [&](const std::vector<double>& x) { v.*m = x[0]; });
                          },
                          [&](bool VisItView3D::*m) {
                            field(f.name, 0, [&](const std::vector<double>& x) { v.*m = x[0] != 0.0; });
                          }},
               f.member);
  return v;
}

ParaViewCamera paraViewFromJson(const json::Json& root, std::string_view source) {
  ParaViewCamera c;
  json::ObjectReader f(root, "", source);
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
  // ParaView writes every camera property; without these two there is no camera to read.
  for (const char* required : {"CameraPosition", "CameraFocalPoint"})
    if (!proxy.find_child_by_attribute("Property", "name", required))
      throwInputError(source, std::string("Property ") + required, "missing from <PVCameraConfiguration><Proxy>");
  vec3("CameraPosition", c.position);
  vec3("CameraFocalPoint", c.focalPoint);
  vec3("CameraViewUp", c.viewUp);
  if (const auto x = property("CameraViewAngle", 1); !x.empty()) c.viewAngle = x[0];
  if (const auto x = property("CameraParallelScale", 1); !x.empty()) c.parallelScale = x[0];
  if (const auto x = property("CameraParallelProjection", 1); !x.empty()) c.parallelProjection = x[0] != 0.0;
  return c;
}

/// A camera distance past the range of a double would normalise the view direction to zero and
/// surface later as a misleading view-up error.
void checkDistance(const CameraDesc& desc, std::string_view source, const char* place) {
  if (!desc.position.allFinite() || !std::isfinite((desc.position - desc.focalPoint).norm()))
    throwInputError(source, place, "the camera distance overflows a double");
}

}  // namespace

std::vector<std::string_view> visItViewFieldNames() {
  std::vector<std::string_view> names;
  for (const VisItField& f : kVisItFields) names.emplace_back(f.name);
  return names;
}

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
  checkDistance(desc, source, "parallelScale");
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

CameraDesc toCameraDesc(const ParaViewCamera& camera, std::string_view source) {
  CameraDesc desc;
  desc.position = camera.position;
  desc.focalPoint = camera.focalPoint;
  desc.viewUp = camera.viewUp;
  desc.viewAngle = camera.viewAngle;
  desc.parallelScale = camera.parallelScale;
  desc.projection = camera.parallelProjection ? Projection::Orthographic : Projection::Perspective;
  checkDistance(desc, source, "CameraPosition");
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
  return startsWithXml(text) ? visItFromXml(text, source) : visItFromJson(json::parseStrict(text, source), source);
}

std::string visItViewJson(const VisItView3D& v) {
  Json j = Json::object();
  for (const VisItField& f : kVisItFields)
    std::visit(Overloaded{[&](Vec3d VisItView3D::*m) { j[f.name] = jsonVec(v.*m); },
                          [&](std::array<double, 2> VisItView3D::*m) { j[f.name] = Json::array({(v.*m)[0], (v.*m)[1]}); },
                          [&](double VisItView3D::*m) { j[f.name] = v.*m; },
                          [&](bool VisItView3D::*m) { j[f.name] = v.*m; }},
               f.member);
  return j.dump(2) + "\n";
}

std::string visItViewPython(const VisItView3D& v) {
  std::string s = "# VisIt CLI: run with visit -cli -s FILE, or paste into the VisIt command window\n";
  s += "v = View3DAttributes()\n";
  for (const VisItField& f : kVisItFields) {
    s += "v.";
    s += f.name;
    s += " = ";
    std::visit(Overloaded{[&](Vec3d VisItView3D::*m) { s += fmtVec(v.*m, "(", ")"); },
                          [&](std::array<double, 2> VisItView3D::*m) {
                            // Appended piece by piece: GCC 12 reports a false -Wrestrict for "(" + std::string.
                            s += '(';
                            s += fmt((v.*m)[0]);
                            s += ", ";
                            s += fmt((v.*m)[1]);
                            s += ')';
                          },
                          [&](double VisItView3D::*m) { s += fmt(v.*m); },
                          [&](bool VisItView3D::*m) { s += v.*m ? "1" : "0"; }},
               f.member);
    s += "\n";
  }
  s += "SetView3D(v)\n";
  return s;
}

ParaViewCamera parseParaViewCamera(std::string_view text, std::string_view source) {
  return startsWithXml(text) ? paraViewFromPvcc(text, source) : paraViewFromJson(json::parseStrict(text, source), source);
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
  const json::Json root = json::parseStrict(text, source);
  if (!root.is_object()) throwInputError(source, "", "must be a JSON object");
  const bool wholeScene = root.contains("camera") && root["camera"].is_object();
  // Reuse the scene parser for the schema: the camera goes into the built-in default scene.
  json::Json scene = json::parseStrict(render::defaultSceneJson(), "default scene");
  scene["camera"] = wholeScene ? root["camera"] : root;
  const render::SceneDesc parsed = render::parseScene(scene.dump(), std::string(source));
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

}  // namespace vrf::interchange
