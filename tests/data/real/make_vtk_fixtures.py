#!/usr/bin/env python3
"""Writes the VTK fixtures in tests/data/real/ with VTK's own writers (python3-vtk9), so the
readers are tested on what VTK itself writes rather than on what this project thinks it writes.
Run by make_fixtures.sh, never by the build: the outputs are checked in.

The mesh is a 3x2x2 box of hexahedra, node (i, j, k) at x = 0.5 i, y = 0.25 j, z = 1 + 0.125 k
(dyadic, so every writer's ascii precision holds the values exactly), node id i + 4 j + 12 k,
cell id i + 3 j + 6 k. Arrays (the formulas the tests check against):
  point "U"        Float32 x3  (y, -x, 0.5 z)
  point "p"        Float64     x y + z
  cell  "cell_c"   Float64     cx + 2 cy + 3 cz at the cell centre (cx, cy, cz)
  cell  "cell_id"  Int32       the cell id
  cell  "vtkOriginalCellIds"  vtkIdType  the cell id (as ParaView's filters add it)
  point "GlobalNodeIds"  Int64 (vtkTypeInt64Array)  5000000000 + node id (past 32 bits, as vrf's 64-bit ids)
  field "TimeValue"      Float64, 0.25 (dataset-level, as ParaView writes it; readers drop it)
U's L2-norm range is computed before writing, as ParaView does to colour by magnitude, so the
writers emit the InformationKey (XML) and METADATA INFORMATION (legacy) blocks they then carry.
"""

import os
import sys

from vtkmodules.vtkCommonCore import (vtkDoubleArray, vtkFloatArray, vtkIdTypeArray, vtkIntArray, vtkTypeInt64Array, vtkPoints,
                                      vtkVersion)
from vtkmodules.vtkCommonDataModel import VTK_HEXAHEDRON, VTK_VOXEL, vtkUnstructuredGrid
from vtkmodules.vtkIOLegacy import vtkUnstructuredGridWriter
from vtkmodules.vtkIOParallelXML import vtkXMLPUnstructuredGridWriter
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter

NX, NY, NZ = 3, 2, 2


def node_xyz(i, j, k):
    return 0.5 * i, 0.25 * j, 1.0 + 0.125 * k


def node_id(i, j, k):
    return i + (NX + 1) * j + (NX + 1) * (NY + 1) * k


def box(cell_type=VTK_HEXAHEDRON, double_points=False):
    grid = vtkUnstructuredGrid()
    points = vtkPoints()
    if double_points:
        points.SetDataTypeToDouble()
    else:
        points.SetDataTypeToFloat()
    u = vtkFloatArray()
    u.SetName("U")
    u.SetNumberOfComponents(3)
    p = vtkDoubleArray()
    p.SetName("p")
    # Not vtkIdTypeArray: VTK 9.1's legacy writer stores vtkIdType as 32-bit int and would wrap.
    ids = vtkTypeInt64Array()
    ids.SetName("GlobalNodeIds")
    for k in range(NZ + 1):
        for j in range(NY + 1):
            for i in range(NX + 1):
                x, y, z = node_xyz(i, j, k)
                points.InsertNextPoint(x, y, z)
                u.InsertNextTuple3(y, -x, 0.5 * z)
                p.InsertNextValue(x * y + z)
                ids.InsertNextValue(5000000000 + node_id(i, j, k))
    grid.SetPoints(points)
    grid.GetPointData().AddArray(u)
    grid.GetPointData().SetVectors(u)
    grid.GetPointData().AddArray(p)
    grid.GetPointData().SetScalars(p)  # legacy: SCALARS p double 1 + LOOKUP_TABLE
    grid.GetPointData().AddArray(ids)
    u.GetRange(-1)
    time = vtkDoubleArray()
    time.SetName("TimeValue")
    time.InsertNextValue(0.25)
    grid.GetFieldData().AddArray(time)
    c = vtkDoubleArray()
    c.SetName("cell_c")
    cell_ids = vtkIntArray()
    cell_ids.SetName("cell_id")
    original = vtkIdTypeArray()
    original.SetName("vtkOriginalCellIds")
    grid.Allocate(NX * NY * NZ)
    for k in range(NZ):
        for j in range(NY):
            for i in range(NX):
                n = lambda a, b, d: node_id(i + a, j + b, k + d)
                if cell_type == VTK_VOXEL:  # x fastest, then y, then z
                    corners = [n(0, 0, 0), n(1, 0, 0), n(0, 1, 0), n(1, 1, 0),
                               n(0, 0, 1), n(1, 0, 1), n(0, 1, 1), n(1, 1, 1)]
                else:  # counter-clockwise bottom face, then top face
                    corners = [n(0, 0, 0), n(1, 0, 0), n(1, 1, 0), n(0, 1, 0),
                               n(0, 0, 1), n(1, 0, 1), n(1, 1, 1), n(0, 1, 1)]
                grid.InsertNextCell(cell_type, 8, corners)
                x0, y0, z0 = node_xyz(i, j, k)
                x1, y1, z1 = node_xyz(i + 1, j + 1, k + 1)
                c.InsertNextValue(0.5 * (x0 + x1) + 2 * 0.5 * (y0 + y1) + 3 * 0.5 * (z0 + z1))
                cell_ids.InsertNextValue(i + NX * j + NX * NY * k)
                original.InsertNextValue(i + NX * j + NX * NY * k)
    grid.GetCellData().AddArray(c)
    grid.GetCellData().AddArray(cell_ids)
    grid.GetCellData().AddArray(original)
    return grid


