#!/usr/bin/env pvpython
"""Renders a vrf scalar-mode scene with ParaView's unstructured-grid volume rendering, as a
reference image for `vrf compare` (see README.md, "Comparing with ParaView and VisIt").

Usage (headless):
  xvfb-run -a pvpython tools/paraview_render.py SCENE.json --input DATA.vtu -o paraview.png \
      [--linear-tiff paraview.tiff] [--mapper bunyk|projected-tetra|z-sweep|resample] [--report r.json] \
      [--vrf build/release/vrf]

What is taken from the vrf scene file (docs/scene.md):
  transfer_function.array / .component  the scalar: a point array, one component of it, or (the
                                        default: velocity magnitude) the magnitude of a 3-vector
  transfer_function.colors              [[value, r, g, b], ...]  -> piecewise-linear RGB colour map
  transfer_function.opacities           [[value, opacity], ...]  -> piecewise-linear opacity map
  transfer_function.unit_distance       -> ScalarOpacityUnitDistance
  camera.*                              position, focal point, view up, view angle, parallel scale,
                                        projection; absent: vrf's automatic framing, asked of vrf
  image.width, image.height             screenshot size
  input.file, input.velocity_array      the mesh (unless --input is given) and the velocity name
Defaults follow vrf's: a black-to-white colour ramp and a 0-to-1 opacity ramp over the scalar's
range; the camera and the default unit distance come from `vrf info --json MESH --scene SCENE`
(tools/vrf_scene_tools.py), so vrf's framing rule lives in its C++ only. --vrf (or $VRF) names the
vrf executable; default build/release/vrf. Background black, no shading, no
FXAA, no tone mapping, no orientation axes: the picture holds only the volume integral.

Why a linear TIFF: ParaView blends transfer-function colours in its framebuffer with no display
(sRGB) encoding, so the codes of its screenshot are linear values scaled to 0..255, whereas vrf's
PNG previews are sRGB-encoded. --linear-tiff writes the same pixels as 32-bit float TIFF
(code / 255, LZW-compressed), which `vrf compare` reads as linear light, like vrf's EXR output;
the two then compare in any --space.

Only the scalar model has a ParaView counterpart; the flake models (tensor, eigen) are vrf's own.
"""
import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from vrf_scene_tools import find_vrf, load_scene, resolved_render, scene_get, vector  # noqa: E402

PROG = "paraview_render.py"


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", help="vrf scene JSON file (scalar model)")
    p.add_argument("--input", help="mesh file (.vtu/.vtk/.pvtu); default: the scene's input.file")
    p.add_argument("-o", "--output", required=True, help="PNG screenshot")
    p.add_argument("--linear-tiff", help="also write the screenshot as 32-bit float TIFF (code / 255, linear)")
    p.add_argument("--mapper", default="bunyk", choices=sorted(MAPPERS),
                   help="ParaView unstructured volume mapper (default: bunyk, the CPU ray caster)")
    p.add_argument("--report", help="write what was done as JSON")
    p.add_argument("--vrf", help="the vrf executable that resolves the camera and unit distance "
                                 "(default: $VRF, else build/release/vrf)")
    return p.parse_args(argv)


MAPPERS = {
    "bunyk": "Bunyk ray cast",
    "projected-tetra": "Projected tetra",
    "z-sweep": "Z sweep",
    "resample": "Resample To Image",
}


