"""Fountain: fountain water from composed fluid modules.

    import fountain
    sim = fountain.Simulation("scenes/wedge_fountain.yaml")   # or a dict
    sim.run(frames=24, out="out/py")
    film = sim.modules["film"].particles   # numpy views (see docs/python.md)

The engine lives in the extension ``fountain._fountain``; this package
re-exports it and adds pure-Python helpers (``fountain.PointEmitter``).
"""

from ._fountain import (  # noqa: F401
    FountainError,
    HookError,
    Module,
    OutputError,
    PluginError,
    SceneError,
    Simulation,
    __version__,
    abi_version,
    load_plugin,
    plugins,
    set_log_level,
)
from ._hooks import PointEmitter, stats_series  # noqa: F401

__all__ = [
    "Simulation",
    "Module",
    "load_plugin",
    "plugins",
    "set_log_level",
    "FountainError",
    "SceneError",
    "PluginError",
    "OutputError",
    "HookError",
    "PointEmitter",
    "stats_series",
    "__version__",
    "abi_version",
]
