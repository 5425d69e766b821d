#!/usr/bin/env python3
"""Renders an orbit of an OpenFOAM case from Python with the vrf module and writes an MP4 with
ffmpeg when it is on PATH, else numbered PNG previews and EXR frames.

    PYTHONPATH=build/release/python python3 tools/python_orbit.py [CASE.vtk] [-o out/orbit] \
        [--frames 36] [--size 256] [--threads 0]

The case defaults to the OpenFOAM cavity fixture (foamToVTK output, velocity array "U"). The mesh
is read once; vrf renders every frame of the scene's orbit (frames.orbit) from it.
"""
import argparse
import pathlib
import shutil
import subprocess
import sys

import vrf

ROOT = pathlib.Path(__file__).resolve().parents[1]
DEFAULT_CASE = ROOT / "tests/data/openfoam/vtk-legacy-ascii/cavity432_0.vtk"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("case", nargs="?", default=str(DEFAULT_CASE), help="mesh file (.vtk, .vtu, .pvtu)")
    parser.add_argument("-o", "--output", default="out/orbit", help="output stem: STEM.mp4 or STEM_NNNN.png/.exr")
    parser.add_argument("--frames", type=int, default=36)
    parser.add_argument("--size", type=int, default=256, help="image width and height in pixels")
    parser.add_argument("--threads", type=int, default=0, help="TBB threads (0 = all cores)")
    parser.add_argument("--velocity", default="U", help="velocity point array (OpenFOAM: U)")
    parser.add_argument("--fps", type=int, default=24)
    args = parser.parse_args()

    mesh = vrf.read(args.case)
    print(f"{args.case}: {mesh.node_count} nodes, {mesh.cell_count} cells", file=sys.stderr)
    scene = {
        "input": {"velocity_array": args.velocity},
        "model": "tensor",
        "image": {"width": args.size, "height": args.size},
        # vrf's automatic framing of the mesh; the orbit turns it about view-up (z).
        "camera": {"view_up": [0, 0, 1]},
        "frames": {"orbit": args.frames},
    }
    frames = vrf.render(mesh, scene, threads=args.threads)
    if args.frames <= 1:
        frames = [frames]

    stem = pathlib.Path(args.output)
    stem.parent.mkdir(parents=True, exist_ok=True)
    ffmpeg = shutil.which("ffmpeg")
    if ffmpeg:
        video = stem.with_suffix(".mp4")
        encoder = subprocess.Popen(
            [ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24",
             "-s", f"{args.size}x{args.size}", "-r", str(args.fps), "-i", "-",
             "-pix_fmt", "yuv420p", "-vcodec", "libx264", str(video)],
            stdin=subprocess.PIPE)
        for frame in frames:
            encoder.stdin.write(vrf.preview(frame).tobytes())
        encoder.stdin.close()
        if encoder.wait() != 0:
            sys.exit("python_orbit: ffmpeg failed")
        print(f"wrote {video} ({len(frames)} frames)", file=sys.stderr)
    else:
        for index, frame in enumerate(frames):
            vrf.write_exr(f"{stem}_{index:04d}.exr", frame)
            vrf.write_png(f"{stem}_{index:04d}.png", frame)
        print(f"ffmpeg is not installed: wrote {len(frames)} frames {stem}_0000.png/.exr ...", file=sys.stderr)


if __name__ == "__main__":
    main()
