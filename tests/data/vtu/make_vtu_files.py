#!/usr/bin/env python3
"""Writes the binary .vtu/.pvtu test files: the split .pvtu fixtures in tests/data/vtu/ and the
malformed files in tests/corpus/
(listed with their expected messages in tests/corpus/vtu.tsv). Run it from anywhere; the output is
deterministic (zlib level 6), so re-running it leaves the committed files unchanged.
hex_ascii.vtu is hand-written and not produced here; files written by VTK and OpenFOAM themselves
are in tests/data/real/ and tests/data/openfoam/ (tests/data/real/make_fixtures.sh)."""

import base64
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.path.join(HERE, "..", "..", "corpus")

FORMATS = {"Int8": "b", "UInt8": "B", "Int16": "h", "UInt16": "H", "Int32": "i", "UInt32": "I",
           "Int64": "q", "UInt64": "Q", "Float32": "f", "Float64": "d"}


def pack(vtype, values, endian="<"):
    return struct.pack(endian + FORMATS[vtype] * len(values), *values)


class Appended:
    """Collects appended arrays; header words are UInt32 or UInt64, blocks zlib or raw."""

    def __init__(self, header64=False, compressed=False, block=32768, b64=False):
        self.word = "Q" if header64 else "I"
        self.compressed = compressed
        self.block = block
        self.b64 = b64
        self.payload = b""

    def encode(self, data):
        w = "<" + self.word
        if not self.compressed:
            header, body = struct.pack(w, len(data)), data
        else:
            blocks = [data[i:i + self.block] for i in range(0, len(data), self.block)]
            comp = [zlib.compress(b, 6) for b in blocks]
            header = struct.pack(w, len(blocks)) + struct.pack(w, self.block) + \
                struct.pack(w, len(data) % self.block) + b"".join(struct.pack(w, len(c)) for c in comp)
            body = b"".join(comp)
        if self.b64:
            if self.compressed:
                return base64.b64encode(header) + base64.b64encode(body)
            return base64.b64encode(header + body)
        return header + body

    def add(self, data):
        offset = len(self.payload)
        self.payload += self.encode(data)
        return offset

    def section(self):
        enc = "base64" if self.b64 else "raw"
        return b'  <AppendedData encoding="' + enc.encode() + b'">\n   _' + self.payload + b"\n  </AppendedData>\n"


def write(path, data):
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def box_grid(nx, ny, nz, h):
    points, cells = [], []
    for k in range(nz + 1):
        for j in range(ny + 1):
            for i in range(nx + 1):
                points.append((i * h, j * h, k * h))
    sx, sy = nx + 1, (nx + 1) * (ny + 1)
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                b = i + sx * j + sy * k
                cells.append([b, b + 1, b + 1 + sx, b + sx, b + sy, b + sy + 1, b + sy + 1 + sx, b + sy + sx])
    return points, cells


def flat(rows):
    return [v for row in rows for v in row]


def piece_xml(points, cells, point_arrays, cell_arrays, appended=None, ascii=False):
    """A one-piece .vtu; arrays are (name, type, components, values)."""

    def array(name, vtype, comps, values):
        head = f'<DataArray type="{vtype}" Name="{name}" NumberOfComponents="{comps}" '
        if ascii:
            return head + 'format="ascii">' + " ".join(repr(v) for v in values) + "</DataArray>\n"
        return head + f'format="appended" offset="{appended.add(pack(vtype, values))}"/>\n'

    body = f'<Piece NumberOfPoints="{len(points)}" NumberOfCells="{len(cells)}">\n<PointData>\n'
    body += "".join(array(*a) for a in point_arrays) + "</PointData>\n<CellData>\n"
    body += "".join(array(*a) for a in cell_arrays) + "</CellData>\n<Points>\n"
    body += array("Points", "Float32", 3, flat(points)) + "</Points>\n<Cells>\n"
    body += array("connectivity", "Int64", 1, flat(cells))
    body += array("offsets", "Int64", 1, [8 * (c + 1) for c in range(len(cells))])
    body += array("types", "UInt8", 1, [12] * len(cells)) + "</Cells>\n</Piece>\n"
    return body


def vtu_file(body, appended=None, attrs=""):
    head = '<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian"'
    if appended is not None:
        head += ' header_type="' + ("UInt64" if appended.word == "Q" else "UInt32") + '"'
        if appended.compressed:
            head += ' compressor="vtkZLibDataCompressor"'
    head += attrs + ">\n<UnstructuredGrid>\n" + body + "</UnstructuredGrid>\n"
    tail = appended.section() if appended is not None else b""
    return head.encode() + tail + b"</VTKFile>\n"


