"""The contact sheet: one preview frame of every variant, scaled into a tile,
with the variant's name and parameter values burnt into it, laid out in a
grid (OUT/contact_sheet.png, its layout in OUT/contact_sheet.json). PNG is
read and written with zlib alone (8-bit, not interlaced: what the engine's
previews are)."""

import json
import math
import os
import pathlib
import re
import struct
import zlib

import numpy as np

from . import font

_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_CHANNELS = {0: 1, 2: 3, 4: 2, 6: 4}  # colour type -> samples per pixel
BACKGROUND = (24, 24, 24)
FAILED = (110, 24, 24)
INK = (255, 255, 255)
BAND = (0, 0, 0)


def read_png(path):
    """(h, w, 3) uint8 RGB of an 8-bit grey, grey+alpha, RGB or RGBA PNG."""
    data = pathlib.Path(path).read_bytes()
    if not data.startswith(_SIGNATURE):
        raise ValueError(f"{path}: not a PNG file")
    pos, idat, header = 8, [], None
    while pos + 8 <= len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    if header is None:
        raise ValueError(f"{path}: no IHDR chunk")
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in _CHANNELS or interlace != 0:
        raise ValueError(f"{path}: only 8-bit, non-interlaced grey/RGB(A) PNGs are read "
                         f"(bit depth {depth}, colour type {colour}, interlace {interlace})")
    bpp = _CHANNELS[colour]
    raw = np.frombuffer(zlib.decompress(b"".join(idat)), dtype=np.uint8)
    stride = width * bpp
    if raw.size != height * (stride + 1):
        raise ValueError(f"{path}: the image data has the wrong size")
    rows = raw.reshape(height, stride + 1)
    out = np.zeros((height, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.uint8)
    for y in range(height):
        kind, line = rows[y, 0], rows[y, 1:]
        if kind == 0:
            cur = line.copy()
        elif kind == 1:  # Sub: a running sum along the row, per channel
            cur = np.cumsum(line.reshape(width, bpp), axis=0, dtype=np.uint64).astype(np.uint8).reshape(-1)
        elif kind == 2:  # Up
            cur = line + prev
        elif kind in (3, 4):  # Average, Paeth: sequential along the row
            cur = _unfilter_sequential(kind, line, prev, bpp)
        else:
            raise ValueError(f"{path}: unknown PNG filter {kind}")
        out[y] = cur
        prev = cur
    img = out.reshape(height, width, bpp)
    if bpp in (1, 2):
        img = np.repeat(img[:, :, :1], 3, axis=2)
    return np.ascontiguousarray(img[:, :, :3])


def _unfilter_sequential(kind, line, prev, bpp):
    cur = np.zeros(line.size, dtype=np.int32)
    up = prev.astype(np.int32)
    src = line.astype(np.int32)
    for i in range(line.size):
        a = cur[i - bpp] if i >= bpp else 0
        b = up[i]
        if kind == 3:
            cur[i] = (src[i] + (a + b) // 2) & 255
        else:
            c = up[i - bpp] if i >= bpp else 0
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            cur[i] = (src[i] + pred) & 255
    return cur.astype(np.uint8)


def write_png(path, rgb):
    """Writes an (h, w, 3) uint8 image under a temporary name, then renames it."""
    rgb = np.ascontiguousarray(rgb, dtype=np.uint8)
    h, w, _ = rgb.shape
    raw = np.concatenate([np.zeros((h, 1), dtype=np.uint8), rgb.reshape(h, w * 3)], axis=1).tobytes()

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    png = (_SIGNATURE + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
           chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
    write_atomic(path, png)


def write_atomic(path, data):
    path = pathlib.Path(path)
    temp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    temp.write_bytes(data if isinstance(data, bytes) else data.encode())
    os.replace(temp, path)


def fit(img, size):
    """Scales `img` to fit (w, h) keeping its aspect, by averaging the source
    pixels that fall into each target pixel (or repeating them, upwards);
    centred on the background colour."""
    tw, th = size
    tile = np.empty((th, tw, 3), dtype=np.uint8)
    tile[:] = BACKGROUND
    h, w, _ = img.shape
    s = min(tw / w, th / h)
    nw, nh = max(1, round(w * s)), max(1, round(h * s))
    ys = np.minimum((np.arange(nh + 1) * h) // nh, h)
    xs = np.minimum((np.arange(nw + 1) * w) // nw, w)
    if nh <= h and nw <= w:
        acc = np.add.reduceat(np.add.reduceat(img.astype(np.float64), ys[:-1], axis=0), xs[:-1], axis=1)
        count = np.outer(np.diff(ys), np.diff(xs))[:, :, None]
        scaled = np.rint(acc / count).astype(np.uint8)
    else:
        scaled = img[((np.arange(nh) + 0.5) * h / nh).astype(int)][:, ((np.arange(nw) + 0.5) * w / nw).astype(int)]
    y0, x0 = (th - nh) // 2, (tw - nw) // 2
    tile[y0:y0 + nh, x0:x0 + nw] = scaled
    return tile


def fit_label(text, width, scale):
    """`text` made to fit `width` pixels, keeping the value of a
    'path.to.key=value': the path shrinks to its last key, then the text
    loses characters on the left ('..' says so)."""
    if font.text_width(text, scale) <= width:
        return text
    key, eq, value = text.partition("=")
    if eq and "." in key:
        text = key.rsplit(".", 1)[1] + "=" + value
        if font.text_width(text, scale) <= width:
            return text
    n = max(0, width // (font.ADVANCE * scale) - 2)
    return ".." + text[len(text) - n:] if n else ""


def burn_label(tile, lines, scale):
    """Draws `lines` of text at the bottom of the tile on a dark band; returns
    the band's rectangle and each line's (x, y) within the tile."""
    th, tw, _ = tile.shape
    pad = 2 * scale
    line_h = (font.HEIGHT + 2) * scale
    band_h = min(th, pad + line_h * len(lines))
    y0 = th - band_h
    tile[y0:, :] = (tile[y0:, :].astype(np.uint16) * 1 // 4 + np.array(BAND, np.uint16) * 3 // 4).astype(np.uint8)
    places = []
    for i, text in enumerate(lines):
        y = y0 + pad + i * line_h
        mask = font.text_mask(text, scale)
        mh, mw = mask.shape
        mh, mw = min(mh, th - y), min(mw, tw - pad)
        if mh > 0 and mw > 0:
            tile[y:y + mh, pad:pad + mw][mask[:mh, :mw]] = INK
        places.append((pad, y))
    return places


def preview_frame(variant_dir, frame):
    """The preview PNG of the variant for `frame`: that frame, else the last
    one written before it (output.every > 1), else the first one; None if
    the variant wrote no preview."""
    frames = {}
    for p in (pathlib.Path(variant_dir) / "preview").glob("frame_*.png"):
        m = re.fullmatch(r"frame_(\d+)\.png", p.name)
        if m:
            frames[int(m.group(1))] = p
    if not frames:
        return None
    earlier = [f for f in frames if f <= frame]
    return frames[max(earlier) if earlier else min(frames)]


def make_sheet(path, tiles, tile_size, columns=None):
    """tiles: list of dicts {variant, lines (label text), image (path or
    None), failed}. Writes the PNG at `path` and its layout next to it as
    JSON (each tile's rectangle, label lines and where they are drawn)."""
    tw, th = tile_size
    n = max(1, len(tiles))
    cols = columns or math.ceil(math.sqrt(n))
    rows = math.ceil(n / cols)
    gap = 2
    sheet = np.empty((rows * th + (rows + 1) * gap, cols * tw + (cols + 1) * gap, 3), dtype=np.uint8)
    sheet[:] = (0, 0, 0)
    scale = 2 if tw >= 480 else 1
    layout = []
    for i, t in enumerate(tiles):
        r, c = divmod(i, cols)
        x, y = gap + c * (tw + gap), gap + r * (th + gap)
        if t.get("image") is not None:
            tile = fit(read_png(t["image"]), (tw, th))
        else:
            tile = np.empty((th, tw, 3), dtype=np.uint8)
            tile[:] = FAILED if t.get("failed") else BACKGROUND
        lines = [fit_label(s, tw - 4 * scale, scale) for s in t["lines"]]
        places = burn_label(tile, lines, scale)
        sheet[y:y + th, x:x + tw] = tile
        layout.append({"variant": t["variant"], "x": x, "y": y, "width": tw, "height": th,
                       "image": str(t["image"]) if t.get("image") is not None else None,
                       "labels": [{"text": s, "x": x + px, "y": y + py, "scale": scale}
                                  for s, (px, py) in zip(lines, places)]})
    write_png(path, sheet)
    write_atomic(pathlib.Path(path).with_suffix(".json"), json.dumps({"tiles": layout}, indent=1) + "\n")
    return layout
