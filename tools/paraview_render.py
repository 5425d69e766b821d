#!/usr/bin/env pvpython
"""Renders a vrf scalar-mode scene with ParaView's unstructured-grid volume rendering, as a
reference image for `vrf compare` (see README.md, "Comparing with ParaView and VisIt").

Usage (headless):
  xvfb-run -a pvpython tools/paraview_render.py SCENE.json --input DATA.vtu -o paraview.png \
      [--linear-tiff paraview.tiff] [--mapper bunyk|projected-tetra|z-sweep|resample] [--report r.json]

What is taken from the vrf scene file (docs/scene.md):
  transfer_function.array / .component  the scalar: a point array, one component of it, or (the
                                        default: velocity magnitude) the magnitude of a 3-vector
  transfer_function.colors              [[value, r, g, b], ...]  -> piecewise-linear RGB colour map
  transfer_function.opacities           [[value, opacity], ...]  -> piecewise-linear opacity map
  transfer_function.unit_distance       -> ScalarOpacityUnitDistance
  camera.*                              position, focal point, view up, view angle, parallel scale,
                                        projection; absent: vrf's automatic framing, reproduced here
  image.width, image.height             screenshot size
  input.file, input.velocity_array      the mesh (unless --input is given) and the velocity name
Defaults follow vrf's: a black-to-white colour ramp and a 0-to-1 opacity ramp over the scalar's
range, unit distance = mean over cells of the shortest edge. Background black, no shading, no
FXAA, no tone mapping, no orientation axes: the picture holds only the volume integral.

Why a linear TIFF: ParaView blends transfer-function colours in its framebuffer with no display
(sRGB) encoding, so the codes of its screenshot are linear values scaled to 0..255, whereas vrf's
PNG previews are sRGB-encoded. --linear-tiff writes the same pixels as 32-bit float TIFF
(code / 255), which `vrf compare` reads as linear light, like vrf's EXR output; the two then
compare in any --space.

Only the scalar model has a ParaView counterpart; the flake models (tensor, eigen) are vrf's own.
"""
import argparse
import json
import math
import os
import sys
import time


def load_scene(path):
    with open(path) as f:
        return json.load(f)


def scene_get(scene, dotted, default=None):
    node = scene
    for key in dotted.split("."):
        if not isinstance(node, dict) or key not in node:
            return default
        node = node[key]
    return node


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", help="vrf scene JSON file (scalar model)")
    p.add_argument("--input", help="mesh file (.vtu/.vtk/.pvtu); default: the scene's input.file")
    p.add_argument("-o", "--output", required=True, help="PNG screenshot")
    p.add_argument("--linear-tiff", help="also write the screenshot as 32-bit float TIFF (code / 255, linear)")
    p.add_argument("--mapper", default="bunyk", choices=sorted(MAPPERS),
                   help="ParaView unstructured volume mapper (default: bunyk, the CPU ray caster)")
    p.add_argument("--report", help="write what was done as JSON")
    return p.parse_args(argv)


MAPPERS = {
    "bunyk": "Bunyk ray cast",
    "projected-tetra": "Projected tetra",
    "z-sweep": "Z sweep",
    "resample": "Resample To Image",
}


def vector(value, n, what):
    if not isinstance(value, list) or len(value) != n or not all(isinstance(v, (int, float)) for v in value):
        sys.exit("paraview_render.py: error: %s must be a list of %d numbers" % (what, n))
    return [float(v) for v in value]


def mesh_bounds(data_information):
    b = data_information.GetBounds()
    return [b[0], b[2], b[4]], [b[1], b[3], b[5]]


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def normalized(a):
    n = math.sqrt(dot(a, a))
    return [x / n for x in a] if n > 0 else a


