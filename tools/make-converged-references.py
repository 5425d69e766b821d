#!/usr/bin/env python3
"""Renders the converged reference of every scene in scenes/ into tests/data/converged/<scene>.exr.

A reference is the scene at 96 x 96 with a step of one eighth of the step the scene renders with
(its sampling.step, else the mesh's default step: `vrf info --json` of the generated mesh,
`default_step`) and the all-hits traversal (Embree enumerates every cell the ray's line crosses:
the traversal-independent enumeration the face walk is tested against). Everything else is the
scene's own: model, camera, light, optics. tests/render/converged_reference_test.cpp renders the
same scenes at the same size with their default settings and measures them against these.

Run it only when the picture is meant to change (a new scene, a new model), look at the images,
and commit them with the change; ctest never runs this. Takes ~2 minutes on one core.

Usage: tools/make-converged-references.py [path/to/vrf]   (default build/release/vrf)
"""
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIZE = 96           # pixels per side, the same as converged_reference_test.cpp's kImageSize
STEP_DIVISOR = 8    # the reference's step is the scene's step over this


def default_step(vrf, scene, scratch):
    """The step the scene renders with: its own, else the generated mesh's default step."""
    step = scene.get("sampling", {}).get("step")
    if step:
        return float(step)
    source = scene["input"]
    if isinstance(source, str) or "generator" not in source:
        raise SystemExit("make-converged-references: only generator scenes are handled")
    mesh = os.path.join(scratch, "mesh.vtu")
    command = [vrf, "generate", source["generator"], "-o", mesh]
    if "resolution" in source:
        resolution = source["resolution"]
        command += ["--resolution", ",".join(map(str, resolution if isinstance(resolution, list) else [resolution]))]
    if "jitter" in source:
        command += ["--jitter", str(source["jitter"])]
    if "seed" in source:
        command += ["--seed", str(source["seed"])]
    for name, value in source.get("parameters", {}).items():
        command += ["--param", f"{name}={value}"]
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    info = json.loads(subprocess.run([vrf, "info", "--json", mesh], check=True, capture_output=True, text=True).stdout)
    return float(info["default_step"])


def main():
    vrf = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "release", "vrf")
    if not os.access(vrf, os.X_OK):
        raise SystemExit(f"make-converged-references: {vrf} is not an executable (build vrf first)")
    out_dir = os.path.join(ROOT, "tests", "data", "converged")
    os.makedirs(out_dir, exist_ok=True)
    scenes_dir = os.path.join(ROOT, "scenes")
    for file in sorted(os.listdir(scenes_dir)):
        if not file.endswith(".json"):
            continue
        name = file[:-len(".json")]
        path = os.path.join(scenes_dir, file)
        with open(path) as f:
            scene = json.load(f)
        with tempfile.TemporaryDirectory() as scratch:
            step = default_step(vrf, scene, scratch) / STEP_DIVISOR
        out = os.path.join(out_dir, name + ".exr")
        subprocess.run([vrf, "render", path, "--quiet", "--set", "image.png=false",
                        "--set", f"image.width={SIZE}", "--set", f"image.height={SIZE}",
                        "--set", f"sampling.step={step!r}", "--set", 'sampling.traversal="all-hits"',
                        "-o", out], check=True)
        print(f"wrote {out} (step {step!r})")


if __name__ == "__main__":
    main()
