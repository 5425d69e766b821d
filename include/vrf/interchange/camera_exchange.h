#pragma once
/// \file Camera exchange with VisIt and ParaView, so one view can be rendered by vrf and by the
/// reference tools and the images compared.
///
/// VisIt (View3DAttributes, as avtView3D::SetViewInfoFromView turns it into a vtkCamera): the
/// camera sits at focus + normalize(viewNormal) * distance with distance = parallelScale /
/// tan(viewAngle / 2); viewAngle is the vertical angle in degrees, the same in both projections.
/// imageZoom scales the projected image about its centre (avtViewInfo::SetCameraFromView sets a
/// user transform scaling x and y by the zoom), which is folded exactly into the CameraDesc: the
/// parallel scale is divided by the zoom and tan(viewAngle / 2) is divided by the zoom. A
/// non-zero imagePan (an off-axis window shift), a shear other than (0, 0, 1) and axis scaling
/// have no CameraDesc equivalent and are rejected. nearPlane / farPlane (VisIt's clipping
/// distances from the focus), eyeAngle, centerOfRotation and windowValid do not affect a vrf
/// image and are carried through unchanged by the `base` argument of toVisItView.
///
/// ParaView (RenderView / vtkCamera): CameraPosition, CameraFocalPoint, CameraViewUp,
/// CameraViewAngle, CameraParallelScale, CameraParallelProjection map one to one onto CameraDesc.

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/render/camera.h"

namespace vrf::interchange {

using render::CameraDesc;
using render::Projection;

/// VisIt's View3DAttributes, field for field (defaults are VisIt's). visItViewFields() lists them
/// once for every reader and writer.
struct VisItView3D {
  Vec3d viewNormal{0.0, 0.0, 1.0};
  Vec3d focus{0.0, 0.0, 0.0};
  Vec3d viewUp{0.0, 1.0, 0.0};
  double viewAngle = 30.0;     ///< Degrees, vertical.
  double parallelScale = 0.5;  ///< Half the view height at the focus.
  double nearPlane = -0.5;     ///< Clipping distance from the focus (vrf does not clip).
  double farPlane = 0.5;
  std::array<double, 2> imagePan{0.0, 0.0};
  double imageZoom = 1.0;
  bool perspective = true;
  double eyeAngle = 2.0;
  bool centerOfRotationSet = false;
  Vec3d centerOfRotation{0.0, 0.0, 0.0};
  bool axis3DScaleFlag = false;
  Vec3d axis3DScales{1.0, 1.0, 1.0};
  Vec3d shear{0.0, 0.0, 1.0};
  bool windowValid = false;
};

/// The View3DAttributes field names in VisIt's order, as the JSON, .session, JSON-writing and
/// Python-writing code all use them (one table).
std::vector<std::string_view> visItViewFieldNames();

/// ParaView's RenderView camera properties (defaults are vtkCamera's).
struct ParaViewCamera {
  Vec3d position{0.0, 0.0, 1.0};
  Vec3d focalPoint{0.0, 0.0, 0.0};
  Vec3d viewUp{0.0, 1.0, 0.0};
  double viewAngle = 30.0;
  double parallelScale = 1.0;
  bool parallelProjection = false;
};

/// The CameraDesc that renders what VisIt shows for `view` (see the file comment). InputError
/// naming `source` for a zero view normal, a view angle outside (0, 180), a non-positive parallel
/// scale or zoom, a non-zero pan, shear or axis scaling, or a camera distance that overflows.
CameraDesc toCameraDesc(const VisItView3D& view, std::string_view source = "VisIt view");

/// The VisIt view of `desc`. With a `base`, the fields without a CameraDesc counterpart (clip
/// planes, eye angle, centre of rotation, axis scaling, shear, pan, window flag) are copied from it
/// and view angle / parallel scale are expressed for base->imageZoom, so that
/// toVisItView(toCameraDesc(v), &v) gives back v (with a unit viewNormal). Without one, VisIt's
/// defaults are used, imageZoom = 1 and the clip planes are nearPlane = -distance (just in front
/// of the camera) and farPlane = 2 distance. The camera distance is kept in both projections
/// (orthographic views encode it in the view angle: distance = parallelScale / tan(viewAngle / 2)).
VisItView3D toVisItView(const CameraDesc& desc, const VisItView3D* base = nullptr);

/// ParaView's camera is CameraDesc under other names. InputError naming `source` when the
/// position and focal point are too far apart for a double.
CameraDesc toCameraDesc(const ParaViewCamera& camera, std::string_view source = "ParaView camera");
/// The ParaView camera of `desc`.
ParaViewCamera toParaViewCamera(const CameraDesc& desc);

/// Reads a VisIt view from `text` (JSON read by the strict reader: duplicate keys, deep nesting and
/// out-of-range numbers are refused): a JSON object with View3DAttributes' Python field names (all
/// optional, unknown keys are an error; perspective etc. as true/false or 0/1; an object holding a
/// "View3DAttributes" object also works), or a VisIt session / attribute XML file, whose first
/// <Object name="View3DAttributes"> is used. Errors are InputErrors naming `source`.
VisItView3D parseVisItView(std::string_view text, std::string_view source);
/// The view as JSON with View3DAttributes' field names (full precision).
std::string visItViewJson(const VisItView3D& view);
/// The view as a VisIt CLI Python snippet: `v = View3DAttributes()`, the fields, `SetView3D(v)`.
std::string visItViewPython(const VisItView3D& view);

/// Reads a ParaView camera: JSON with the pvpython property names (CameraPosition, ...; all
/// optional, unknown keys are an error), or a .pvcc camera configuration (XML, the first
/// <PVCameraConfiguration>, also inside a custom-viewpoints file), whose <Proxy> must hold at least
/// CameraPosition and CameraFocalPoint (ParaView always writes them; an empty or garbage proxy is
/// refused rather than read as vtkCamera's default camera).
ParaViewCamera parseParaViewCamera(std::string_view text, std::string_view source);
/// The camera as JSON with the pvpython property names.
std::string paraViewCameraJson(const ParaViewCamera& camera);
/// The camera as a .pvcc file.
std::string paraViewCameraPvcc(const ParaViewCamera& camera);
/// The camera as pvpython lines setting the active view's camera properties.
std::string paraViewCameraPython(const ParaViewCamera& camera);

/// Reads a vrf camera: a scene-file "camera" object (docs/scene.md keys; position and
/// focal_point required here) or a whole scene object holding one under "camera".
CameraDesc parseVrfCamera(std::string_view text, std::string_view source);
/// The scene-file "camera" object of `desc` as JSON text.
std::string vrfCameraJson(const CameraDesc& desc);

}  // namespace vrf::interchange
