#include "vrf/interchange/camera_exchange.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <functional>
#include <numbers>

#include "support/error_capture.h"
#include "support/file_text.h"

#include "vrf/core/error.h"

namespace vrf::interchange {
namespace {

constexpr double kTol = 1e-12;

double tanHalf(double degrees) { return std::tan(degrees * std::numbers::pi / 360.0); }

void expectVec(const Vec3d& a, const Vec3d& b, double tol = kTol) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], tol) << "component " << i << ": " << a.transpose() << " vs " << b.transpose();
}

void expectSameView(const VisItView3D& a, const VisItView3D& b, double tol = kTol) {
  expectVec(a.viewNormal, b.viewNormal, tol);
  expectVec(a.focus, b.focus, tol);
  expectVec(a.viewUp, b.viewUp, tol);
  EXPECT_NEAR(a.viewAngle, b.viewAngle, tol);
  EXPECT_NEAR(a.parallelScale, b.parallelScale, tol);
  EXPECT_NEAR(a.nearPlane, b.nearPlane, tol);
  EXPECT_NEAR(a.farPlane, b.farPlane, tol);
  EXPECT_EQ(a.imagePan, b.imagePan);
  EXPECT_NEAR(a.imageZoom, b.imageZoom, tol);
  EXPECT_EQ(a.perspective, b.perspective);
  EXPECT_NEAR(a.eyeAngle, b.eyeAngle, tol);
  EXPECT_EQ(a.centerOfRotationSet, b.centerOfRotationSet);
  expectVec(a.centerOfRotation, b.centerOfRotation, tol);
  EXPECT_EQ(a.axis3DScaleFlag, b.axis3DScaleFlag);
  expectVec(a.axis3DScales, b.axis3DScales, tol);
  expectVec(a.shear, b.shear, tol);
  EXPECT_EQ(a.windowValid, b.windowValid);
}

void expectSameDesc(const CameraDesc& a, const CameraDesc& b, double tol = kTol) {
  expectVec(a.position, b.position, tol);
  expectVec(a.focalPoint, b.focalPoint, tol);
  expectVec(a.viewUp, b.viewUp, tol);
  EXPECT_NEAR(a.viewAngle, b.viewAngle, tol);
  EXPECT_NEAR(a.parallelScale, b.parallelScale, tol);
  EXPECT_EQ(a.projection, b.projection);
}

VisItView3D sampleView() {
  VisItView3D v;
  v.viewNormal = Vec3d(1.0, -2.0, 2.0).normalized();
  v.focus = Vec3d(1.0, -2.0, 0.5);
  v.viewUp = Vec3d(0.1, 0.2, 0.97);
  v.viewAngle = 40.0;
  v.parallelScale = 2.5;
  v.nearPlane = -7.0;
  v.farPlane = 9.0;
  v.imageZoom = 1.5;
  v.eyeAngle = 3.0;
  v.centerOfRotationSet = true;
  v.centerOfRotation = Vec3d(0.25, 0.5, 0.75);
  v.windowValid = true;
  return v;
}

TEST(CameraExchange, VisItPositionFollowsVisItsDistanceConvention) {
  VisItView3D v = sampleView();
  v.imageZoom = 1.0;
  const CameraDesc d = toCameraDesc(v);
  // avtView3D::SetViewInfoFromView: camera = focus + normal * parallelScale / tan(viewAngle / 2).
  expectVec(d.position, v.focus + v.viewNormal * (2.5 / tanHalf(40.0)));
  expectVec(d.focalPoint, v.focus);
  expectVec(d.viewUp, v.viewUp);
  EXPECT_NEAR(d.viewAngle, 40.0, kTol);
  EXPECT_NEAR(d.parallelScale, 2.5, kTol);
  EXPECT_EQ(d.projection, Projection::Perspective);
}

