"""Renders a vrf scalar-mode scene with VisIt's Volume plot (ray casting, compositing), as a
reference image for `vrf compare` -- the VisIt counterpart of tools/paraview_render.py.

NOT RUN HERE: VisIt is not packaged in Debian, so this script has never been executed in this
project. It was written from VisIt's documented Python API (VolumeAttributes, View3DAttributes,
AnnotationAttributes, SaveWindowAttributes, DefineScalarExpression); treat the first run as a test
and check the points marked ASSUMPTION below.

Usage:
  visit -nowin -cli -s tools/visit_render.py SCENE.json --input DATA.vtu -o visit.png \
      [--linear-tiff visit.tiff] [--samples-per-ray N] [--vrf build/release/vrf]

Mapping of the vrf scene (docs/scene.md):
  transfer_function.array/.component  -> a scalar expression: magnitude(velocity) by default,
                                         array[k] for a component, the array itself if scalar
  transfer_function.colors            -> colorControlPoints (Linear smoothing) over
                                         colorVarMin..colorVarMax = first..last control value
  transfer_function.opacities         -> freeformOpacity (256 entries) over opacityVarMin..Max
  transfer_function.unit_distance     -> folded into the opacity table (see below); absent: vrf's
                                         default, from `vrf info --json`
  camera.*                            -> the camera vrf resolves (`vrf info --json MESH --scene
                                         SCENE`: the scene's, or vrf's automatic framing), turned
                                         into View3DAttributes by `vrf camera convert --to visit`;
                                         near/far planes tight around the mesh
The conversion rules live in vrf's C++ only (tools/vrf_scene_tools.py asks the executable; --vrf or
$VRF names it).
  image.width/height                  -> SaveWindowAttributes width/height (no screen capture)

Opacity and unit distance. ParaView and vrf give a sample of opacity a over a segment of length L
the opacity 1 - (1 - a)^(L / unit_distance). ASSUMPTION: VisIt's ray caster applies the table
opacity (times opacityAttenuation) per sample, uncorrected, with samplesPerRay samples spread
evenly between the near and far planes. So this script makes the sample spacing
ds = (far - near) / samplesPerRay, corrects each table entry to 1 - (1 - a)^(ds / unit_distance),
and, because freeformOpacity holds 0..255 integers, stores the corrected table scaled to its
largest entry and puts that largest value in opacityAttenuation (ASSUMPTION: attenuation multiplies
the table opacity linearly) so small opacities keep their precision.

Like ParaView, VisIt writes framebuffer colour without sRGB encoding; --linear-tiff writes the
PNG's codes / 255 as a 32-bit float TIFF, which `vrf compare` reads as linear light.
"""
import json
import math
import os
import struct
import sys
import zlib


def _tools_dir():
    try:
        return os.path.dirname(os.path.abspath(__file__))
    except NameError:  # ASSUMPTION: VisIt's -s may not set __file__; run from the repository root
        return os.path.join(os.getcwd(), "tools")


sys.path.insert(0, _tools_dir())
from vrf_scene_tools import find_vrf, piecewise, resolved_render, scene_get, visit_view  # noqa: E402

PROG = "visit_render.py"


def fail(message):
    print("visit_render.py: error: " + message, file=sys.stderr)
    sys.exit(1)


def parse_args(argv):
    import argparse
    p = argparse.ArgumentParser(prog="visit_render.py")
    p.add_argument("scene")
    p.add_argument("--input", required=True, help="mesh file VisIt can open (.vtu, .vtk)")
    p.add_argument("-o", "--output", required=True, help="PNG screenshot")
    p.add_argument("--linear-tiff", help="also write the screenshot as float TIFF (code / 255, linear)")
    p.add_argument("--samples-per-ray", type=int, default=1000)
    p.add_argument("--vrf", help="the vrf executable (default: $VRF, else build/release/vrf)")
    return p.parse_args(argv)


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def norm(a):
    return math.sqrt(dot(a, a))


# --- PNG (8-bit RGB/RGBA, as VisIt saves) to float TIFF, in plain Python -----------------------

def read_png_rgb(path):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail("%s: not a PNG file" % path)
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or colour not in (2, 6) or interlace != 0:
                fail("%s: only 8-bit non-interlaced RGB/RGBA PNG is converted" % path)
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, prev, i = [], bytearray(stride), 0
    for _ in range(height):
        kind, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - channels] if x >= channels else 0
            b = prev[x]
            c = prev[x - channels] if x >= channels else 0
            if kind == 1:
                line[x] = (line[x] + a) & 255
            elif kind == 2:
                line[x] = (line[x] + b) & 255
            elif kind == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line[k] for x in range(width) for k in (x * channels, x * channels + 1, x * channels + 2)))
        prev = line
    return width, height, rows