def automatic_camera(scene, lower, upper):
    """vrf's automatic camera (render_job.cpp resolveCamera, camera.cpp frameBounds): look along +y
    (or +x when view_up is near y) at the bounds centre from radius / sin(angle / 2); orthographic
    fits the projected box with a 5 % margin."""
    up = vector(scene_get(scene, "camera.view_up", [0, 0, 1]), 3, "camera.view_up")
    angle = float(scene_get(scene, "camera.view_angle", 30.0))
    projection = scene_get(scene, "camera.projection", "perspective")
    direction = [0.0, 1.0, 0.0]
    if abs(dot(normalized(up), direction)) > 0.99:
        direction = [1.0, 0.0, 0.0]
    centre = [0.5 * (l + u) for l, u in zip(lower, upper)]
    radius = max(0.5 * math.sqrt(dot(sub(upper, lower), sub(upper, lower))), 1e-30)
    distance = radius / math.sin(math.radians(angle) / 2.0)
    camera = {"position": [c - distance * d for c, d in zip(centre, direction)], "focal_point": centre,
              "view_up": up, "view_angle": angle, "parallel_scale": radius, "projection": projection}
    if projection == "orthographic":
        width = int(scene_get(scene, "image.width", 512))
        height = int(scene_get(scene, "image.height", 512))
        aspect = float(width) / height
        right = normalized(cross(direction, up))
        true_up = cross(right, direction)
        half_right = half_up = 0.0
        for corner in range(8):
            p = [upper[i] if corner & (1 << i) else lower[i] for i in range(3)]
            half_right = max(half_right, abs(dot(sub(p, centre), right)))
            half_up = max(half_up, abs(dot(sub(p, centre), true_up)))
        camera["parallel_scale"] = 1.05 * max(half_up, half_right / aspect, 1e-30)
    return camera


def resolve_camera(scene, lower, upper):
    position = scene_get(scene, "camera.position")
    focal = scene_get(scene, "camera.focal_point")
    if (position is None) != (focal is None):
        sys.exit("paraview_render.py: error: camera.position and camera.focal_point come together")
    if position is None:
        return automatic_camera(scene, lower, upper)
    return {"position": vector(position, 3, "camera.position"), "focal_point": vector(focal, 3, "camera.focal_point"),
            "view_up": vector(scene_get(scene, "camera.view_up", [0, 0, 1]), 3, "camera.view_up"),
            "view_angle": float(scene_get(scene, "camera.view_angle", 30.0)),
            "parallel_scale": float(scene_get(scene, "camera.parallel_scale", 1.0)),
            "projection": scene_get(scene, "camera.projection", "perspective")}


def mean_shortest_edge(grid):
    """vrf's default unit distance: the mean over hexahedra of their shortest non-degenerate edge
    (mesh/cell_statistics.h; twice the default sample step)."""
    edges = [(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4), (0, 4), (1, 5), (2, 6), (3, 7)]
    points = grid.GetPoints()
    total, cells = 0.0, 0
    for c in range(grid.GetNumberOfCells()):
        ids = grid.GetCell(c).GetPointIds()
        if ids.GetNumberOfIds() != 8:
            continue
        corners = [points.GetPoint(ids.GetId(i)) for i in range(8)]
        lengths = [math.sqrt(dot(sub(corners[b], corners[a]), sub(corners[b], corners[a]))) for a, b in edges]
        positive = [l for l in lengths if l > 0.0]
        if positive:
            total += min(positive)
            cells += 1
    return total / cells if cells else 1.0


def main(argv):
    args = parse_args(argv)
    scene = load_scene(args.scene)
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
    velocity = scene_get(scene, "input.velocity_array", "velocity")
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
    unit_distance = float(scene_get(scene, "transfer_function.unit_distance", 0.0) or 0.0)
    unit_source = "scene"
    if unit_distance <= 0.0:
        unit_distance = mean_shortest_edge(servermanager.Fetch(reader))
        unit_source = "mean shortest cell edge (vrf default)"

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
    lut.RGBPoints = [float(v) for point in colors for v in vector(point, 4, "transfer_function.colors entry")]
    lut.ScalarRangeInitialized = 1
    pwf = pv.GetOpacityTransferFunction(scalar)
    pwf.Points = [float(v) for point in opacities for v in vector(point, 2, "transfer_function.opacities entry") + [0.5, 0.0]]
    pwf.ScalarRangeInitialized = 1
    display.LookupTable = lut
    display.ScalarOpacityFunction = pwf

    lower, upper = mesh_bounds(reader.GetDataInformation())
    camera = resolve_camera(scene, lower, upper)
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
        tiff.SetCompressionToNoCompression()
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