TEST(CameraExchange, VisItZoomFoldsIntoTheViewAngleAndParallelScale) {
  VisItView3D v = sampleView();
  v.imageZoom = 2.0;
  v.viewAngle = 60.0;
  v.parallelScale = 3.0;
  const CameraDesc d = toCameraDesc(v);
  EXPECT_NEAR(tanHalf(d.viewAngle), tanHalf(60.0) / 2.0, kTol);
  EXPECT_NEAR(d.parallelScale, 1.5, kTol);
  EXPECT_NEAR((d.position - d.focalPoint).norm(), 3.0 / tanHalf(60.0), kTol);  // zoom does not move the camera
}

TEST(CameraExchange, VisItRoundTripGivesBackTheView) {
  for (bool perspective : {true, false}) {
    VisItView3D v = sampleView();
    v.perspective = perspective;
    expectSameView(toVisItView(toCameraDesc(v), &v), v);
  }
}

TEST(CameraExchange, VrfToVisItKeepsTheCameraInBothProjections) {
  CameraDesc d;
  d.position = Vec3d(3.0, -4.0, 1.0);
  d.focalPoint = Vec3d(0.0, 0.0, 1.0);
  d.viewUp = Vec3d(0.0, 0.0, 1.0);
  d.viewAngle = 25.0;
  d.parallelScale = 1.25;
  for (Projection p : {Projection::Perspective, Projection::Orthographic}) {
    d.projection = p;
    const VisItView3D v = toVisItView(d);
    EXPECT_EQ(v.imageZoom, 1.0);
    EXPECT_NEAR(v.nearPlane, -5.0, kTol);
    EXPECT_NEAR(v.farPlane, 10.0, kTol);
    const CameraDesc back = toCameraDesc(v);
    expectVec(back.position, d.position);
    if (p == Projection::Perspective)
      EXPECT_NEAR(back.viewAngle, 25.0, kTol);
    else
      EXPECT_NEAR(back.parallelScale, 1.25, kTol);
  }
}

TEST(CameraExchange, ParaViewRoundTripIsExact) {
  ParaViewCamera c;
  c.position = Vec3d(7.1183569, 56.134761, 6.60090036);
  c.focalPoint = Vec3d(-0.445446427, 0.115471756, -0.440184);
  c.viewUp = Vec3d(-0.05222445, -0.117594, 0.9916875635);
  c.viewAngle = 21.5;
  c.parallelScale = 108.426242211007;
  for (bool parallel : {false, true}) {
    c.parallelProjection = parallel;
    const ParaViewCamera back = toParaViewCamera(toCameraDesc(c));
    expectVec(back.position, c.position, 0.0);
    expectVec(back.focalPoint, c.focalPoint, 0.0);
    expectVec(back.viewUp, c.viewUp, 0.0);
    EXPECT_EQ(back.viewAngle, c.viewAngle);
    EXPECT_EQ(back.parallelScale, c.parallelScale);
    EXPECT_EQ(back.parallelProjection, parallel);
  }
}

TEST(CameraExchange, EquivalentVisItAndParaViewCamerasGiveOneCameraDesc) {
  VisItView3D v = sampleView();
  v.imageZoom = 1.0;
  ParaViewCamera c;
  c.focalPoint = v.focus;
  c.position = v.focus + v.viewNormal * (v.parallelScale / tanHalf(v.viewAngle));
  c.viewUp = v.viewUp;
  c.viewAngle = v.viewAngle;
  c.parallelScale = v.parallelScale;
  expectSameDesc(toCameraDesc(v), toCameraDesc(c));
  v.perspective = false;
  c.parallelProjection = true;
  expectSameDesc(toCameraDesc(v), toCameraDesc(c));
}

/// The InputError message of `read`, or "no error".
std::string errorOf(const std::function<void()>& read) {
  const std::string error = test::inputErrorOf(read);
  return error == test::kNoInputError ? std::string("no error") : error;
}