def write(writer, grid, path):
    writer.SetInputData(grid)
    writer.SetFileName(path)
    if writer.Write() != 1:
        sys.exit(f"VTK failed to write {path}")


def main(out):
    os.makedirs(out, exist_ok=True)
    grid = box()
    for name, binary in (("box_legacy_ascii.vtk", False), ("box_legacy_binary.vtk", True)):
        w = vtkUnstructuredGridWriter()
        if binary:
            w.SetFileTypeToBinary()
        else:
            w.SetFileTypeToASCII()
        write(w, grid, os.path.join(out, name))

    # name, data mode, raw appended, zlib, 64-bit headers
    xml = [("box_ascii.vtu", "ascii", False, False, True),
           ("box_binary_inline.vtu", "binary", False, False, True),
           ("box_binary_inline_zlib.vtu", "binary", False, True, True),
           ("box_appended_raw.vtu", "appended", True, False, True),
           ("box_appended_base64.vtu", "appended", False, False, True),
           ("box_appended_zlib.vtu", "appended", True, True, True),
           ("box_appended_zlib_uint32.vtu", "appended", True, True, False),
           ("box_appended_raw_uint32.vtu", "appended", True, False, False)]
    for name, mode, raw, zlib, header64 in xml:
        w = vtkXMLUnstructuredGridWriter()
        {"ascii": w.SetDataModeToAscii, "binary": w.SetDataModeToBinary, "appended": w.SetDataModeToAppended}[mode]()
        w.SetEncodeAppendedData(0 if raw else 1)
        if zlib:
            w.SetCompressorTypeToZLib()
        else:
            w.SetCompressorTypeToNone()
        if header64:
            w.SetHeaderTypeToUInt64()
        else:
            w.SetHeaderTypeToUInt32()
        write(w, grid, os.path.join(out, name))

    w = vtkXMLUnstructuredGridWriter()
    w.SetDataModeToAppended()
    w.SetEncodeAppendedData(0)
    write(w, box(VTK_VOXEL), os.path.join(out, "box_voxel.vtu"))

    # ParaView's "Save Data" defaults on a mesh with Float64 points: appended raw, zlib, UInt64.
    w = vtkXMLUnstructuredGridWriter()
    w.SetDataModeToAppended()
    w.SetEncodeAppendedData(0)
    w.SetCompressorTypeToZLib()
    w.SetHeaderTypeToUInt64()
    write(w, box(double_points=True), os.path.join(out, "box_points_float64.vtu"))

    pieces(grid, out, "box_pieces.pvtu")  # merged by GlobalNodeIds
    no_ids = vtkUnstructuredGrid()
    no_ids.DeepCopy(grid)
    no_ids.GetPointData().RemoveArray("GlobalNodeIds")
    pieces(no_ids, out, "box_pieces_no_ids.pvtu")  # merged by coordinates
    print(f"VTK {vtkVersion.GetVTKVersion()} wrote {out}")


def pieces(grid, out, name):
    """Two pieces split by VTK's own piece extraction, written by the parallel XML writer."""
    from vtkmodules.vtkFiltersParallel import vtkExtractUnstructuredGridPiece
    extract = vtkExtractUnstructuredGridPiece()
    extract.SetInputData(grid)
    w = vtkXMLPUnstructuredGridWriter()
    w.SetInputConnection(extract.GetOutputPort())
    w.SetFileName(os.path.join(out, name))
    w.SetNumberOfPieces(2)
    w.SetStartPiece(0)
    w.SetEndPiece(1)
    w.SetDataModeToAppended()
    w.SetEncodeAppendedData(0)
    w.SetCompressorTypeToZLib()
    if w.Write() != 1:
        sys.exit(f"VTK failed to write {name}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__)))
