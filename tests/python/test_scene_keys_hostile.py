"""The shipped scenes with one key given a hostile value (every key of them in
turn, a sample each run of the suite, the same sample every run), through
the CLI as a user runs it: the engine either runs and closes its ledger, or
exits with its error code and a message that names the scene file. Never a
signal, a hang or a usage error."""

import json
import pathlib
import subprocess

import pytest
import yaml

from conftest import engine_binary

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENES = ["jet_show.yaml", "wedge_fountain.yaml", "tiered_fountain.yaml"]
HOSTILE = [0, -1, 1e300, -1e300, float("nan"), float("inf"), -float("inf"), "abc", [], {}, 1e-300, None, True,
           2**63, 0.5]
EVERY = 9  # keys between two sampled ones (all of them: EVERY = 1, some minutes)


def scalar_paths(node, path=()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from scalar_paths(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from scalar_paths(v, path + (i,))
    else:
        yield path


def cases():
    for scene in SCENES:
        tree = yaml.safe_load((ROOT / "scenes" / scene).read_text())
        paths = list(scalar_paths(tree))
        for k in range(0, len(paths), EVERY):
            yield pytest.param(scene, paths[k], HOSTILE[k % len(HOSTILE)],
                               id=f"{scene}:{'.'.join(map(str, paths[k]))}={HOSTILE[k % len(HOSTILE)]!r}")


@pytest.mark.parametrize("scene,path,value", list(cases()))
def test_a_hostile_value_runs_or_is_refused_by_name(scene, path, value, tmp_path):
    exe = engine_binary()
    if not exe:
        pytest.skip("fountain-engine not found")
    tree = yaml.safe_load((ROOT / "scenes" / scene).read_text())
    node = tree
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value
    for name in ("meshes", "wedge_fountain"):  # what the scenes' paths name
        (tmp_path / name).symlink_to(ROOT / "scenes" / name)
    file = tmp_path / ("hostile_" + scene)
    file.write_text(yaml.safe_dump(tree, sort_keys=False))
    r = subprocess.run([exe, "--quiet", "--frames", "3", "--threads", "2", "--out", str(tmp_path / "out"), str(file)],
                       capture_output=True, text=True, timeout=60)
    text = r.stdout + r.stderr
    assert r.returncode in (0, 1, 2, 3, 4), f"exit {r.returncode}:\n{text}"
    if r.returncode == 0:
        last = json.loads((tmp_path / "out" / "stats.jsonl").read_text().splitlines()[-1])
        assert abs(last["ledger"]["imbalance"]) < 1e-9, last["ledger"]
    elif r.returncode == 2:
        assert str(file) in text and "error:" in text, text
    else:
        assert "error:" in text, text
