"""vrf.render of a file storing several time steps (an Exodus II file ParaView wrote with three
steps): one frame per step with its time, each equal to the CLI's frame of that step. (Its steps
scale one flow by 1 + t, which the flakes' orientation does not see: the C++ test
tests/app/stored_steps_render_test.cpp checks with steps that differ that frame k is step k.)"""
import numpy as np

import vrf


def test_a_multi_step_file_renders_the_cli_sequence(tmp_path, vrf_cli, tests_dir):
    exodus = tests_dir / "data/real/box.exo"
    cli = vrf_cli("render", "--quiet", "--input", exodus, "--set", "image.width=24", "--set", "image.height=20",
                  "--set", "image.png=false", "-o", tmp_path / "box.exo.exr")
    assert cli.returncode == 0, cli.stderr
    frames = vrf.render(exodus, {"image": {"width": 24, "height": 20}}, threads=2)
    assert isinstance(frames, list) and [frame["time"] for frame in frames] == [0.0, 0.5, 1.0]
    for index, frame in enumerate(frames):
        reference = vrf.read_image(tmp_path / f"box.exo_{index:04d}.exr")["rgba"]
        np.testing.assert_array_equal(frame["rgba"], reference)
        assert frame["rgba"][..., 3].max() > 0.05  # the box covers part of the frame