def write_float_tiff(path, width, height, rows):
    """A little-endian, uncompressed, single-strip RGB 32-bit float TIFF of codes / 255."""
    pixels = b"".join(struct.pack("<%df" % (3 * width), *[v / 255.0 for v in row]) for row in rows)
    entries = [(256, 4, 1, width), (257, 4, 1, height), (258, 3, 3, None), (259, 3, 1, 1), (262, 3, 1, 2),
               (273, 4, 1, None), (274, 3, 1, 1), (277, 3, 1, 3), (278, 4, 1, height),
               (279, 4, 1, len(pixels)), (284, 3, 1, 1), (339, 3, 3, None)]
    ifd_size = 2 + 12 * len(entries) + 4
    bits_at = 8 + ifd_size
    format_at = bits_at + 6
    pixels_at = format_at + 6
    out = bytearray(b"II*\x00" + struct.pack("<I", 8) + struct.pack("<H", len(entries)))
    for tag, kind, count, value in entries:
        if tag == 258:
            value = bits_at
        elif tag == 339:
            value = format_at
        elif tag == 273:
            value = pixels_at
        if kind == 3 and count == 1:
            out += struct.pack("<HHIHH", tag, kind, count, value, 0)
        else:
            out += struct.pack("<HHII", tag, kind, count, value)
    out += struct.pack("<I", 0) + struct.pack("<3H", 32, 32, 32) + struct.pack("<3H", 3, 3, 3) + pixels
    with open(path, "wb") as f:
        f.write(out)


# --- VisIt ------------------------------------------------------------------------------------

