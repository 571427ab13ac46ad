#!/usr/bin/env python3
"""Compares two state files (--save-state) with the particles matched by id.

A module may permute its particles (plugin.h), so two runs that agree on
every particle can store them in another order. Every section but the
modules' particle stores must be byte for byte the same; a store must hold
the same channels, and each id the same bytes in every channel.
    compare_states.py A.state B.state    -> prints SAME, or DIFF and what
The layout is core/src/sim/state_file.cpp's and restart.cpp's (version 2).
"""
import struct
import sys

SIZES = {1: 4, 2: 8, 3: 4, 4: 4, 5: 8}  # ftn_scalar -> bytes


def sections(path):
    data = open(path, "rb").read()
    if data[:16] != b"FOUNTAIN-STATE\n\0":
        sys.exit(f"{path}: not a state file")
    version, _fingerprint, count = struct.unpack_from("<IQQ", data, 16)
    if version != 2:
        sys.exit(f"{path}: state version {version}, not 2")
    at, out = 60, []
    for _ in range(count):
        (n,) = struct.unpack_from("<Q", data, at)
        name = data[at + 8:at + 8 + n].decode()
        at += 8 + n
        size, _sum = struct.unpack_from("<QQ", data, at)
        at += 16
        out.append((name, data[at:at + size]))
        at += size
    return out


def store(b):
    """(held0 and count bytes, {channel: (stride, bytes)}, ids) of a module's section."""
    held0, count, channels = struct.unpack_from("<dQQ", b, 0)
    at, chans = 24, {}
    for _ in range(channels):
        (n,) = struct.unpack_from("<Q", b, at)
        name = b[at + 8:at + 8 + n].decode()
        at += 8 + n
        scalar, comps, size = struct.unpack_from("<IIQ", b, at)
        at += 16
        chans[name] = (SIZES[scalar] * comps, b[at:at + size])
        at += size
    ids = struct.unpack_from(f"<{count}Q", chans["id"][1]) if count else ()
    return b[:24], chans, ids, b[at:]


def by_id(chans, ids):
    order = sorted(range(len(ids)), key=lambda i: ids[i])
    return {c: b"".join(d[i * s:(i + 1) * s] for i in order) for c, (s, d) in chans.items()}


def compare(a, b):
    sa, sb = sections(a), sections(b)
    diffs = []
    if [n for n, _ in sa] != [n for n, _ in sb]:
        return ["the sections differ"]
    for (name, x), (_, y) in zip(sa, sb):
        if x == y:
            continue
        if not name.startswith("module ") or name.endswith("(its plugin's part)"):
            diffs.append(f"section '{name}'")
            continue
        hx, cx, ix, tx = store(x)
        hy, cy, iy, ty = store(y)
        if hx != hy or tx != ty or list(cx) != list(cy):
            diffs.append(f"section '{name}': count, held mass or channels")
            continue
        px, py = by_id(cx, ix), by_id(cy, iy)
        diffs += [f"section '{name}': channel '{c}' by id" for c in px if px[c] != py[c]]
    return diffs


if __name__ == "__main__":
    d = compare(sys.argv[1], sys.argv[2])
    print("SAME" if not d else "DIFF\n  " + "\n  ".join(d))
    sys.exit(1 if d else 0)
