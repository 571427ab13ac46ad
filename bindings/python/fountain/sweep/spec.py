"""The sweep file: reading, checking (errors name file:line:col, like a
scene's) and expanding into variants.

    sweep: 1
    scene: scenes/wedge_fountain.yaml   # relative to the sweep file's folder
    frames: 120                         # optional, else the scene's duration
    parameters:                         # scene paths as in --set
      emitters.top.rate: [0.05, 0.1, 0.2, 0.4]
      modules.film.adhesion: {range: [500, 2000], count: 3}
    combine: product                    # product | zip | {type: random, count: N, seed: S}
    metrics: [transitions.film->spray.mass, ledger.held]
    contact_sheet: {frame: 96, tile: [320, 180]}
    checkpoint_every: 24                # optional (frames)
    retries: 2                          # optional
    timeout: 3600                       # optional, seconds per variant run
"""

import copy
import difflib
import hashlib
import itertools
import os
import pathlib
import random
import subprocess

import yaml

from .engine import find_engine
from .scene_paths import reach, set_path, split_path

KEYS = ("sweep", "scene", "frames", "parameters", "combine", "metrics", "contact_sheet", "checkpoint_every",
        "retries", "timeout")
REQUIRED = ("sweep", "scene", "parameters")
STATS_KEYS = ("frame", "time", "modules", "transitions", "ledger")
LEDGER_KEYS = ("emitted", "alive", "held", "drained", "culled", "injected", "recirculated", "imbalance")
DEFAULT_TILE = (320, 180)
DEFAULT_CHECKPOINT_EVERY = 24


class SweepError(Exception):
    """A mistake in a sweep file, at file:line:col (1-based; 0 when unknown)."""

    def __init__(self, file, line, column, message):
        self.file, self.line, self.column, self.message = file, line, column, message
        where = f"{file}:{line}:{column}" if line else str(file)
        super().__init__(f"{where}: error: {message}")


class Variant:
    """One point of the sweep: its values, its resolved scene and that scene's hash."""

    def __init__(self, index, values, scene, text, digest):
        self.index = index
        self.name = f"w{index:04d}"
        self.values = values  # {parameter path: value}, in the sweep file's order
        self.scene = scene
        self.text = text  # variant.yaml
        self.hash = digest

    def label(self):
        return [self.name] + [f"{p}={format_value(v)}" for p, v in self.values.items()]


class Sweep:
    def __init__(self, file):
        self.file = file
        self.scene_path = None
        self.frames = None
        self.parameters = {}  # path -> values (list) or {"range": (lo, hi)} for continuous random draws
        self.combine = "product"
        self.random_count = 0
        self.random_seed = 0
        self.metrics = []
        self.sheet = {"frame": None, "tile": DEFAULT_TILE, "columns": None}
        self.checkpoint_every = DEFAULT_CHECKPOINT_EVERY
        self.retries = 2
        self.timeout = None
        self.base_scene = None
        self.variants = []


def format_value(v):
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        return "[" + ",".join(format_value(x) for x in v) + "]"
    return str(v)


# ---------------------------------------------------------------- reading

def _load_nodes(source, base_dir):
    """(file name for messages, folder relative paths start from, root node)."""
    if isinstance(source, dict):
        node = yaml.representer.SafeRepresenter().represent_data(source)
        return "<sweep dict>", pathlib.Path(base_dir or os.getcwd()), node
    path = pathlib.Path(source)
    try:
        text = path.read_text()
    except OSError as e:
        raise SweepError(str(source), 0, 0, f"cannot read the sweep file: {e.strerror}") from None
    try:
        loader = yaml.SafeLoader(text)
        try:
            node = loader.get_single_node()
        finally:
            loader.dispose()
    except yaml.MarkedYAMLError as e:
        m = e.problem_mark
        raise SweepError(str(source), m.line + 1 if m else 0, m.column + 1 if m else 0,
                         f"not valid YAML: {e.problem}") from None
    return str(source), path.resolve().parent, node