def main(argv):
    args = parse_args(argv)
    scene = load_scene(args.scene)
    vrf = find_vrf(args.vrf)
    model = scene.get("model", "tensor")
    if model != "scalar":
        print("paraview_render.py: warning: scene model is %r; ParaView renders it as the scalar model" % model,
              file=sys.stderr)
    input_path = args.input
    if input_path is None:
        given = scene.get("input")
        input_path = given if isinstance(given, str) else (given or {}).get("file")
        if not input_path:
            sys.exit("paraview_render.py: error: the scene has no input.file (it uses a generator): pass --input")
        input_path = os.path.join(os.path.dirname(os.path.abspath(args.scene)), input_path) \
            if not os.path.isabs(input_path) and not os.path.exists(input_path) else input_path
    width = int(scene_get(scene, "image.width", 512))
    height = int(scene_get(scene, "image.height", 512))

    from paraview import simple as pv
    from paraview import servermanager
    pv._DisableFirstRenderCameraReset()
    started = time.time()

    reader = pv.OpenDataFile(input_path)
    if reader is None:
        sys.exit("paraview_render.py: error: %s: ParaView cannot read this file" % input_path)
    reader.UpdatePipeline()

    # The scalar, as vrf's transfer_function.array / .component define it.
    # Without input.velocity_array, the array vrf's own rule picks (vrf info: velocity_array).
    velocity = scene_get(scene, "input.velocity_array", "") or \
        ((resolved_render(vrf, input_path, args.scene, PROG).get("velocity_array") or {}).get("name") or "velocity")
    array = scene_get(scene, "transfer_function.array", "") or velocity
    component = int(scene_get(scene, "transfer_function.component", -1))
    info = reader.PointData.GetArray(array)
    if info is None:
        sys.exit("paraview_render.py: error: %s: no point array %r" % (input_path, array))
    components = info.GetNumberOfComponents()
    source, scalar = reader, array
    if components == 1 and component > 0:
        sys.exit("paraview_render.py: error: %r has 1 component, not %d" % (array, component + 1))
    if components > 1:
        if component < 0:
            if components != 3:
                sys.exit("paraview_render.py: error: the magnitude of a %d-component array is not supported" % components)
            function = "mag(%s)" % array
        elif component >= components:
            sys.exit("paraview_render.py: error: %r has %d components, not %d" % (array, components, component + 1))
        else:
            function = "%s_%s" % (array, "XYZ"[component] if components == 3 else str(component))
        scalar = "vrf_scalar"
        source = pv.Calculator(Input=reader, AttributeType="Point Data", ResultArrayName=scalar, Function=function)
        source.UpdatePipeline()
    scalar_range = source.PointData.GetArray(scalar).GetRange(0)

    colors = scene_get(scene, "transfer_function.colors") or [[scalar_range[0], 0, 0, 0], [scalar_range[1], 1, 1, 1]]
    opacities = scene_get(scene, "transfer_function.opacities") or [[scalar_range[0], 0], [scalar_range[1], 1]]
    # The camera and the default unit distance vrf itself would use for this mesh and scene.
    resolved = resolved_render(vrf, input_path, args.scene, PROG)
    unit_distance = float(scene_get(scene, "transfer_function.unit_distance", 0.0) or 0.0)
    unit_source = "scene"
    if unit_distance <= 0.0:
        unit_distance = resolved["default_unit_distance"]
        unit_source = "vrf default (vrf info: default_unit_distance)"

    view = pv.CreateView("RenderView")
    view.ViewSize = [width, height]
    view.OrientationAxesVisibility = 0
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0
    view.Background = [0.0, 0.0, 0.0]
    view.UseFXAA = 0
    view.UseToneMapping = 0

    display = pv.Show(source, view)
    display.SetRepresentationType("Volume")
    pv.ColorBy(display, ("POINTS", scalar))
    display.SelectMapper = MAPPERS[args.mapper]
    if "Shade" in display.ListProperties():
        display.Shade = 0  # no gradient shading: emission and absorption only, as vrf's scalar model
    display.ScalarOpacityUnitDistance = unit_distance

    lut = pv.GetColorTransferFunction(scalar)
    lut.AutomaticRescaleRangeMode = "Never"
    lut.ColorSpace = "RGB"
    lut.Discretize = 0
    lut.UseLogScale = 0
    lut.RGBPoints = [float(v) for point in colors for v in vector(point, 4, "transfer_function.colors entry", PROG)]
    lut.ScalarRangeInitialized = 1
    pwf = pv.GetOpacityTransferFunction(scalar)
    pwf.Points = [float(v) for point in opacities for v in vector(point, 2, "transfer_function.opacities entry", PROG) + [0.5, 0.0]]
    pwf.ScalarRangeInitialized = 1
    display.LookupTable = lut
    display.ScalarOpacityFunction = pwf

    camera = resolved["camera"]
    view.CameraPosition = camera["position"]
    view.CameraFocalPoint = camera["focal_point"]
    view.CameraViewUp = camera["view_up"]
    view.CameraViewAngle = camera["view_angle"]
    view.CameraParallelScale = camera["parallel_scale"]
    view.CameraParallelProjection = 1 if camera["projection"] == "orthographic" else 0

    pv.Render(view)
    out_dir = os.path.dirname(os.path.abspath(args.output))
    os.makedirs(out_dir, exist_ok=True)
    pv.SaveScreenshot(args.output, view, ImageResolution=[width, height], TransparentBackground=0)

    if args.linear_tiff:
        from vtkmodules.vtkIOImage import vtkPNGReader, vtkTIFFWriter
        from vtkmodules.vtkImagingCore import vtkImageShiftScale
        png = vtkPNGReader()
        png.SetFileName(args.output)
        scale = vtkImageShiftScale()
        scale.SetInputConnection(png.GetOutputPort())
        scale.SetScale(1.0 / 255.0)
        scale.SetOutputScalarTypeToFloat()
        tiff = vtkTIFFWriter()
        tiff.SetInputConnection(scale.GetOutputPort())
        tiff.SetCompressionToLZW()  # lossless; mostly black background, so several times smaller
        tiff.SetFileName(args.linear_tiff)
        tiff.Write()

    report = {"input": input_path, "scene": args.scene, "mapper": MAPPERS[args.mapper],
              "scalar": {"array": array, "component": component, "range": list(scalar_range)},
              "colors": colors, "opacities": opacities, "unit_distance": unit_distance,
              "unit_distance_from": unit_source, "camera": camera, "width": width, "height": height,
              "png": args.output, "linear_tiff": args.linear_tiff, "seconds": round(time.time() - started, 3),
              "paraview": servermanager.vtkSMProxyManager.GetParaViewSourceVersion()}
    print("paraview_render.py: %s: %s, %s%s over [%g, %g], unit distance %g (%s), %dx%d %s camera -> %s%s (%.1f s)" % (
        report["paraview"], MAPPERS[args.mapper], array, "" if component < 0 else "[%d]" % component,
        scalar_range[0], scalar_range[1], unit_distance, unit_source, width, height, camera["projection"],
        args.output, " + " + args.linear_tiff if args.linear_tiff else "", report["seconds"]))
    if args.report:
        with open(args.report, "w") as f:
            json.dump(report, f, indent=2)
            f.write("\n")


if __name__ == "__main__":
    main(sys.argv[1:])
