#!/usr/bin/env python3
"""Measures what a new user sees in vrf's first picture (issue 14): how much of the image the
mesh covers in its limiting dimension, and how much contrast the PNG preview has inside it.

    tools/first_picture_check.py FRAME.exr [FRAME.exr ...] [--json]

For each frame it reads the EXR (its alpha says where the mesh is: alpha > 0) and the PNG preview
beside it (FRAME.png, the codes a user looks at), and prints

    coverage   max(alpha>0 column extent / width, alpha>0 row extent / height): the fraction of
               the image the mesh spans in its limiting dimension (1.0 = touches both edges);
    p5 p50 p95 percentiles of the preview's luma, 0.2126 R + 0.7152 G + 0.0722 B in PNG codes
               (0..255, Rec. 709 weights applied to the encoded codes), over the alpha > 0 pixels;
    spread     p95 - p5.

Issue 14's targets for a default render: coverage >= 0.80, spread >= 60, p95 <= 245.

Only the Python standard library: the EXR reader understands what vrf writes (scanline, ZIP or
no compression, FLOAT or HALF channels); the PNG reader 8- and 16-bit greyscale/RGB(A), no
interlace. Anything else is refused with a message.
"""

import json
import math
import os
import struct
import sys
import zlib


def fail(message):
    sys.exit("first_picture_check: " + message)


# ---------------------------------------------------------------------------------------- EXR
def _read_attribute(data, at):
    end = data.index(b"\0", at)
    name = data[at:end].decode()
    if not name:
        return None, None, None, end + 1
    type_end = data.index(b"\0", end + 1)
    kind = data[end + 1:type_end].decode()
    (size,) = struct.unpack_from("<i", data, type_end + 1)
    start = type_end + 5
    return name, kind, data[start:start + size], start + size


def read_exr(path):
    """Width, height and every channel: {name: list of floats, row-major, top row first}."""
    data = open(path, "rb").read()
    if data[:4] != b"\x76\x2f\x31\x01":
        fail(path + ": not an OpenEXR file")
    if struct.unpack_from("<I", data, 4)[0] & 0x1e00:
        fail(path + ": only single-part scanline EXR files are read")
    at = 8
    channels, window, compression = [], None, None
    while True:
        name, kind, value, at = _read_attribute(data, at)
        if name is None:
            break
        if name == "channels":
            p = 0
            while value[p] != 0:
                end = value.index(b"\0", p)
                (pixel_type,) = struct.unpack_from("<i", value, end + 1)
                channels.append((value[p:end].decode(), pixel_type))
                p = end + 1 + 16
        elif name == "dataWindow":
            window = struct.unpack("<4i", value)
        elif name == "compression":
            compression = value[0]
    if window is None or compression not in (0, 3):  # NO_COMPRESSION, ZIP_COMPRESSION
        fail(path + ": compression %s is not read (vrf writes none or ZIP)" % compression)
    x0, y0, x1, y1 = window
    width, height = x1 - x0 + 1, y1 - y0 + 1
    sizes = {0: 4, 1: 2, 2: 4}  # UINT, HALF, FLOAT
    names = [n for n, _ in channels]
    if "A" not in names:
        fail(path + ": no A channel")
    row_bytes = sum(sizes[t] * width for _, t in channels)
    lines_per_block = 16 if compression == 3 else 1
    blocks = (height + lines_per_block - 1) // lines_per_block
    offsets = struct.unpack_from("<%dQ" % blocks, data, at)
    planes = {n: [] for n in names}
    for offset in offsets:
        y, size = struct.unpack_from("<ii", data, offset)
        chunk = data[offset + 8:offset + 8 + size]
        lines = min(lines_per_block, y1 - y + 1)
        if compression == 3 and size < row_bytes * lines:
            # ZIP: zlib, then a byte delta predictor, then the two halves interleaved.
            t = bytearray(zlib.decompress(chunk))
            for i in range(1, len(t)):
                t[i] = (t[i - 1] + t[i] - 128) & 0xFF
            half = (len(t) + 1) // 2
            raw = bytearray(len(t))
            raw[0::2] = t[:half]
            raw[1::2] = t[half:]
            chunk = bytes(raw)
        p = 0
        for _ in range(lines):
            for name, pixel_type in channels:
                n = sizes[pixel_type] * width
                fmt = ("<%de" if pixel_type == 1 else ("<%dI" if pixel_type == 0 else "<%df")) % width
                planes[name].extend(struct.unpack_from(fmt, chunk, p))
                p += n
    return width, height, planes


