"""vrf.render, vrf.compare and vrf.read_image: the array's layout and premultiplication, the CLI's
EXR of the same scene, thread-count independence, the GIL released while rendering."""
import threading
import time

import numpy as np
import pytest

import vrf

# The default scene made small: a coarser wavy-vortex grid and a 48 x 32 image.
SMALL = {"image": {"width": 48, "height": 32}}
SMALL_RESOLUTION = [8, 48, 16]


def small_default_scene():
    scene = vrf.default_scene()
    scene["input"]["resolution"] = SMALL_RESOLUTION
    scene["image"].update(SMALL["image"])
    return scene


def unit_hex_mesh():
    corners = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]],
                       dtype=np.float32)
    velocity = np.stack([corners[:, 2], np.zeros(8), 0.5 * corners[:, 0]], axis=1)  # u = (z, 0, x/2)
    return vrf.Mesh(corners, np.arange(8, dtype=np.uint32).reshape(1, 8), point_data={"velocity": velocity})


def check_premultiplied(rgba):
    assert rgba.dtype == np.float32 and rgba.ndim == 3 and rgba.shape[2] == 4
    alpha = rgba[..., 3]
    assert np.all(np.isfinite(rgba))
    assert alpha.min() >= 0.0 and alpha.max() <= 1.0
    assert np.all(rgba[..., :3] >= 0.0)
    assert np.all(rgba[..., :3] <= alpha[..., None] + 1e-6)  # black background: colour <= coverage


def test_mesh_built_from_numpy_renders_a_premultiplied_float32_array():
    frame = vrf.render(unit_hex_mesh(), {"image": {"width": 40, "height": 30, "depth": True, "sample_count": True}},
                       threads=1)
    rgba = frame["rgba"]
    assert rgba.shape == (30, 40, 4)
    check_premultiplied(rgba)
    # The automatic camera frames the cube: the centre pixel sees it, the corner pixel does not.
    assert rgba[15, 20, 3] > 0.0 and rgba[0, 0, 3] == 0.0
    assert frame["depth"].shape == (30, 40) and frame["samples"].shape == (30, 40)
    assert frame["samples"][15, 20] >= 1 and frame["samples"][0, 0] == 0
    assert frame["stats"]["samples"] == int(frame["samples"].sum())
    assert frame["camera"]["projection"] == "perspective"


def test_default_scene_equals_the_cli_exr_of_the_same_scene(tmp_path, vrf_cli):
    exr = tmp_path / "cli.exr"
    cli = vrf_cli("render", "--default-scene", "--quiet", "--set", "input.resolution=[8,48,16]",
                  "--set", "image.width=48", "--set", "image.height=32", "-o", exr)
    assert cli.returncode == 0, cli.stderr
    frame = vrf.render(None, small_default_scene())
    check_premultiplied(frame["rgba"])
    reference = vrf.read_image(exr)
    assert reference["rgba"].shape == (32, 48, 4)
    assert reference["rgba"][..., 3].max() > 0.5  # the picture is not empty
    np.testing.assert_allclose(frame["rgba"], reference["rgba"], rtol=0, atol=1e-6)
    metrics = vrf.compare(frame, exr, space="linear", alpha="premultiplied")
    assert metrics["rmse"] <= 1e-6 and metrics["channels"] == ["R", "G", "B", "A"]
    assert "vrf/scene" in reference["attributes"]


def test_a_mesh_path_renders_like_the_cli_input(tmp_path, vrf_cli, tests_dir):
    mesh = tests_dir / "data/openfoam/vtk-legacy-ascii/cavity432_0.vtk"
    exr = tmp_path / "cavity.exr"
    scene = {"input": {"velocity_array": "U"}, "image": {"width": 32, "height": 32}}
    cli = vrf_cli("render", "--quiet", "--input", mesh, "--set", "input.velocity_array=U",
                  "--set", "image.width=32", "--set", "image.height=32", "-o", exr)
    assert cli.returncode == 0, cli.stderr
    from_path = vrf.render(mesh, scene)["rgba"]
    from_mesh = vrf.render(vrf.read(mesh), scene)["rgba"]
    np.testing.assert_array_equal(from_path, from_mesh)
    np.testing.assert_allclose(from_path, vrf.read_image(exr)["rgba"], rtol=0, atol=1e-6)


def test_image_is_the_same_for_any_thread_count():
    scene = small_default_scene()
    one = vrf.render(None, scene, threads=1)["rgba"]
    two = vrf.render(None, scene, threads=2)["rgba"]
    np.testing.assert_array_equal(one, two)