def _value(node):
    return yaml.constructor.SafeConstructor().construct_object(node, deep=True)


class _Checker:
    def __init__(self, file):
        self.file = file

    def fail(self, node, message):
        m = getattr(node, "start_mark", None)
        raise SweepError(self.file, m.line + 1 if m else 0, m.column + 1 if m else 0, message)

    def mapping(self, node, what):
        if not isinstance(node, yaml.MappingNode):
            self.fail(node, f"{what} must be a mapping")
        out = {}
        for k, v in node.value:
            key = _value(k)
            if not isinstance(key, str):
                self.fail(k, f"{what}: keys must be strings, got {key!r}")
            if key in out:
                self.fail(k, f"{what}: '{key}' is given twice")
            out[key] = (k, v)
        return out

    def known_keys(self, entries, known, what):
        for key, (knode, _) in entries.items():
            if key not in known:
                hint = difflib.get_close_matches(key, known, n=1)
                more = f" (did you mean '{hint[0]}'?)" if hint else f" (known keys: {', '.join(known)})"
                self.fail(knode, f"{what}unknown key '{key}'{more}")

    def integer(self, node, what, low):
        v = _value(node)
        if isinstance(v, bool) or not isinstance(v, int):
            self.fail(node, f"{what} must be a whole number, got {v!r}")
        if v < low:
            self.fail(node, f"{what} must be at least {low}, got {v}")
        return v

    def number(self, node, what):
        v = _value(node)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or v != v:
            self.fail(node, f"{what} must be a number, got {v!r}")
        return v