TEST(CameraExchange, UnsupportedVisItViewsAreInputErrors) {
  const auto message = [](const VisItView3D& v) {
    return errorOf([&] { toCameraDesc(v, "view.json"); });
  };
  VisItView3D v;
  v.imagePan = {0.1, 0.0};
  EXPECT_EQ(message(v).rfind("view.json: imagePan: ", 0), 0u) << message(v);
  EXPECT_NE(message(v).find("not supported"), std::string::npos);
  v = VisItView3D{};
  v.shear = Vec3d(0.2, 0.0, 1.0);
  EXPECT_EQ(message(v).rfind("view.json: shear: ", 0), 0u);
  v = VisItView3D{};
  v.viewNormal = Vec3d::Zero();
  EXPECT_EQ(message(v).rfind("view.json: viewNormal: ", 0), 0u);
  v = VisItView3D{};
  v.imageZoom = 0.0;
  EXPECT_EQ(message(v).rfind("view.json: imageZoom: ", 0), 0u);
  v = VisItView3D{};
  v.viewUp = Vec3d(0.0, 0.0, 2.0);
  EXPECT_EQ(message(v).rfind("view.json: viewUp: ", 0), 0u);
  v = VisItView3D{};
  v.axis3DScaleFlag = true;  // with unit scales: nothing to reject
  EXPECT_EQ(message(v), "no error");
}

TEST(CameraExchange, ReadsVisItPythonFieldJson) {
  const VisItView3D v = parseVisItView(R"({"viewNormal": [0, -1, 0], "focus": [1, 2, 3],
      "viewUp": [0, 0, 1], "viewAngle": 30, "parallelScale": 2, "nearPlane": -4, "farPlane": 4,
      "imagePan": [0, 0], "imageZoom": 1, "perspective": 0, "eyeAngle": 2, "centerOfRotationSet": 0,
      "centerOfRotation": [0, 0, 0], "axis3DScaleFlag": 0, "axis3DScales": [1, 1, 1],
      "shear": [0, 0, 1], "windowValid": 1})",
                                       "v.json");
  expectVec(v.viewNormal, Vec3d(0, -1, 0), 0.0);
  expectVec(v.focus, Vec3d(1, 2, 3), 0.0);
  EXPECT_EQ(v.parallelScale, 2.0);
  EXPECT_EQ(v.nearPlane, -4.0);
  EXPECT_FALSE(v.perspective);
  EXPECT_TRUE(v.windowValid);
  EXPECT_EQ(parseVisItView(R"({"View3DAttributes": {"viewAngle": 12}})", "w.json").viewAngle, 12.0);
  EXPECT_THROW(parseVisItView(R"({"viewnormal": [0, 0, 1]})", "v.json"), InputError);
  EXPECT_THROW(parseVisItView(R"({"focus": [0, 0]})", "v.json"), InputError);
  EXPECT_THROW(parseVisItView(R"({"perspective": 2})", "v.json"), InputError);
  EXPECT_THROW(parseVisItView("{", "v.json"), InputError);
}

