"""Scene helpers shared by the reference-renderer scripts (tools/paraview_render.py under
pvpython, tools/visit_render.py under VisIt's CLI). Plain Python 3, no ParaView or VisIt imports.

vrf's rules (the automatic camera, the default step and unit distance, the VisIt view conversion)
live in C++ only: these helpers ask the `vrf` executable (`vrf info --json MESH --scene SCENE`,
`vrf camera convert`) rather than re-implementing them.
"""
import json
import os
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def fail(prog, message):
    print("%s: error: %s" % (prog, message), file=sys.stderr)
    sys.exit(1)


def load_scene(path):
    with open(path) as f:
        return json.load(f)


def scene_get(scene, dotted, default=None):
    """scene["a"]["b"] for "a.b", or `default` where a level is missing."""
    node = scene
    for key in dotted.split("."):
        if not isinstance(node, dict) or key not in node:
            return default
        node = node[key]
    return node


def vector(value, n, what, prog="vrf_scene_tools"):
    if not isinstance(value, list) or len(value) != n or not all(isinstance(v, (int, float)) for v in value):
        fail(prog, "%s must be a list of %d numbers" % (what, n))
    return [float(v) for v in value]


def find_vrf(explicit=None):
    """The vrf executable: `explicit`, else $VRF, else build/release/vrf in this repository."""
    path = explicit or os.environ.get("VRF") or os.path.join(REPO, "build", "release", "vrf")
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        fail("vrf_scene_tools", "%s is not an executable vrf (build it, or pass --vrf / set VRF)" % path)
    return path


def run_vrf(vrf, arguments, prog="vrf_scene_tools"):
    """Runs vrf; its one-line error becomes this script's error."""
    result = subprocess.run([vrf] + list(arguments), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            universal_newlines=True)
    if result.returncode != 0:
        fail(prog, "%s %s: %s" % (os.path.basename(vrf), " ".join(arguments), result.stderr.strip()))
    return result.stdout


def resolved_render(vrf, mesh, scene_path, prog="vrf_scene_tools"):
    """What a vrf render of `mesh` with the scene at `scene_path` resolves: a dict with "camera"
    (a scene camera object: position, focal_point, view_up, view_angle, parallel_scale,
    projection), "camera_automatic", "image" [width, height], "default_step" and
    "default_unit_distance" (`vrf info --json`)."""
    info = json.loads(run_vrf(vrf, ["info", "--json", mesh, "--scene", scene_path], prog))
    if info.get("camera") is None:
        fail(prog, "%s: the mesh is empty, there is no camera to frame it" % mesh)
    return {key: info[key] for key in ("camera", "camera_automatic", "image", "default_step", "default_unit_distance")}


def visit_view(vrf, camera, prog="vrf_scene_tools"):
    """VisIt's View3DAttributes fields (a dict) for a vrf scene camera, as `vrf camera convert
    --from vrf --to visit` writes them."""
    handle, path = tempfile.mkstemp(suffix=".json", prefix="vrf-camera-")
    try:
        with os.fdopen(handle, "w") as f:
            json.dump(camera, f)
        return json.loads(run_vrf(vrf, ["camera", "convert", path, "--from", "vrf", "--to", "visit"], prog))
    finally:
        os.remove(path)


def piecewise(points, value):
    """vrf's piecewise-linear transfer function with clamped ends (points: [[v, y...], ...])."""
    if value <= points[0][0]:
        return points[0][1:]
    for lo, hi in zip(points, points[1:]):
        if value <= hi[0]:
            t = 0.0 if hi[0] == lo[0] else (value - lo[0]) / (hi[0] - lo[0])
            return [a + t * (b - a) for a, b in zip(lo[1:], hi[1:])]
    return points[-1][1:]