def _range_values(c, node, path):
    spec = c.mapping(node, f"parameters.{path}")
    c.known_keys(spec, ["range", "count"], f"parameters.{path}: ")
    if "range" not in spec:
        c.fail(node, f"parameters.{path}: a mapping needs 'range: [low, high]' (and 'count')")
    rnode = spec["range"][1]
    bounds = _value(rnode)
    if not isinstance(bounds, list) or len(bounds) != 2:
        c.fail(rnode, f"parameters.{path}.range must be [low, high]")
    lo, hi = (c.number(n, f"parameters.{path}.range") for n in rnode.value)
    if hi < lo:
        c.fail(rnode, f"parameters.{path}.range [{lo}, {hi}] is empty: low is above high")
    if "count" not in spec:
        return None, (lo, hi)
    cnode = spec["count"][1]
    count = c.integer(cnode, f"parameters.{path}.count", 0)
    if count == 0:
        c.fail(cnode, f"parameters.{path}: the range is empty (count 0)")
    if lo == hi and count > 1:
        c.fail(cnode, f"parameters.{path}: range [{lo}, {hi}] holds one value, not {count}")
    if count == 1:
        return [lo], (lo, hi)
    values = [lo + (hi - lo) * i / (count - 1) for i in range(count)]
    values[-1] = hi
    if isinstance(lo, int) and isinstance(hi, int) and (hi - lo) % (count - 1) == 0:
        values = [lo + (hi - lo) // (count - 1) * i for i in range(count)]
    return values, (lo, hi)


# ------------------------------------------------------- the scene's paths

def _check_with_engine(scene_file, assignments):
    """fountain-engine --check with --set values: (ok, its message)."""
    cmd = [find_engine(), "--quiet", "--check"]
    for a in assignments:
        cmd += ["--set", a]
    r = subprocess.run(cmd + [str(scene_file)], capture_output=True, text=True, timeout=120)
    lines = [s for s in (r.stderr + r.stdout).splitlines() if "error: " in s]
    message = lines[-1] if lines else (r.stderr + r.stdout).strip()
    if assignments:  # the engine's words without its "FILE: error: " and its --set guess
        message = message.split("error: ", 1)[-1].removesuffix(" (a value given with --set?)")
    return r.returncode == 0, message


def _yaml_scalar(value):
    return yaml.safe_dump(value, default_flow_style=True, width=1 << 30).strip().removesuffix("...").strip()


def _check_parameter(c, knode, path, parts, values, sweep):
    scene = sweep.base_scene
    if parts is None:
        c.fail(knode, f"parameters: '{path}' is not a scene path (path.to.key or list[index] as in --set)")
    found, reached = reach(scene, parts)
    if found == len(parts):
        return
    shown = ".".join(str(p) for p in parts[:found]) or "the scene"
    missing = parts[found]
    if isinstance(missing, int) or found < len(parts) - 1 or not isinstance(reached, dict):
        what = f"element [{missing}]" if isinstance(missing, int) else f"'{missing}'"
        have = f" (it has: {', '.join(map(str, reached))})" if isinstance(reached, dict) and reached else ""
        c.fail(knode, f"parameters: '{path}': the scene {sweep.scene_path.name} has no {what} in {shown}{have}")
    # A key the scene file leaves at its default: ask the engine's schema.
    first = values[0] if values else None
    ok, message = _check_with_engine(sweep.scene_path, [f"{path}={_yaml_scalar(first)}"])
    if not ok and "unknown key" in message:
        c.fail(knode, f"parameters: '{path}' is not a key of the scene {sweep.scene_path.name}: {message}")


def _check_metric(c, node, metric, sweep):
    parts = metric.split(".")
    modules = list((sweep.base_scene.get("modules") or {}).keys())
    if parts[0] not in STATS_KEYS:
        c.fail(node, f"metrics: '{metric}' is not in the stats records (they hold {', '.join(STATS_KEYS)})")
    if parts[0] in ("frame", "time") and len(parts) > 1:
        c.fail(node, f"metrics: '{parts[0]}' is a number, '{metric}' goes below it")
    if parts[0] in ("modules", "transitions", "ledger") and len(parts) < 2:
        c.fail(node, f"metrics: '{metric}' names a whole section; name one value below it")
    if parts[0] == "ledger" and (len(parts) != 2 or parts[1] not in LEDGER_KEYS):
        c.fail(node, f"metrics: '{metric}': the ledger holds {', '.join(LEDGER_KEYS)}")
    if parts[0] == "modules" and parts[1] not in modules:
        c.fail(node, f"metrics: '{metric}': the scene has no module '{parts[1]}' (it has {', '.join(modules)})")
    if parts[0] == "transitions":
        ends = parts[1].split("->")
        if len(ends) != 2 or any(e not in modules for e in ends):
            c.fail(node, f"metrics: '{metric}': a transition is named FROM->TO with the scene's modules "
                         f"({', '.join(modules)})")


# ------------------------------------------------------------------ load

def load(source, base_dir=None, check_paths=True):
    """Reads and checks a sweep (a file path or a dict of the same
    structure); returns a Sweep with its variants. SweepError on a mistake."""
    file, here, root = _load_nodes(source, base_dir)
    c = _Checker(file)
    s = Sweep(file)
    top = c.mapping(root, "the sweep")
    c.known_keys(top, list(KEYS), "")
    if "sweep" in top and _value(top["sweep"][1]) != 1:
        c.fail(top["sweep"][1], f"sweep: this version reads format 1, got {_value(top['sweep'][1])!r}")
    for key in REQUIRED:
        if key not in top:
            c.fail(root, f"missing required key '{key}'")

    snode = top["scene"][1]
    scene = _value(snode)
    if not isinstance(scene, str) or not scene:
        c.fail(snode, "scene must be the path of a scene file")
    s.scene_path = (here / scene).resolve()
    if not s.scene_path.is_file():
        c.fail(snode, f"scene: file not found: {s.scene_path}")
    try:
        s.base_scene = yaml.safe_load(s.scene_path.read_text())
    except yaml.YAMLError as e:
        c.fail(snode, f"scene: {s.scene_path} is not valid YAML: {e}")
    if not isinstance(s.base_scene, dict):
        c.fail(snode, f"scene: {s.scene_path} is not a scene (not a mapping)")
    if check_paths:
        ok, message = _check_with_engine(s.scene_path, [])
        if not ok:
            c.fail(snode, f"scene: the scene does not load: {message}")

    if "frames" in top:
        s.frames = c.integer(top["frames"][1], "frames", 1)
    for key, low in (("checkpoint_every", 1), ("retries", 0)):
        if key in top:
            setattr(s, key, c.integer(top[key][1], key, low))
    if "timeout" in top:
        tnode = top["timeout"][1]
        s.timeout = c.number(tnode, "timeout")
        if s.timeout <= 0:
            c.fail(tnode, "timeout must be a positive number of seconds")

    pnode = top["parameters"][1]
    params = c.mapping(pnode, "parameters")
    if not params:
        c.fail(pnode, "parameters: give at least one scene path to vary")

    cnode = top["combine"][1] if "combine" in top else None
    combine = _value(cnode) if cnode is not None else "product"
    if isinstance(combine, str):
        if combine == "random":
            c.fail(cnode, "combine: random draws a number of variants: write "
                          "combine: {type: random, count: N, seed: S}")
        if combine not in ("product", "zip"):
            c.fail(cnode, f"combine must be product, zip or {{type: random, count: N, seed: S}}, got '{combine}'")
        s.combine = combine
    else:
        spec = c.mapping(cnode, "combine")
        c.known_keys(spec, ["type", "count", "seed"], "combine: ")
        if "type" not in spec or _value(spec["type"][1]) != "random":
            c.fail(cnode, "combine: a mapping is {type: random, count: N, seed: S}")
        if "count" not in spec:
            c.fail(cnode, "combine: random needs count (the number of variants to draw)")
        s.combine = "random"
        s.random_count = c.integer(spec["count"][1], "combine.count", 1)
        s.random_seed = c.integer(spec["seed"][1], "combine.seed", 0) if "seed" in spec else 0

    nodes = {}
    for path, (knode, vnode) in params.items():
        if isinstance(vnode, yaml.MappingNode):
            values, bounds = _range_values(c, vnode, path)
            if values is None:
                if s.combine != "random":
                    c.fail(vnode, f"parameters.{path}: a range needs a count (only combine: random draws "
                                  "from a range without one)")
                s.parameters[path] = {"range": bounds}
            else:
                s.parameters[path] = values
        elif isinstance(vnode, yaml.SequenceNode):
            values = _value(vnode)
            if not values:
                c.fail(vnode, f"parameters.{path}: the list of values is empty")
            s.parameters[path] = values
        else:
            c.fail(vnode, f"parameters.{path}: give a list of values or {{range: [low, high], count: N}}")
        nodes[path] = (knode, vnode)
    if s.combine == "zip":
        lengths = {p: len(v) for p, v in s.parameters.items()}
        if len(set(lengths.values())) > 1:
            c.fail(cnode, "combine: zip pairs the values one by one, so every parameter needs as many; got " +
                   ", ".join(f"{p}: {n}" for p, n in lengths.items()))

    if "metrics" in top:
        mnode = top["metrics"][1]
        if not isinstance(mnode, yaml.SequenceNode):
            c.fail(mnode, "metrics must be a list of stats paths")
        for item in mnode.value:
            m = _value(item)
            if not isinstance(m, str) or not m:
                c.fail(item, f"metrics: each entry is a stats path like ledger.held, got {m!r}")
            _check_metric(c, item, m, s)
            s.metrics.append(m)

    frames = s.frames if s.frames is not None else _scene_frames(s.base_scene)
    if "contact_sheet" in top:
        shnode = top["contact_sheet"][1]
        if _value(shnode) is False:
            s.sheet = None
        else:
            sheet = c.mapping(shnode, "contact_sheet")
            c.known_keys(sheet, ["frame", "tile", "columns"], "contact_sheet: ")
            if "frame" in sheet:
                fnode = sheet["frame"][1]
                s.sheet["frame"] = c.integer(fnode, "contact_sheet.frame", 0)
                if s.sheet["frame"] > frames:
                    c.fail(fnode, f"contact_sheet.frame {s.sheet['frame']} is after the last frame ({frames})")
            if "tile" in sheet:
                tnode = sheet["tile"][1]
                tile = _value(tnode)
                if (not isinstance(tile, list) or len(tile) != 2 or
                        any(isinstance(v, bool) or not isinstance(v, int) or v < 16 or v > 4096 for v in tile)):
                    c.fail(tnode, "contact_sheet.tile must be [width, height] in pixels (16 to 4096)")
                s.sheet["tile"] = tuple(tile)
            if "columns" in sheet:
                s.sheet["columns"] = c.integer(sheet["columns"][1], "contact_sheet.columns", 1)
    if s.sheet is not None and s.sheet["frame"] is None:
        s.sheet["frame"] = frames

    if check_paths:
        for path, values in s.parameters.items():
            knode, vnode = nodes[path]
            first = values if isinstance(values, list) else [values["range"][0]]
            _check_parameter(c, knode, path, split_path(path), first, s)
    else:
        for path in s.parameters:
            if split_path(path) is None:
                c.fail(nodes[path][0], f"parameters: '{path}' is not a scene path")
    s.variants = _expand(s)
    return s


def _scene_frames(scene):
    sim = scene.get("simulation") or {}
    return round(float(sim.get("duration", 10)) * float(sim.get("frame_rate", 24)))


# ------------------------------------------------------------- variants

def _combinations(s):
    paths = list(s.parameters)
    if s.combine == "product":
        return [dict(zip(paths, combo)) for combo in itertools.product(*(s.parameters[p] for p in paths))]
    if s.combine == "zip":
        return [dict(zip(paths, combo)) for combo in zip(*(s.parameters[p] for p in paths))]
    rng = random.Random(s.random_seed)
    out = []
    for _ in range(s.random_count):
        point = {}
        for p in paths:
            v = s.parameters[p]
            if isinstance(v, list):
                point[p] = v[rng.randrange(len(v))]
            else:
                lo, hi = v["range"]
                point[p] = rng.randint(lo, hi) if isinstance(lo, int) and isinstance(hi, int) else rng.uniform(lo, hi)
        out.append(point)
    return out


def resolve_scene(s, values):
    """The variant's scene: the base scene with the values set, mesh paths
    made absolute (variant.yaml lives in another folder), simulation.duration
    from `frames`, and previews switched on for the contact sheet."""
    scene = copy.deepcopy(s.base_scene)
    for path, v in values.items():
        set_path(scene, split_path(path), v)
    base = s.scene_path.parent
    for g in (scene.get("geometry") or {}).values():
        if isinstance(g, dict) and isinstance(g.get("mesh"), str) and not os.path.isabs(g["mesh"]):
            g["mesh"] = str((base / g["mesh"]).resolve())
    sim = scene.setdefault("simulation", {})
    if s.frames is not None and isinstance(sim, dict):
        rate = sim.get("frame_rate", 24)
        if isinstance(rate, (int, float)) and not isinstance(rate, bool) and rate > 0:
            sim["duration"] = s.frames / rate
    output = scene.setdefault("output", {})
    if isinstance(output, dict):
        output.pop("dir", None)  # the sweep gives --out
        if s.sheet is not None and output.get("preview", True) is False:
            output["preview"] = {"size": list(s.sheet["tile"])}
    return scene


def _expand(s):
    variants = []
    for i, values in enumerate(_combinations(s)):
        scene = resolve_scene(s, values)
        body = yaml.safe_dump(scene, sort_keys=False, default_flow_style=None, width=100)
        text = (f"# variant w{i:04d}: " + ", ".join(f"{p}={format_value(v)}" for p, v in values.items()) +
                f"\n# the scene {s.scene_path} with these values\n" + body)
        digest = hashlib.sha256(body.encode())  # what runs, and the meshes it reads
        for g in (scene.get("geometry") or {}).values():
            mesh = g.get("mesh") if isinstance(g, dict) else None
            if isinstance(mesh, str) and os.path.isfile(mesh):
                digest.update(hashlib.sha256(pathlib.Path(mesh).read_bytes()).digest())
        variants.append(Variant(i, values, scene, text, digest.hexdigest()))
    return variants