def pvtu_text(sources, point_names=("p",)):
    arrays = "".join(f'    <PDataArray type="Float32" Name="{n}"/>\n' for n in point_names)
    pieces = "".join(f'  <Piece Source="{s}"/>\n' for s in sources)
    return (f'<?xml version="1.0"?>\n<VTKFile type="PUnstructuredGrid" version="0.1" byte_order="LittleEndian">\n'
            f'<PUnstructuredGrid GhostLevel="0">\n  <PPointData>\n{arrays}  </PPointData>\n'
            f'  <PPoints>\n    <PDataArray type="Float32" NumberOfComponents="3"/>\n  </PPoints>\n'
            f'{pieces}</PUnstructuredGrid>\n</VTKFile>\n')


def box_pieces(with_ids):
    """The 2x1x1 box (node id i + 3 j + 6 k) as two one-cell pieces sharing the x = 1 face."""
    points, cells = box_grid(2, 1, 1, 1.0)
    pieces = []
    for cell in range(2):
        local = [n for n in range(len(points)) if n % 3 in (cell, cell + 1)]
        index = {n: i for i, n in enumerate(local)}
        # Each piece lists its nodes in its own order: reversed in piece 1.
        if cell == 1:
            local.reverse()
            index = {n: i for i, n in enumerate(local)}
        pts = [points[n] for n in local]
        conn = [[index[n] for n in cells[cell]]]
        parrays = [("p", "Float32", 1, [float(n) + 0.5 * cell for n in local])]
        if with_ids:
            parrays.append(("GlobalNodeIds", "Int64", 1, [1000 + n for n in local]))
        pieces.append((pts, conn, parrays, [("c", "Int32", 1, [10 + cell])]))
    return pieces


def pvtu_fixtures():
    for with_ids, stem in ((True, "box_ids"), (False, "box_coords")):
        sources = []
        for i, (pts, conn, parrays, carrays) in enumerate(box_pieces(with_ids)):
            name = f"{stem}_{i}.vtu"
            if i == 0:
                data = vtu_file(piece_xml(pts, conn, parrays, carrays, ascii=True))
            else:
                a = Appended(compressed=True, b64=True)
                data = vtu_file(piece_xml(pts, conn, parrays, carrays, appended=a), a)
            write(os.path.join(HERE, name), data)
            sources.append(name)
        write(os.path.join(HERE, stem + ".pvtu"), pvtu_text(sources, ["p"] + (["GlobalNodeIds"] if with_ids else [])))


ASCII_BOX_POINTS = "0 0 0 1 0 0 2 0 0 0 1 0 1 1 0 2 1 0 0 0 1 1 0 1 2 0 1 0 1 1 1 1 1 2 1 1"


def ascii_vtu(points=ASCII_BOX_POINTS, conn="0 1 4 3 6 7 10 9 1 2 5 4 7 8 11 10", offsets="8 16", types="12 12",
              cell_data="", counts='NumberOfPoints="12" NumberOfCells="2"', attrs="", points_type="Float32",
              drop=()):
    parts = {
        "points": f'<Points>\n<DataArray type="{points_type}" NumberOfComponents="3" format="ascii">{points}</DataArray>\n</Points>\n',
        "cells": ('<Cells>\n'
                  + ("" if "conn" in drop else f'<DataArray type="Int32" Name="connectivity" format="ascii">{conn}</DataArray>\n')
                  + ("" if "offsets" in drop else f'<DataArray type="Int32" Name="offsets" format="ascii">{offsets}</DataArray>\n')
                  + f'<DataArray type="UInt8" Name="types" format="ascii">{types}</DataArray>\n</Cells>\n'),
    }
    body = f"<Piece {counts}>\n"
    if cell_data:
        body += "<CellData>\n" + cell_data + "</CellData>\n"
    body += "".join(v for k, v in parts.items() if k not in drop)
    body += "</Piece>\n"
    return (f'<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian"{attrs}>\n'
            f"<UnstructuredGrid>\n{body}</UnstructuredGrid>\n</VTKFile>\n")


def appended_points_vtu(payload, number_of_points=12, header64=False, compressed=False, offset=0):
    attrs = ' header_type="UInt64"' if header64 else ""
    if compressed:
        attrs += ' compressor="vtkZLibDataCompressor"'
    return (f'<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian"{attrs}>\n'
            f'<UnstructuredGrid>\n<Piece NumberOfPoints="{number_of_points}" NumberOfCells="0">\n'
            f'<Points>\n<DataArray type="Float32" Name="Points" NumberOfComponents="3" format="appended" offset="{offset}"/>\n'
            f'</Points>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding="raw">\n_').encode() + payload + \
        b"\n</AppendedData>\n</VTKFile>\n"