TEST(CameraExchange, ReadsTheViewOfAVisItSession) {
  const char* session = R"(<?xml version="1.0"?>
<Object name="VisIt">
  <Object name="ViewerSubject">
    <Object name="ViewerWindowManager">
      <Object name="Windows">
        <Object name="ViewerWindow">
          <Object name="View3DAttributes">
            <Field name="viewNormal" type="doubleArray" length="3">0.6 -0.8 0 </Field>
            <Field name="focus" type="doubleArray" length="3">0 0 0.5 </Field>
            <Field name="viewUp" type="doubleArray" length="3">0 0 1 </Field>
            <Field name="viewAngle" type="double">30</Field>
            <Field name="parallelScale" type="double">0.866025</Field>
            <Field name="nearPlane" type="double">-1.73205</Field>
            <Field name="farPlane" type="double">1.73205</Field>
            <Field name="imagePan" type="doubleArray" length="2">0 0 </Field>
            <Field name="imageZoom" type="double">1.25</Field>
            <Field name="perspective" type="bool">false</Field>
            <Field name="centerOfRotationSet" type="bool">true</Field>
            <Field name="windowValid" type="bool">true</Field>
          </Object>
        </Object>
      </Object>
    </Object>
  </Object>
</Object>
)";
  const VisItView3D v = parseVisItView(session, "a.session");
  expectVec(v.viewNormal, Vec3d(0.6, -0.8, 0.0), 0.0);
  expectVec(v.focus, Vec3d(0.0, 0.0, 0.5), 0.0);
  EXPECT_EQ(v.parallelScale, 0.866025);
  EXPECT_EQ(v.nearPlane, -1.73205);
  EXPECT_EQ(v.imageZoom, 1.25);
  EXPECT_FALSE(v.perspective);
  EXPECT_TRUE(v.centerOfRotationSet);
  EXPECT_EQ(v.eyeAngle, 2.0);  // absent: VisIt's default
  const auto fails = [](const char* text) { return test::inputErrorOf([&] { parseVisItView(text, "b.session"); }); };
  EXPECT_EQ(fails("<Object name=\"VisIt\"/>").rfind("b.session: ", 0), 0u);
  EXPECT_NE(fails(R"(<Object name="View3DAttributes"><Field name="focus" type="doubleArray">1 2</Field></Object>)")
                .find("View3DAttributes.focus"),
            std::string::npos);
  EXPECT_NE(fails("<Object name=\"View3DAttributes\">").find("XML"), std::string::npos);
  // The member decides how a field reads (found by camera_file_fuzz): a vector field the file
  // calls "bool" still needs three numbers, and a flag still needs true or false.
  EXPECT_NE(fails(R"(<Object name="View3DAttributes"><Field name="focus" type="bool">true</Field></Object>)")
                .find("View3DAttributes.focus"),
            std::string::npos);
  EXPECT_NE(fails(R"(<Object name="View3DAttributes"><Field name="perspective" type="double">1</Field></Object>)")
                .find("expected true or false"),
            std::string::npos);
}

TEST(CameraExchange, ReadsParaViewJsonAndPvcc) {
  const ParaViewCamera j = parseParaViewCamera(R"({"CameraPosition": [0, -5, 0], "CameraFocalPoint": [0, 0, 0],
      "CameraViewUp": [0, 0, 1], "CameraViewAngle": 30, "CameraParallelScale": 1.5,
      "CameraParallelProjection": 1})",
                                               "pv.json");
  expectVec(j.position, Vec3d(0, -5, 0), 0.0);
  EXPECT_EQ(j.parallelScale, 1.5);
  EXPECT_TRUE(j.parallelProjection);
  EXPECT_THROW(parseParaViewCamera(R"({"CameraRoll": 3})", "pv.json"), InputError);

  const char* pvcc = R"(<?xml version="1.0"?>
<CustomViewpointsConfiguration>
 <CustomViewpointButton0>
  <Configuration>
<PVCameraConfiguration description="ParaView camera configuration" version="1.0">
  <Proxy group="views" type="RenderView" id="6395" servers="21">
    <Property name="CameraPosition" id="6395.CameraPosition" number_of_elements="3">
      <Element index="0" value="10.519087611966333"/>
      <Element index="1" value="40.74973775632195"/>
      <Element index="2" value="-20.24019652397463"/>
    </Property>
    <Property name="CameraFocalPoint" id="6395.CameraFocalPoint" number_of_elements="3">
      <Element index="0" value="0.5"/>
      <Element index="1" value="0"/>
      <Element index="2" value="-1"/>
    </Property>
    <Property name="CameraViewAngle" id="6395.CameraViewAngle" number_of_elements="1">
      <Element index="0" value="22"/>
    </Property>
    <Property name="CameraParallelProjection" id="6395.CameraParallelProjection" number_of_elements="1">
      <Element index="0" value="0"/>
      <Domain name="bool" id="6395.CameraParallelProjection.bool"/>
    </Property>
  </Proxy>
</PVCameraConfiguration>
  </Configuration>
 </CustomViewpointButton0>