def test_orbit_gives_one_frame_per_step():
    frames = vrf.render(unit_hex_mesh(), {"image": {"width": 16, "height": 16}, "frames": {"orbit": 3}})
    assert isinstance(frames, list) and len(frames) == 3
    positions = [f["camera"]["position"] for f in frames]
    assert positions[0] != positions[1] != positions[2]
    # Orbiting keeps the distance to the focal point.
    focal = np.array(frames[0]["camera"]["focal_point"])
    distances = [np.linalg.norm(np.array(p) - focal) for p in positions]
    np.testing.assert_allclose(distances, distances[0], rtol=1e-9)


def test_orbit_frames_equal_the_cli_orbit(tmp_path, vrf_cli, tests_dir):
    mesh = tests_dir / "data/openfoam/vtk-legacy-ascii/cavity432_0.vtk"
    scene = {"input": {"velocity_array": "U"}, "image": {"width": 24, "height": 24}, "frames": {"orbit": 3}}
    cli = vrf_cli("render", "--quiet", "--input", mesh, "--set", "input.velocity_array=U", "--set", "image.width=24",
                  "--set", "image.height=24", "--set", "frames.orbit=3", "-o", tmp_path / "orbit.exr")
    assert cli.returncode == 0, cli.stderr
    frames = vrf.render(mesh, scene, threads=2)
    for index, frame in enumerate(frames):
        reference = vrf.read_image(tmp_path / f"orbit_{index:04d}.exr")["rgba"]
        np.testing.assert_allclose(frame["rgba"], reference, rtol=0, atol=1e-6)
    assert not np.array_equal(frames[0]["rgba"], frames[1]["rgba"])


def test_scene_errors_are_the_scene_parser_messages():
    with pytest.raises(vrf.InputError, match=r"^scene: .*no_such_key"):
        vrf.render(unit_hex_mesh(), {"no_such_key": 1})
    with pytest.raises(vrf.InputError, match=r"^scene: image\.width: "):
        vrf.render(unit_hex_mesh(), {"image": {"width": -3}})
    with pytest.raises(vrf.InputError, match=r"^scene: is not JSON: Out of range float"):
        vrf.render(unit_hex_mesh(), {"image": {"width": float("nan")}})
    with pytest.raises(vrf.InputError, match=r"^scene: is not JSON: "):
        vrf.render(unit_hex_mesh(), {"image": {1, 2}})
    with pytest.raises(vrf.InputError, match=r"^vrf\.render: threads: "):
        vrf.render(unit_hex_mesh(), None, threads=-1)


def test_the_gil_is_released_while_rendering():
    scene = small_default_scene()
    scene["input"]["resolution"] = [16, 96, 32]
    scene["image"].update({"width": 160, "height": 160})
    seconds = []

    def work():
        start = time.perf_counter()
        vrf.render(None, scene, threads=1)
        seconds.append(time.perf_counter() - start)

    worker = threading.Thread(target=work)
    worker.start()
    largest_gap, last = 0.0, time.perf_counter()
    while worker.is_alive():
        now = time.perf_counter()
        largest_gap, last = max(largest_gap, now - last), now
    worker.join()
    assert seconds and seconds[0] > 0.05
    # Holding the GIL would stall this loop for the whole render.
    assert largest_gap < 0.5 * seconds[0], (largest_gap, seconds[0])


def test_compare_metrics_of_known_images():
    zeros = np.zeros((8, 8, 3), dtype=np.float32)
    quarter = np.full((8, 8, 3), 0.25, dtype=np.float32)
    same = vrf.compare(quarter, quarter, space="linear", alpha="ignore")
    assert same["rmse"] == 0.0 and same["psnr"] == float("inf") and same["ssim"] == pytest.approx(1.0)
    differ = vrf.compare(zeros, quarter, space="linear", alpha="ignore")
    assert differ["rmse"] == pytest.approx(0.25, abs=1e-7)
    assert differ["psnr"] == pytest.approx(10 * np.log10(1 / 0.0625), abs=1e-5)
    assert differ["pixels_over_threshold"] == 64
    with pytest.raises(vrf.InputError, match=r"^b: size: "):
        vrf.compare(zeros, np.zeros((4, 8, 3), dtype=np.float32))


def test_written_frames_read_back(tmp_path):
    frame = vrf.render(unit_hex_mesh(), {"image": {"width": 16, "height": 12}})
    vrf.write_exr(tmp_path / "f.exr", frame)
    np.testing.assert_array_equal(vrf.read_image(tmp_path / "f.exr")["rgba"], frame["rgba"])
    vrf.write_png(tmp_path / "f.png", frame)
    preview = vrf.preview(frame)
    assert preview.dtype == np.uint8 and preview.shape == (12, 16, 3)
    # The PNG holds the preview's codes (read back as codes / 255).
    np.testing.assert_allclose(vrf.read_image(tmp_path / "f.png")["rgba"][..., :3], preview / 255.0, atol=1e-6)
