"""The wedge fountain's committed meshes are what its generator writes."""

import os
import subprocess
import sys

SCENES = os.path.join(os.path.dirname(__file__), "..", "..", "scenes")


def test_committed_meshes_are_fresh():
    r = subprocess.run([sys.executable, os.path.join(SCENES, "generate_wedge_fountain.py"), "--check"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
