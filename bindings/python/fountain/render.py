"""``fountain-render OUT``: finished frames of an output folder with Blender's
Cycles (headless, on the CPU).

    fountain-render OUT [--frames A:B] [--size W H] [--samples N] [--blend-only]
                        [--no-motion-blur]

writes ``OUT/render/frame_NNNN.png`` and ``OUT/render/fountain.blend`` (the
assembled scene). This side checks the folder, runs
``blender -b --python-exit-code 1 -P render_blender.py`` (the script next to
this file, run by Blender's own Python) and moves the results into place:
Blender writes into a hidden folder, so a failed render leaves OUT/render as
it was. Blender is found as $FOUNTAIN_BLENDER or ``blender`` on PATH
(``bash build.sh render OUT`` installs Debian's).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys

from . import shot as _shot
from .shot import Shot, ShotError

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "render_blender.py")
DEFAULT_SAMPLES = 32


def needed_files(s, frames):
    """The files the Blender scene is built from, for the frames rendered."""
    if not s.camera:
        raise ShotError(f"{s.manifest_path}: no \"camera\" (the render uses the preview camera)")
    if not s.geometry:
        raise ShotError(f"{s.manifest_path}: no \"geometry\" (run with output.geometry: true)")
    spray = "spray_mesh" if s.has("spray_mesh") else "spray_vdb"  # the mesh carries velocities
    return s.needed(frames, {"film_mesh": s.film_modules(), "pool_mesh": s.pool_modules()}, [spray])


def find_blender():
    exe = os.environ.get("FOUNTAIN_BLENDER") or shutil.which("blender")
    if not exe:
        raise ShotError("Blender not found (set FOUNTAIN_BLENDER or put blender on PATH; "
                        "`bash build.sh render OUT` installs Debian 12's blender and python3-numpy)")
    return exe


def render(out, frames=None, size=None, samples=DEFAULT_SAMPLES, blend_only=False, motion_blur=True,
           quiet=True):
    """Check OUT, run Blender, move the frames and the .blend into OUT/render.
    ``frames`` is "A:B" or None (all written frames). Returns the paths written."""
    s = Shot(out)
    chosen = _shot.frame_range(frames, s) if frames else list(s.frames)
    if samples < 1:
        raise ShotError(f"--samples {samples}: must be at least 1")
    if size is not None and (size[0] < 1 or size[1] < 1):
        raise ShotError(f"--size {size[0]} {size[1]}: must be positive")
    s.require(needed_files(s, chosen))
    exe = find_blender()
    final = os.path.join(s.out, "render")
    created = not os.path.isdir(final)
    os.makedirs(final, exist_ok=True)
    tmp = os.path.join(final, f".tmp-{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    job = {"out": s.out, "frames": chosen, "size": list(size or s.camera.get("size", [960, 540])),
           "samples": samples, "blend_only": blend_only, "motion_blur": motion_blur, "dest": tmp}
    try:
        with open(os.path.join(tmp, "job.json"), "w") as f:
            json.dump(job, f)
        cmd = [exe, "-b", "--factory-startup", "--python-exit-code", "1", "-P", SCRIPT,
               "--", os.path.join(tmp, "job.json")]
        r = subprocess.run(cmd, stdout=subprocess.PIPE if quiet else None, stderr=subprocess.STDOUT, text=True)
        if r.returncode != 0:
            log = r.stdout[-4000:] if quiet and r.stdout else ""
            raise RuntimeError(f"Blender failed (exit {r.returncode}): {' '.join(cmd)}\n{log}")
        names = ["fountain.blend"] + ([] if blend_only else [f"frame_{f:04d}.png" for f in chosen])
        for n in names:
            if not os.path.isfile(os.path.join(tmp, n)):
                raise RuntimeError(f"Blender exited without writing {n}")
        for n in names:
            os.replace(os.path.join(tmp, n), os.path.join(final, n))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        if created and not os.listdir(final):
            os.rmdir(final)  # a failed first render leaves no empty folder
    return [os.path.join(final, n) for n in names]


def main(argv=None):
    p = argparse.ArgumentParser(prog="fountain-render", description=(
        "Render a Fountain output folder with Blender's Cycles: OUT/render/frame_NNNN.png "
        "and OUT/render/fountain.blend."))
    p.add_argument("out", metavar="OUT", help="output folder of a run (holds fountain.json)")
    p.add_argument("--frames", metavar="A:B", help="render the written frames A..B (inclusive); default all")
    p.add_argument("--size", nargs=2, type=int, metavar=("W", "H"), help="image size (default: the camera's)")
    p.add_argument("--samples", type=int, default=DEFAULT_SAMPLES, help=f"Cycles samples (default {DEFAULT_SAMPLES})")
    p.add_argument("--blend-only", action="store_true", help="assemble and save fountain.blend, render nothing")
    p.add_argument("--no-motion-blur", action="store_true", help="switch off motion blur from the velocities")
    p.add_argument("--verbose", action="store_true", help="show Blender's output")
    args = p.parse_args(argv)
    try:
        written = render(args.out, args.frames, args.size, args.samples, args.blend_only,
                         not args.no_motion_blur, quiet=not args.verbose)
    except ShotError as e:
        return _shot.fail("fountain-render", e)
    except RuntimeError as e:
        print(f"fountain-render: error: {e}", file=sys.stderr)
        return 1
    print(f"fountain-render: wrote {len(written)} files to {os.path.dirname(written[0])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
