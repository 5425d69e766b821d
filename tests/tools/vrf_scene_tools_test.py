"""Runs the shared helpers of the ParaView / VisIt scripts (tools/vrf_scene_tools.py) against the
vrf executable: the camera and unit distance they get must be vrf's, worked out here by hand for
the 2 x 1 x 1 box of unit cubes (tests/data/vtu/hex_ascii.vtu).

Usage: python3 vrf_scene_tools_test.py VRF SOURCE_DIR
"""
import json
import math
import os
import sys
import tempfile
import unittest

VRF, SOURCE = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(SOURCE, "..", "tools"))
sys.dont_write_bytecode = True  # keep the source tree clean
import vrf_scene_tools as tools  # noqa: E402

MESH = os.path.join(SOURCE, "data", "vtu", "hex_ascii.vtu")


def scene_file(scene):
    handle, path = tempfile.mkstemp(suffix=".json")
    with os.fdopen(handle, "w") as f:
        json.dump(scene, f)
    return path


class SceneTools(unittest.TestCase):
    def test_automatic_camera_and_unit_distance_are_vrfs(self):
        path = scene_file({"input": "x.vtu", "model": "scalar"})
        try:
            r = tools.resolved_render(VRF, MESH, path)
        finally:
            os.remove(path)
        # The box [0,2] x [0,1]^2 seen along +y, fitted at 0.9 of the half-width: its near face
        # (half a unit before the centre, half-width 1) limits, tan 15 degrees = 2 - sqrt(3).
        distance = 1.0 / (0.9 * (2.0 - math.sqrt(3.0))) + 0.5
        self.assertTrue(r["camera_automatic"])
        self.assertEqual(r["camera"]["focal_point"], [1.0, 0.5, 0.5])
        self.assertAlmostEqual(r["camera"]["position"][1], 0.5 - distance, places=12)
        self.assertEqual(r["default_unit_distance"], 1.0)  # the mean shortest edge
        self.assertEqual(r["image"], [512, 512])

    def test_visit_view_follows_visits_distance_convention(self):
        camera = {"position": [0.0, -4.0, 0.0], "focal_point": [0.0, 0.0, 0.0], "view_up": [0.0, 0.0, 1.0],
                  "view_angle": 30.0, "parallel_scale": 1.0, "projection": "perspective"}
        view = tools.visit_view(VRF, camera)
        self.assertEqual(view["viewNormal"], [0.0, -1.0, 0.0])
        # VisIt places the camera at parallelScale / tan(viewAngle / 2) from the focus.
        self.assertAlmostEqual(view["parallelScale"] / math.tan(math.radians(view["viewAngle"]) / 2.0), 4.0, places=12)
        self.assertTrue(view["perspective"])

    def test_scene_get_and_piecewise(self):
        scene = {"a": {"b": 2}}
        self.assertEqual(tools.scene_get(scene, "a.b"), 2)
        self.assertEqual(tools.scene_get(scene, "a.c", 7), 7)
        self.assertEqual(tools.piecewise([[0, 0.0], [2, 1.0]], 0.5), [0.25])
        self.assertEqual(tools.piecewise([[0, 0.0], [2, 1.0]], 5), [1.0])


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0]])