</CustomViewpointsConfiguration>)";
  const ParaViewCamera c = parseParaViewCamera(pvcc, "cam.pvcc");
  expectVec(c.position, Vec3d(10.519087611966333, 40.74973775632195, -20.24019652397463), 0.0);
  EXPECT_EQ(c.viewAngle, 22.0);
  EXPECT_FALSE(c.parallelProjection);
  expectVec(c.viewUp, Vec3d(0, 1, 0), 0.0);  // absent: vtkCamera's default
  EXPECT_THROW(parseParaViewCamera("<PVCameraConfiguration><Proxy><Property name=\"CameraPosition\">"
                                   "<Element index=\"0\" value=\"1\"/></Property></Proxy></PVCameraConfiguration>",
                                   "bad.pvcc"),
               InputError);
}

// A file ParaView itself wrote (tests/data/paraview/write_camera_pvcc.py sets the values, ParaView's
// vtkSMCameraConfigurationWriter writes them): not a round trip through vrf's own writer.
TEST(CameraExchange, ReadsAPvccParaViewWrote) {
  const std::string path = std::string(VRF_TEST_SOURCE_DIR) + "/data/paraview/camera_saved_by_paraview.pvcc";
  const std::string text = test::readFileText(path);
  ASSERT_FALSE(text.empty()) << path;
  const ParaViewCamera c = parseParaViewCamera(text, path);
  expectVec(c.position, Vec3d(3, -4, 12), 0.0);
  expectVec(c.focalPoint, Vec3d(0.5, 0.25, -1), 0.0);
  expectVec(c.viewUp, Vec3d(0, 1, 0), 0.0);
  EXPECT_EQ(c.viewAngle, 35.0);
  EXPECT_EQ(c.parallelScale, 2.75);
  EXPECT_TRUE(c.parallelProjection);
  // vtkCamera's ParallelScale is half the viewport height in world units, as is vrf's.
  const CameraDesc d = toCameraDesc(c, path);
  EXPECT_EQ(d.projection, Projection::Orthographic);
  EXPECT_EQ(d.parallelScale, 2.75);
  expectVec(d.position - d.focalPoint, Vec3d(2.5, -4.25, 13), 0.0);
}

TEST(CameraExchange, WritersReadBackExactly) {
  VisItView3D v = sampleView();
  v.imagePan = {0.125, -0.25};
  expectSameView(parseVisItView(visItViewJson(v), "v.json"), v, 0.0);
  const std::string python = visItViewPython(v);
  EXPECT_NE(python.find("v = View3DAttributes()\n"), std::string::npos);
  EXPECT_NE(python.find("v.imageZoom = 1.5\n"), std::string::npos);
  EXPECT_NE(python.find("SetView3D(v)\n"), std::string::npos);

  ParaViewCamera c;
  c.position = Vec3d(0.1, 1.0 / 3.0, -2.0 / 7.0);
  c.viewAngle = 17.0 / 3.0;
  c.parallelScale = std::sqrt(2.0);
  c.parallelProjection = true;
  for (const std::string& text : {paraViewCameraJson(c), paraViewCameraPvcc(c)}) {
    const ParaViewCamera back = parseParaViewCamera(text, "pv");
    expectVec(back.position, c.position, 0.0);
    EXPECT_EQ(back.viewAngle, c.viewAngle);
    EXPECT_EQ(back.parallelScale, c.parallelScale);
    EXPECT_TRUE(back.parallelProjection);
  }
  EXPECT_NE(paraViewCameraPython(c).find("view.CameraParallelProjection = 1\n"), std::string::npos);

  CameraDesc d = toCameraDesc(c);
  expectSameDesc(parseVrfCamera(vrfCameraJson(d), "cam.json"), d, 0.0);
}

