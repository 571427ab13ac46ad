"""Parameter sweeps ("wedges") of a scene on Dask.

    import fountain.sweep
    rows = fountain.sweep.run("wedge.sweep.yaml", out="out/wedge")   # or a dict; client=Client(...)

Each variant runs fountain-engine as its own process on a Dask worker; the
results are OUT/variants/wNNNN/, OUT/summary.csv, OUT/summary.json and
OUT/contact_sheet.png (docs/sweeps.md). The command line is fountain-sweep
(python -m fountain.sweep).
"""

from .cli import main  # noqa: F401
from .runner import local_cluster, run  # noqa: F401
from .spec import SweepError, load  # noqa: F401

__all__ = ["run", "load", "local_cluster", "SweepError", "main"]