def corpus():
    entries = []

    def add(name, data, expected):
        write(os.path.join(CORPUS, name), data)
        entries.append((name, expected))

    box_points = pack("Float32", [float(v) for v in ASCII_BOX_POINTS.split()])
    add("vtu_bad_xml.vtu", ascii_vtu().replace("</Points>", "</Pointz>"), "line 7: XML error: Start-end tags mismatch")
    add("vtu_lz4.vtu", ascii_vtu(attrs=' compressor="vtkLZ4DataCompressor"'), "compressor 'vtkLZ4DataCompressor' is not supported")
    add("vtu_bad_header_type.vtu", ascii_vtu(attrs=' header_type="UInt16"'), "header_type 'UInt16' is not supported")
    add("vtu_bad_version.vtu", ascii_vtu().replace('version="0.1"', 'version="3.0"'), "version '3.0' is not supported")
    bad64 = base64.b64encode(struct.pack("<I", 144) + box_points).decode()
    bad64 = bad64[:20] + "!" + bad64[21:]
    add("vtu_bad_base64.vtu",
        ascii_vtu().replace('format="ascii">' + ASCII_BOX_POINTS, 'format="binary">' + bad64),
        "invalid base64 character '!' at character 20")
    bad_zlib = struct.pack("<IIII", 1, 144, 144, 20) + b"\x78\x9c" + b"\x55" * 18
    add("vtu_bad_zlib.vtu", appended_points_vtu(bad_zlib, compressed=True), "block 0: corrupt zlib block")
    good = struct.pack("<I", 144) + box_points
    add("vtu_truncated_appended.vtu", appended_points_vtu(good[:100]), "declares 144 bytes but only 97 remain")
    add("vtu_offset_past_end.vtu", appended_points_vtu(good, offset=4096), "offset 4096 is past the end of the appended data")
    add("vtu_wrong_point_count.vtu", ascii_vtu(points=ASCII_BOX_POINTS.rsplit(" ", 3)[0]),
        "holds 33 values, expected 36 (NumberOfPoints 12 x 3 components)")
    add("vtu_wrong_cell_data_count.vtu",
        ascii_vtu(cell_data='<DataArray type="Float32" Name="p" format="ascii">1 2 3</DataArray>\n'),
        'DataArray "p" (line 6): holds 3 values, expected 2 (NumberOfCells 2 x 1 components)')
    add("vtu_connectivity_range.vtu", ascii_vtu(conn="0 1 4 3 6 7 10 9 1 2 5 4 7 8 12 10"),
        "node id 12 at index 14 is out of range [0, 12)")
    add("vtu_offsets_decreasing.vtu", ascii_vtu(offsets="16 8"), "offsets must not decrease: cell 1 ends at 8 after 16")
    add("vtu_unknown_type.vtu", ascii_vtu(points_type="Float128"), "unknown type 'Float128'")
    add("vtu_missing_points.vtu", ascii_vtu(drop=("points",)), "missing <Points>")
    add("vtu_missing_cells.vtu", ascii_vtu(drop=("cells",)), "missing <Cells>")
    add("vtu_missing_offsets.vtu", ascii_vtu(drop=("offsets",)), 'missing DataArray "offsets"')
    add("vtu_huge_points.vtu", ascii_vtu(counts='NumberOfPoints="1000000000000000" NumberOfCells="2"'),
        "NumberOfPoints 1000000000000000 exceeds the 32-bit limit")
    add("vtu_points_beyond_file.vtu",
        appended_points_vtu(struct.pack("<Q", 4000000000 * 12) + box_points, number_of_points=4000000000, header64=True),
        "declares 48000000000 bytes but only 145 remain")
    bomb = struct.pack("<IIII", 1, 1200000000, 1200000000, 20) + zlib.compress(b"\0" * 1000)[:20]
    add("vtu_zip_bomb.vtu", appended_points_vtu(bomb, number_of_points=100000000, compressed=True),
        "beyond zlib's maximum ratio")
    add("vtu_not_hex.vtu", ascii_vtu(conn="0 1 3 6 1 2 5 4 7 8 11 10", offsets="4 12", types="10 12"),
        "1 of 2 cells are not hexahedra (1 VTK_TETRA")
    add("vtu_missing_piece.pvtu", pvtu_text(["vtu_pieces/absent_0.vtu"]), 'piece 0 "absent_0.vtu": cannot read piece file')
    os.makedirs(os.path.join(CORPUS, "vtu_pieces"), exist_ok=True)
    for i, (pts, conn, parrays, carrays) in enumerate(box_pieces(False)):
        if i == 1:
            parrays = [("q", "Float32", 1, parrays[0][3])]
        write(os.path.join(CORPUS, "vtu_pieces", f"mismatch_{i}.vtu"), vtu_file(piece_xml(pts, conn, parrays, carrays, ascii=True)))
    add("vtu_array_mismatch.pvtu", pvtu_text(["vtu_pieces/mismatch_0.vtu", "vtu_pieces/mismatch_1.vtu"]),
        'piece 1: has no point array "p" (piece 0 has it)')
    add("vtu_wrong_root.pvtu", ascii_vtu(), "type 'UnstructuredGrid' is not PUnstructuredGrid")

    # One line per file: name<TAB>substring the one-line InputError must contain.
    write(os.path.join(CORPUS, "vtu.tsv"), "".join(f"{n}\t{e}\n" for n, e in entries))


if __name__ == "__main__":
    pvtu_fixtures()
    corpus()