TEST(CameraExchange, ReadsVrfCameraObjectsAndScenes) {
  const CameraDesc d = parseVrfCamera(R"({"input": "mesh.vtu", "camera": {"position": [0, -3, 0],
      "focal_point": [0, 0, 0], "projection": "orthographic", "parallel_scale": 2}})",
                                      "scene.json");
  expectVec(d.position, Vec3d(0, -3, 0), 0.0);
  EXPECT_EQ(d.projection, Projection::Orthographic);
  EXPECT_EQ(d.parallelScale, 2.0);
  EXPECT_EQ(d.viewAngle, 30.0);
  const auto fails = [](const char* text) { return test::inputErrorOf([&] { parseVrfCamera(text, "cam.json"); }); };
  EXPECT_EQ(fails(R"({"view_angle": 20})").rfind("cam.json: camera", 0), 0u);
  EXPECT_EQ(fails(R"({"position": [0, 1, 0], "focal_point": [0, 0, 0], "zoom": 2})").rfind("cam.json: camera.zoom", 0), 0u);
}

TEST(CameraExchange, EmptyOrGarbagePvccProxiesAreRefused) {
  // Used to read as vtkCamera's default camera and exit 0.
  EXPECT_EQ(errorOf([] { parseParaViewCamera("<PVCameraConfiguration><Proxy/></PVCameraConfiguration>", "e.pvcc"); }),
            "e.pvcc: Property CameraPosition: missing from <PVCameraConfiguration><Proxy>");
  EXPECT_EQ(errorOf([] {
              parseParaViewCamera("<PVCameraConfiguration><Proxy>garbage<Foo/></Proxy></PVCameraConfiguration>", "g.pvcc");
            }),
            "g.pvcc: Property CameraPosition: missing from <PVCameraConfiguration><Proxy>");
  EXPECT_EQ(errorOf([] {
              parseParaViewCamera(paraViewCameraPvcc(ParaViewCamera{}).replace(
                                      paraViewCameraPvcc(ParaViewCamera{}).find("CameraFocalPoint"), 16, "CameraFocalPoinX"),
                                  "f.pvcc");
            }),
            "f.pvcc: Property CameraFocalPoint: missing from <PVCameraConfiguration><Proxy>");
}

TEST(CameraExchange, JsonCameraFilesUseTheStrictReader) {
  EXPECT_EQ(errorOf([] { parseVisItView("{\"viewAngle\": 30,\n\"viewAngle\": 40}", "v.json"); }),
            "v.json: viewAngle: duplicate key (at line 1, column 2 and at line 2, column 1)");
  EXPECT_EQ(errorOf([] { parseParaViewCamera(R"({"CameraViewAngle": 1e400})", "p.json"); }),
            "p.json: CameraViewAngle: number out of range: 1e400");
  EXPECT_EQ(errorOf([] { parseVrfCamera(std::string(100000, '[') + std::string(100000, ']'), "c.json"); }),
            "c.json: line 1, column 65: nested deeper than 64 levels");
  EXPECT_EQ(errorOf([] { parseVisItView(R"({"View3DAttributes": {"viewAngle": 12}, "extra": 1})", "w.json"); }),
            "w.json: extra: unknown key");
  EXPECT_EQ(errorOf([] { parseVisItView(R"({"View3DAttributes": {"viewangle": 12}})", "w.json"); }),
            "w.json: View3DAttributes.viewangle: unknown key");
}

TEST(CameraExchange, CameraDistanceOverflowIsReportedAsSuch) {
  ParaViewCamera c;
  c.position = Vec3d(1e308, 1e308, 0.0);
  EXPECT_EQ(errorOf([&] { toCameraDesc(c, "p.json"); }), "p.json: CameraPosition: the camera distance overflows a double");
  VisItView3D v;
  v.parallelScale = 1e308;
  v.viewAngle = 1e-3;  // distance = parallelScale / tan(viewAngle / 2) is past a double
  EXPECT_EQ(errorOf([&] { toCameraDesc(v, "v.json"); }), "v.json: parallelScale: the camera distance overflows a double");
}

