"""Scene paths in the --set syntax ('a.b[2].c'): parsing, reaching into a
scene mapping, and setting a value there."""

import copy
import re

_INDEX = re.compile(r"^(.*?)((?:\[\d+\])+)$")


def split_path(path):
    """'a.b[2].c' -> ['a', 'b', 2, 'c'] (the --set syntax); None if malformed."""
    parts = []
    for key in path.split("."):
        m = _INDEX.match(key)
        name, idx = (m.group(1), m.group(2)) if m else (key, "")
        if not name and not idx:
            return None
        if "[" in name or "]" in name:
            return None
        if name:
            parts.append(name)
        parts += [int(i) for i in re.findall(r"\[(\d+)\]", idx)]
    return parts


def reach(scene, parts):
    """How far `parts` reach into the scene: (number of parts found, the node reached)."""
    cur = scene
    for i, p in enumerate(parts):
        if isinstance(p, int):
            if not isinstance(cur, list) or p >= len(cur):
                return i, cur
            cur = cur[p]
        else:
            if not isinstance(cur, dict) or p not in cur:
                return i, cur
            cur = cur[p]
    return len(parts), cur


def set_path(scene, parts, value):
    cur = scene
    for p in parts[:-1]:
        cur = cur[p]
    cur[parts[-1]] = copy.deepcopy(value)
