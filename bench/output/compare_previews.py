#!/usr/bin/env python3
"""How two runs' previews differ, frame by frame (8-bit RGB PNGs).

    compare_previews.py A/preview B/preview [--every N]

Prints, per compared frame and in total, the share of pixels that differ,
the mean absolute difference over all pixels and over the differing ones
(0-255 per channel) and the largest; numpy only (the PNGs are decoded here,
as the engine writes them: 8-bit, row filters none, SUB or UP).
"""
import argparse
import pathlib
import struct
import sys
import zlib

import numpy as np


def read_png(path):
    data = pathlib.Path(path).read_bytes()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    at, idat, width, height, channels = 8, [], 0, 0, 0
    while at < len(data):
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        body = data[at + 8:at + 8 + length]
        at += 12 + length
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            if depth != 8 or colour not in (0, 2, 6) or body[12] != 0:
                raise ValueError(f"{path}: only 8-bit, non-interlaced grey/RGB/RGBA")
            channels = {0: 1, 2: 3, 6: 4}[colour]
        elif kind == b"IDAT":
            idat.append(body)
    raw = np.frombuffer(zlib.decompress(b"".join(idat)), np.uint8).reshape(height, 1 + width * channels)
    out = np.zeros((height, width * channels), np.int32)
    prev = np.zeros(width * channels, np.int32)
    for y in range(height):
        f, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        if f == 0:
            cur = line
        elif f == 1:  # SUB: a running sum along each channel
            cur = np.cumsum(line.reshape(width, channels), axis=0).reshape(-1) & 255
        elif f == 2:
            cur = (line + prev) & 255
        else:  # the engine's PNGs use SUB (tools/output/png_io.cpp)
            raise ValueError(f"{path}: row filter {f} (only the engine's none, SUB and UP are read)")
        out[y], prev = cur, cur
    return out.reshape(height, width, channels)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--every", type=int, default=1, help="compare every Nth frame file")
    args = ap.parse_args()
    names = sorted(p.name for p in pathlib.Path(args.a).glob("frame_*.png"))[:: args.every]
    if not names:
        sys.exit(f"no frame_*.png in {args.a}")
    total_px = total_diff = total_abs = 0
    worst = 0
    for name in names:
        a, b = read_png(pathlib.Path(args.a) / name), read_png(pathlib.Path(args.b) / name)
        if a.shape != b.shape:
            sys.exit(f"{name}: sizes differ")
        d = np.abs(a - b)
        differs = d.max(axis=2) > 0
        n = int(differs.sum())
        print(f"{name}: {100 * n / differs.size:.3f}% of pixels differ, mean |diff| {d.mean():.4f}, "
              f"over those {d[differs].mean() if n else 0:.1f}, largest {int(d.max())}")
        total_px += differs.size
        total_diff += n
        total_abs += float(d.sum())
        worst = max(worst, int(d.max()))
    print(f"{len(names)} frames: {100 * total_diff / total_px:.3f}% of pixels differ, "
          f"mean |diff| {total_abs / (3 * total_px):.4f} per channel, largest {worst}")


if __name__ == "__main__":
    main()
