"""Finding the fountain-engine executable a sweep runs (on each worker)."""

import os
import pathlib
import shutil


def find_engine():
    """FOUNTAIN_ENGINE, else the engine of the build tree this package lies
    in (BUILD/python/fountain -> BUILD/bin), else fountain-engine on PATH."""
    env = os.environ.get("FOUNTAIN_ENGINE")
    if env:
        return env
    package = pathlib.Path(__file__).resolve().parent.parent  # .../fountain
    cand = package.parent.parent / "bin" / "fountain-engine"
    if cand.is_file() and os.access(cand, os.X_OK):
        return str(cand)
    found = shutil.which("fountain-engine")
    if found:
        return found
    raise FileNotFoundError("fountain-engine not found: build it, put it on PATH or set FOUNTAIN_ENGINE")