TEST(CameraExchange, OneFieldTableForEveryVisItReaderAndWriter) {
  const std::vector<std::string_view> names = visItViewFieldNames();
  // VisIt's View3DAttributes fields (visit/src/common/state/View3DAttributes.xml), in its order.
  const std::vector<std::string_view> visit{"viewNormal", "focus", "viewUp", "viewAngle", "parallelScale",
                                            "nearPlane", "farPlane", "imagePan", "imageZoom", "perspective",
                                            "eyeAngle", "centerOfRotationSet", "centerOfRotation",
                                            "axis3DScaleFlag", "axis3DScales", "shear", "windowValid"};
  EXPECT_EQ(names, visit);
  VisItView3D v = sampleView();
  const std::string jsonText = visItViewJson(v);
  const std::string python = visItViewPython(v);
  std::string session = "<Object name=\"View3DAttributes\">";
  std::size_t at = 0;
  for (const std::string_view name : names) {
    // Built by appending: GCC 12 reports a false -Wrestrict for "literal" + std::string.
    std::string quoted(1, '"');
    quoted.append(name).append("\":");
    std::string assignment("\nv.");
    assignment.append(name).append(" = ");
    const std::size_t next = jsonText.find(quoted);
    EXPECT_NE(next, std::string::npos) << name;
    EXPECT_GT(next, at) << name << " out of order in the JSON";
    at = next;
    EXPECT_NE(python.find(assignment), std::string::npos) << name;
  }
  // Every field read back from a session: each one changed from VisIt's default.
  session += R"(<Field name="viewNormal" type="doubleArray">0 -1 0</Field><Field name="focus" type="doubleArray">1 2 3</Field>
<Field name="viewUp" type="doubleArray">0 0 1</Field><Field name="viewAngle" type="double">25</Field>
<Field name="parallelScale" type="double">3</Field><Field name="nearPlane" type="double">-7</Field>
<Field name="farPlane" type="double">9</Field><Field name="imagePan" type="doubleArray">0.5 0.25</Field>
<Field name="imageZoom" type="double">2</Field><Field name="perspective" type="bool">false</Field>
<Field name="eyeAngle" type="double">4</Field><Field name="centerOfRotationSet" type="bool">true</Field>
<Field name="centerOfRotation" type="doubleArray">5 6 7</Field><Field name="axis3DScaleFlag" type="bool">true</Field>
<Field name="axis3DScales" type="doubleArray">1 2 3</Field><Field name="shear" type="doubleArray">0.1 0 1</Field>
<Field name="windowValid" type="bool">true</Field></Object>)";
  const VisItView3D s = parseVisItView(session, "all.session");
  expectVec(s.viewNormal, Vec3d(0, -1, 0), 0.0);
  expectVec(s.focus, Vec3d(1, 2, 3), 0.0);
  expectVec(s.viewUp, Vec3d(0, 0, 1), 0.0);
  EXPECT_EQ(s.viewAngle, 25.0);
  EXPECT_EQ(s.parallelScale, 3.0);
  EXPECT_EQ(s.nearPlane, -7.0);
  EXPECT_EQ(s.farPlane, 9.0);
  EXPECT_EQ(s.imagePan[0], 0.5);
  EXPECT_EQ(s.imagePan[1], 0.25);
  EXPECT_EQ(s.imageZoom, 2.0);
  EXPECT_FALSE(s.perspective);
  EXPECT_EQ(s.eyeAngle, 4.0);
  EXPECT_TRUE(s.centerOfRotationSet);
  expectVec(s.centerOfRotation, Vec3d(5, 6, 7), 0.0);
  EXPECT_TRUE(s.axis3DScaleFlag);
  expectVec(s.axis3DScales, Vec3d(1, 2, 3), 0.0);
  expectVec(s.shear, Vec3d(0.1, 0, 1), 0.0);
  EXPECT_TRUE(s.windowValid);
  expectSameView(parseVisItView(visItViewJson(s), "s.json"), s, 0.0);
}

}  // namespace
}  // namespace vrf::interchange