def main(argv):
    args = parse_args(argv)
    with open(args.scene) as f:
        scene = json.load(f)
    vrf = find_vrf(args.vrf)
    resolved = resolved_render(vrf, os.path.abspath(args.input), args.scene, PROG)
    width, height = resolved["image"]
    camera = resolved["camera"]
    colors = scene_get(scene, "transfer_function.colors")
    opacities = scene_get(scene, "transfer_function.opacities")
    unit = float(scene_get(scene, "transfer_function.unit_distance", 0.0) or 0.0) or resolved["default_unit_distance"]
    if not colors or not opacities:
        fail("the scene must give transfer_function.colors and .opacities explicitly")

    if OpenDatabase(os.path.abspath(args.input)) != 1:  # noqa: F821 (VisIt CLI built-ins)
        fail("%s: VisIt cannot open this file" % args.input)
    # Without input.velocity_array, the array vrf's own rule picks (vrf info: velocity_array).
    velocity = scene_get(scene, "input.velocity_array", "") or \
        ((resolved.get("velocity_array") or {}).get("name") or "velocity")
    array = scene_get(scene, "transfer_function.array", "") or velocity
    component = int(scene_get(scene, "transfer_function.component", -1))
    expression = "magnitude(<%s>)" % array if component < 0 else "<%s>[%d]" % (array, component)
    DefineScalarExpression("vrf_scalar", expression)  # noqa: F821
    # ASSUMPTION: for a scalar (1-component) array with component -1 magnitude() is the absolute
    # value, unlike vrf (which uses the value itself); give component 0 for signed scalars.
    AddPlot("Volume", "vrf_scalar")  # noqa: F821

    # View: vrf's camera exchange (`vrf camera convert --from vrf --to visit`), field for field.
    fields = visit_view(vrf, camera, PROG)
    view = View3DAttributes()  # noqa: F821
    for name, value in fields.items():
        setattr(view, name, tuple(value) if isinstance(value, list) else int(value) if isinstance(value, bool) else value)
    perspective = bool(fields["perspective"])
    focus = camera["focal_point"]
    distance = norm(sub(camera["position"], focus))
    # Near and far planes (distances from the focus, toward the camera negative) tight around the
    # mesh's bounding sphere: the ray caster's samples lie between them.
    SetActivePlots(0)  # noqa: F821
    DrawPlots()  # noqa: F821
    Query("SpatialExtents")  # noqa: F821
    e = GetQueryOutputValue()  # noqa: F821
    lower, upper = [e[0], e[2], e[4]], [e[1], e[3], e[5]]
    centre = [0.5 * (a + b) for a, b in zip(lower, upper)]
    radius = 0.5 * norm(sub(upper, lower))
    depth = -dot(sub(centre, focus), view.viewNormal)  # beyond the focus is positive
    near = max(depth - 1.01 * radius, -0.999 * distance)
    far = depth + 1.01 * radius
    view.nearPlane, view.farPlane = near, far
    SetView3D(view)  # noqa: F821

    # Transfer function.
    atts = VolumeAttributes()  # noqa: F821
    for name in ("RayCasting", "Composite", "Compositing"):  # the name changed across VisIt versions
        if hasattr(atts, name):
            atts.rendererType = getattr(atts, name)
            break
    else:
        fail("this VisIt has no ray-casting compositing renderer")
    atts.lightingFlag = 0
    atts.legendFlag = 0
    atts.samplesPerRay = args.samples_per_ray
    if hasattr(atts, "sampling") and hasattr(atts, "Rasterization"):
        atts.sampling = atts.Rasterization
    while atts.colorControlPoints.GetNumControlPoints() > 0:
        atts.colorControlPoints.RemoveControlPoints(0)
    lo, hi = colors[0][0], colors[-1][0]
    for value, r, g, b in colors:
        point = ColorControlPoint()  # noqa: F821
        point.colors = (int(round(255 * r)), int(round(255 * g)), int(round(255 * b)), 255)
        point.position = 0.0 if hi == lo else (value - lo) / (hi - lo)
        atts.colorControlPoints.AddControlPoints(point)
    atts.colorControlPoints.smoothing = atts.colorControlPoints.Linear
    atts.colorControlPoints.equalSpacingFlag = 0
    atts.colorControlPoints.discreteFlag = 0
    atts.useColorVarMin, atts.colorVarMin = 1, lo
    atts.useColorVarMax, atts.colorVarMax = 1, hi
    olo, ohi = opacities[0][0], opacities[-1][0]
    ds = (far - near) / args.samples_per_ray
    table = []
    for i in range(256):
        a = piecewise(opacities, olo + (ohi - olo) * i / 255.0)[0]
        table.append(1.0 - (1.0 - min(max(a, 0.0), 1.0)) ** (ds / unit))
    peak = max(table) or 1.0
    atts.opacityMode = atts.FreeformMode
    atts.freeformOpacity = tuple(int(round(255 * a / peak)) for a in table)
    atts.opacityAttenuation = peak
    atts.useOpacityVarMin, atts.opacityVarMin = 1, olo
    atts.useOpacityVarMax, atts.opacityVarMax = 1, ohi
    SetPlotOptions(atts)  # noqa: F821

    # Nothing but the volume on black.
    annotation = AnnotationAttributes()  # noqa: F821
    for name, value in (("userInfoFlag", 0), ("databaseInfoFlag", 0), ("legendInfoFlag", 0),
                        ("axesFlag", 0), ("triadFlag", 0), ("bboxFlag", 0)):
        if hasattr(annotation, name):
            setattr(annotation, name, value)
    if hasattr(annotation, "axes3D"):
        annotation.axes3D.visible = 0
        annotation.axes3D.triadFlag = 0
        annotation.axes3D.bboxFlag = 0
    annotation.backgroundMode = annotation.Solid
    annotation.backgroundColor = (0, 0, 0, 255)
    annotation.foregroundColor = (255, 255, 255, 255)
    SetAnnotationAttributes(annotation)  # noqa: F821
    DrawPlots()  # noqa: F821

    save = SaveWindowAttributes()  # noqa: F821
    save.family = 0
    save.format = save.PNG
    save.width, save.height = width, height
    save.resConstraint = save.NoConstraint
    save.screenCapture = 0
    save.outputToCurrentDirectory = 0
    save.outputDirectory = os.path.dirname(os.path.abspath(args.output))
    save.fileName = os.path.splitext(os.path.basename(args.output))[0]
    SetSaveWindowAttributes(save)  # noqa: F821
    SaveWindow()  # noqa: F821

    if args.linear_tiff:
        write_float_tiff(args.linear_tiff, *read_png_rgb(args.output))
    print("visit_render.py: ray casting (compositing), %s, %d samples per ray (ds %g, unit distance %g), "
          "%dx%d %s camera -> %s%s" % (expression, args.samples_per_ray, ds, unit, width, height,
                                       "perspective" if perspective else "orthographic", args.output,
                                       " + " + args.linear_tiff if args.linear_tiff else ""))


if __name__ == "__main__" or "OpenDatabase" in globals():
    try:
        arguments = list(Argv())  # noqa: F821 (VisIt: the arguments after the script)
    except NameError:
        arguments = sys.argv[1:]
    main(arguments)
    sys.exit(0)
