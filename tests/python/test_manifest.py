"""OUT/fountain.json from Python's run(out=...): the same manifest as the CLI's."""

import json

import fountain


def test_run_out_writes_the_manifest(jet_path, tmp_path):
    out = tmp_path / "out"
    sim = fountain.Simulation(jet_path, overrides={"output.particles": True, "output.every": 2})
    sim.run(frames=5, out=out)
    m = json.loads((out / "fountain.json").read_text())
    assert m["format"] == "fountain-output" and m["version"] == 1
    assert m["frames"] == [2, 4]
    assert m["time_codes"] == {"start": 2, "end": 4}
    assert m["every"] == 2
    assert m["frame_rate"] == sim.frame_rate
    assert set(m["modules"]) == set(sim.modules)
    # The patterns name exactly the files written.
    pattern = m["files"]["particles"]
    written = {str(p.relative_to(out)) for p in (out / "particles").iterdir()}
    named = {pattern.format(module=name, frame=f) for f in m["frames"] for name in m["modules"]}
    assert written and written <= named


def test_a_continued_run_keeps_the_earlier_frames(jet_path, tmp_path):
    out, state = tmp_path / "out", tmp_path / "jet.state"
    first = fountain.Simulation(jet_path)
    first.run(frames=3, out=out)
    first.save_state(state)
    resumed = fountain.Simulation(jet_path)
    resumed.load_state(state)
    resumed.run(frames=2, out=out)
    m = json.loads((out / "fountain.json").read_text())
    assert m["frames"] == [1, 2, 3, 4, 5]
    assert m["time_codes"] == {"start": 1, "end": 5}
