"""tools/python_orbit.py, the issue's Python example: without ffmpeg it writes one EXR and PNG per
orbit frame; with ffmpeg (Debian's, installed by tools/setup.sh) an H.264 MP4 whose decoded frames
are those previews, in order."""
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

import vrf

ROOT = pathlib.Path(__file__).resolve().parents[2]
ORBIT = ROOT / "tools" / "python_orbit.py"
FRAMES, SIZE = 4, 48


def run_orbit(stem, path_variable):
    env = dict(os.environ, PATH=path_variable)
    return subprocess.run([sys.executable, str(ORBIT), "--frames", str(FRAMES), "--size", str(SIZE), "--threads", "1",
                           "-o", str(stem)], env=env, capture_output=True, text=True, timeout=240)


@pytest.fixture(scope="module")
def frames_without_ffmpeg(tmp_path_factory):
    """The orbit rendered with no ffmpeg on PATH: the previews of its EXR frames, in order."""
    folder = tmp_path_factory.mktemp("orbit_frames")
    empty = folder / "no_tools"
    empty.mkdir()
    done = run_orbit(folder / "orbit", str(empty))
    assert done.returncode == 0, done.stderr
    assert "ffmpeg is not installed" in done.stderr
    previews = []
    for index in range(FRAMES):
        exr = vrf.read_image(folder / f"orbit_{index:04d}.exr")
        png = vrf.read_image(folder / f"orbit_{index:04d}.png")
        assert exr["rgba"].shape == (SIZE, SIZE, 4)
        preview = vrf.preview(exr["rgba"])
        # The PNG holds the EXR's preview: its codes, read back as values in [0, 1].
        np.testing.assert_allclose(png["rgba"][..., :3], preview / 255.0, atol=0.5 / 255.0)
        previews.append(preview.astype(np.int32))
    assert not (folder / "orbit_0004.exr").exists()
    return previews


def test_without_ffmpeg_each_frame_is_an_exr_and_its_png_and_the_camera_moves(frames_without_ffmpeg):
    for a, b in zip(frames_without_ffmpeg, frames_without_ffmpeg[1:]):
        assert np.abs(a - b).mean() > 1.0  # 90 degrees apart: different pictures


@pytest.mark.skipif(shutil.which("ffmpeg") is None or shutil.which("ffprobe") is None, reason="ffmpeg is not installed")
def test_with_ffmpeg_the_mp4_holds_the_frames_in_order(tmp_path, frames_without_ffmpeg):
    done = run_orbit(tmp_path / "orbit", os.environ["PATH"])
    assert done.returncode == 0, done.stderr
    video = tmp_path / "orbit.mp4"
    assert video.is_file() and not (tmp_path / "orbit_0000.exr").exists()
    probe = subprocess.run(["ffprobe", "-v", "error", "-select_streams", "v:0", "-count_frames", "-show_entries",
                            "stream=codec_name,width,height,nb_read_frames", "-of", "csv=p=0", str(video)],
                           capture_output=True, text=True, check=True)
    assert probe.stdout.strip() == f"h264,{SIZE},{SIZE},{FRAMES}"
    raw = subprocess.run(["ffmpeg", "-v", "error", "-i", str(video), "-f", "rawvideo", "-pix_fmt", "rgb24", "-"],
                         capture_output=True, check=True).stdout
    decoded = np.frombuffer(raw, dtype=np.uint8).reshape(FRAMES, SIZE, SIZE, 3).astype(np.int32)
    for index, frame in enumerate(decoded):
        errors = [np.abs(frame - reference).mean() for reference in frames_without_ffmpeg]
        # Lossy 4:2:0 H.264: a few codes off on average, and nearest to its own frame.
        assert errors[index] < 8.0, errors
        assert int(np.argmin(errors)) == index, errors
