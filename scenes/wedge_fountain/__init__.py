"""The wedge-cube fountain's reference geometry, by concept; run it with
scenes/generate_wedge_fountain.py (docs/wedge-fountain.md).

  dimensions  every dimension of the column, basin and channel
  solids      the column, basin and channel as manifold3d solids
  mesh        canonical mesh, its verification, OBJ text
  scene_data  the derived coordinates a scene needs, as stable JSON
"""

import sys

try:
    import manifold3d  # noqa: F401  (solids and mesh need it)
except ImportError:  # pragma: no cover - message for a fresh checkout
    sys.exit("generate_wedge_fountain.py: needs manifold3d "
             "(listed in requirements-dev.txt; pip install manifold3d)")