# ---------------------------------------------------------------------------------------- PNG
def read_png_luma(path):
    """Width, height and the luma of every pixel in 8-bit codes (list of floats)."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail(path + ": not a PNG file")
    at, idat, header = 8, [], None
    while at < len(data):
        (length,) = struct.unpack_from(">I", data, at)
        kind = data[at + 4:at + 8]
        body = data[at + 8:at + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
        at += 12 + length
    width, height, depth, colour, _, _, interlace = header
    samples = {0: 1, 2: 3, 4: 2, 6: 4}.get(colour)
    if samples is None or depth not in (8, 16) or interlace:
        fail(path + ": only 8/16-bit grey or RGB(A) non-interlaced PNGs are read")
    bpp = samples * depth // 8
    stride = width * bpp
    raw = zlib.decompress(b"".join(idat))
    previous = bytearray(stride)
    luma = []
    scale = 1.0 if depth == 8 else 255.0 / 65535.0
    for row in range(height):
        kind = raw[row * (stride + 1)]
        line = bytearray(raw[row * (stride + 1) + 1:(row + 1) * (stride + 1)])
        if kind == 1:
            for i in range(bpp, stride):
                line[i] = (line[i] + line[i - bpp]) & 0xFF
        elif kind == 2:
            line = bytearray((a + b) & 0xFF for a, b in zip(line, previous))
        elif kind == 3:
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + previous[i]) >> 1)) & 0xFF
        elif kind == 4:
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = previous[i]
                c = previous[i - bpp] if i >= bpp else 0
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                predictor = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + predictor) & 0xFF
        previous = line
        fmt = ">%dH" % (stride // 2) if depth == 16 else None
        values = struct.unpack(fmt, line) if fmt else line
        for x in range(width):
            v = values[x * samples:(x + 1) * samples]
            if samples >= 3:
                y = 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2]
            else:
                y = v[0]
            luma.append(y * scale)
    return width, height, luma


# -------------------------------------------------------------------------------------- measure
def percentile(sorted_values, q):
    """Linear interpolation between closest ranks (numpy's default)."""
    if not sorted_values:
        return float("nan")
    position = (len(sorted_values) - 1) * q / 100.0
    low = math.floor(position)
    high = min(low + 1, len(sorted_values) - 1)
    return sorted_values[low] + (sorted_values[high] - sorted_values[low]) * (position - low)


def measure(exr_path):
    width, height, planes = read_exr(exr_path)
    alpha = planes["A"]
    png_path = os.path.splitext(exr_path)[0] + ".png"
    png_width, png_height, luma = read_png_luma(png_path)
    if (png_width, png_height) != (width, height):
        fail(png_path + ": size differs from " + exr_path)
    columns, rows, inside = set(), set(), []
    for p, a in enumerate(alpha):
        if a > 0.0:
            columns.add(p % width)
            rows.add(p // width)
            inside.append(luma[p])
    inside.sort()
    x_extent = (max(columns) - min(columns) + 1) / width if columns else 0.0
    y_extent = (max(rows) - min(rows) + 1) / height if rows else 0.0
    p5, p50, p95 = (percentile(inside, q) for q in (5, 50, 95))
    return {"file": exr_path, "width": width, "height": height, "coverage": max(x_extent, y_extent),
            "coverage_x": x_extent, "coverage_y": y_extent, "p5": p5, "p50": p50, "p95": p95,
            "spread": p95 - p5}


def main(argv):
    as_json = "--json" in argv
    paths = [a for a in argv if a != "--json"]
    if not paths:
        fail("usage: first_picture_check.py FRAME.exr [...] [--json]")
    results = [measure(p) for p in paths]
    if as_json:
        print(json.dumps(results, indent=2))
        return
    print("%-40s %8s %5s %5s %5s %6s" % ("frame", "coverage", "p5", "p50", "p95", "spread"))
    for r in results:
        print("%-40s %8.2f %5.0f %5.0f %5.0f %6.0f" % (os.path.basename(r["file"]), r["coverage"], r["p5"],
                                                       r["p50"], r["p95"], r["spread"]))


if __name__ == "__main__":
    main(sys.argv[1:])
