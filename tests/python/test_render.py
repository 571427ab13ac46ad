"""fountain-render: finished Cycles frames of an output folder (docs/rendering.md).

The Blender cases need Debian's Blender 3.4 (`bash build.sh test` installs
it); without it they are skipped. The bad-input cases run everywhere.
"""

import json
import math
import os
import shutil
import subprocess

import numpy as np
import pytest

from shot_fixture import box, make_output, read_png, write_ply

from fountain import render

HAVE_BLENDER = bool(os.environ.get("FOUNTAIN_BLENDER") or shutil.which("blender"))
needs_blender = pytest.mark.skipif(not HAVE_BLENDER, reason="Blender is not installed (bash build.sh render OUT installs it: Debian 12 blender + python3-numpy)")
ARGS = ["--size", "192", "108", "--samples", "4"]


def _files(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def _read_obj_triangles(path):
    pts, uvs, tris = [], [], []
    for line in open(path):
        w = line.split()
        if not w:
            continue
        if w[0] == "v":
            pts.append([float(x) for x in w[1:4]])
        elif w[0] == "vt":
            uvs.append([float(x) for x in w[1:3]])
        elif w[0] == "f":
            tris.append([int(c.split("/")[0]) - 1 for c in w[1:4]])
    return np.array(pts), np.array(tris)


def newly_wet_pixels(out, frame_a, frame_b, size):
    """Pixels of the camera image showing wet-map texels of the film's
    geometry that are dry in frame_a and wet in frame_b, on triangles that
    face the camera (texel layout of docs/outputs.md)."""
    m = json.loads((out / "fountain.json").read_text())
    cam = m["camera"]
    eye, target, up = (np.array(cam[k], float) for k in ("eye", "target", "up"))
    zc = (eye - target) / np.linalg.norm(eye - target)
    xc = np.cross(up, zc)
    xc /= np.linalg.norm(xc)
    yc = np.cross(zc, xc)
    w, h = size
    f = 0.5 * h / math.tan(math.radians(cam["fov"]) / 2)
    pixels = set()
    for geo in m["geometry"].values():
        module = geo.get("wetmap_module")
        if not module:
            continue
        pts, tris = _read_obj_triangles(out / geo["file"])
        wa, wb = (read_png(out / m["files"]["wetmap"].format(module=module, frame=fr))[..., 0]
                  for fr in (frame_a, frame_b))
        cols = math.ceil(math.sqrt(len(tris)))
        res = wa.shape[1] // cols
        for t, (i0, i1, i2) in enumerate(tris):
            p0, p1, p2 = pts[i0], pts[i1], pts[i2]
            n = np.cross(p1 - p0, p2 - p0)
            if np.dot(n, eye - p0) <= 0:
                continue
            c, r = t % cols, t // cols
            for a in range(res):
                for b in range(res - a):
                    y = wa.shape[0] - 1 - (r * res + b)
                    x = c * res + a
                    if not (wa[y, x] < 128 <= wb[y, x]):
                        continue
                    u, v = (a + 0.5) / res, (b + 0.5) / res
                    if u + v > 1:
                        continue
                    d = p0 + u * (p1 - p0) + v * (p2 - p0) - eye
                    depth = -np.dot(d, zc)
                    px = w / 2 + f * np.dot(d, xc) / depth
                    py = h / 2 - f * np.dot(d, yc) / depth
                    if 0 <= px < w and 0 <= py < h:
                        pixels.add((int(py), int(px)))
    return pixels


def luminance(png, pixels):
    img = read_png(png).astype(float)
    rows, cols = zip(*pixels)
    return float(np.mean(img[list(rows), list(cols), :3] @ [0.2126, 0.7152, 0.0722]))


# --- bad input (no Blender needed) -----------------------------------------

@pytest.mark.parametrize("missing", ["fountain.json", "film/film_0001.ply", "geometry/basin.obj",
                                     "wetmap/film_0001.png", "pool/pool_0000.ply"])
def test_missing_file(tmp_path, capsys, missing):
    make_output(tmp_path, frames=(0, 1), outputs={"film_mesh", "pool_mesh", "wetmap", "wetmap_uv"})
    (tmp_path / missing).unlink()
    before = _files(tmp_path)
    assert render.main([str(tmp_path)] + ARGS) == 2
    err = capsys.readouterr().err
    assert missing in err and "missing file" in err
    assert _files(tmp_path) == before  # no render/ folder, no temporary


def test_needs_the_camera_and_the_geometry(tmp_path, capsys):
    m = make_output(tmp_path, frames=(0,))
    del m["camera"]
    (tmp_path / "fountain.json").write_text(json.dumps(m))
    assert render.main([str(tmp_path)]) == 2
    assert 'no "camera"' in capsys.readouterr().err
    m = make_output(tmp_path, frames=(0,))
    del m["geometry"]
    (tmp_path / "fountain.json").write_text(json.dumps(m))
    assert render.main([str(tmp_path)]) == 2
    assert "output.geometry: true" in capsys.readouterr().err


def test_bad_options(tmp_path, capsys):
    make_output(tmp_path, frames=(0, 1))
    assert render.main([str(tmp_path), "--frames", "5:9"]) == 2
    assert "no written frame in that range" in capsys.readouterr().err
    assert render.main([str(tmp_path), "--frames", "x"]) == 2
    assert "expected A:B" in capsys.readouterr().err
    assert render.main([str(tmp_path), "--samples", "0"]) == 2
    assert not (tmp_path / "render").exists()


def test_failed_blender_leaves_nothing(tmp_path, monkeypatch, capsys):
    make_output(tmp_path, frames=(0,))
    monkeypatch.setenv("FOUNTAIN_BLENDER", "false")  # a "Blender" that fails at once
    assert render.main([str(tmp_path)] + ARGS) == 1
    assert "Blender failed (exit 1)" in capsys.readouterr().err
    assert not (tmp_path / "render").exists()


# --- Blender -----------------------------------------------------------------

@needs_blender
def test_frames_and_blend_of_a_synthetic_folder(tmp_path):
    make_output(tmp_path, frames=(0, 1, 2), outputs={"film_mesh", "pool_mesh", "wetmap", "wetmap_uv"})
    assert render.main([str(tmp_path), "--frames", "0:1"] + ARGS) == 0
    names = sorted(os.listdir(tmp_path / "render"))
    assert names == ["fountain.blend", "frame_0000.png", "frame_0001.png"]
    assert read_png(tmp_path / "render" / "frame_0001.png").shape == (108, 192, 3)
    # the fixture's wet map spreads over two more faces of the column in
    # frame 1: the stone that got wet since frame 0 is darker
    wet = newly_wet_pixels(tmp_path, 0, 1, (192, 108))
    assert len(wet) > 20
    dark0 = luminance(tmp_path / "render" / "frame_0000.png", wet)
    dark1 = luminance(tmp_path / "render" / "frame_0001.png", wet)
    assert dark1 < 0.8 * dark0, (dark0, dark1)


@needs_blender
def test_blend_only_and_motion_blur_flag(tmp_path):
    make_output(tmp_path, frames=(0, 1), outputs={"film_mesh", "wetmap", "wetmap_uv"})
    assert render.main([str(tmp_path), "--blend-only", "--no-motion-blur"]) == 0
    assert os.listdir(tmp_path / "render") == ["fountain.blend"]
    probe = ("import bpy; s = bpy.context.scene; "
             "print('PROBE', s.render.use_motion_blur, s.render.engine, "
             "sorted(o.name for o in bpy.data.objects), "
             "[i.filepath for i in bpy.data.images if i.source == 'SEQUENCE'], "
             "'velocity' in bpy.data.objects['film_0001'].data.attributes, "
             "s.camera.data.angle_y)")
    exe = os.environ.get("FOUNTAIN_BLENDER") or shutil.which("blender")
    r = subprocess.run([exe, "-b", str(tmp_path / "render" / "fountain.blend"), "--python-expr", probe],
                       capture_output=True, text=True)
    line = next(x for x in r.stdout.splitlines() if x.startswith("PROBE"))
    assert "PROBE False CYCLES" in line
    assert "'film_0000', 'film_0001'" in line and "'column'" in line and "'basin'" in line
    assert "'//../wetmap/film_0000.png'" in line  # relative to OUT/render, where the .blend lies
    assert line.split()[-2] == "True"  # the film's vx vy vz as Cycles' velocity attribute
    assert float(line.split()[-1]) == pytest.approx(math.radians(40), rel=1e-6)


@needs_blender
def test_motion_blur_follows_the_velocities(tmp_path):
    """The same frame twice with motion blur on, a film box at rest and one
    moving at 20 m/s: only the moving box's pixels change (the rest is the
    same bits: same scene, same samples), and they change a lot."""
    images = []
    for vx in (0.0, 20.0):
        out = tmp_path / f"vx{vx:g}"
        make_output(out, frames=(0,), outputs={"film_mesh"})
        p, f = box((-0.4, -0.5, 0.1), (0.4, -0.2, 0.6))
        cols = {"x": p[:, 0], "y": p[:, 1], "z": p[:, 2], "thickness": np.full(8, 0.3),
                "vx": np.full(8, vx), "vy": np.zeros(8), "vz": np.zeros(8)}
        write_ply(out / "film" / "film_0000.ply",
                  [(c, "float") for c in ("x", "y", "z", "thickness", "vx", "vy", "vz")], cols, f)
        assert render.main([str(out)] + ARGS) == 0
        images.append(read_png(out / "render" / "frame_0000.png").astype(int))
    diff = np.abs(images[0] - images[1]).max(axis=2)
    assert (diff == 0).sum() > 0.8 * diff.size
    assert (diff > 25).sum() > 100
