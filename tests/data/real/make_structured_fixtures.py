#!/usr/bin/pvpython
"""Writes the structured-grid fixtures in tests/data/real/structured/ with VTK's own writers as
ParaView 5.11 ships them (run with /usr/bin/pvpython), so the structured readers are tested on
what VTK writes. Not run by the build: the outputs are checked in.
  /usr/bin/pvpython tests/data/real/make_structured_fixtures.py [OUT_DIR]

Grids (node (i, j, k), i fastest; every coordinate dyadic, so ascii output is exact):
  curvilinear "grid": 5 x 4 x 3 nodes, x = 0.5 i + 0.125 j + 0.03125 i j, y = 0.25 j + 0.0625 k,
                      z = 1 + 0.125 k   (4 x 3 x 2 = 24 cells)
  rectilinear "rect": 5 x 4 x 3 nodes, x = X[i], y = Y[j], z = Z[k] with the uneven
                      X = 0 0.5 0.75 1.5 2, Y = -1 -0.5 0 1, Z = 2 2.25 3
  image "image":      5 x 4 x 3 nodes, Origin (1, -2, 0.5), Spacing (0.5, 0.25, 0.125)
Arrays on every grid (the formulas the tests check against):
  point "U"        Float32 x3   (y, -x, 0.5 z)
  point "p"        Float64      x y + z
  cell  "cell_id"  Int32        i + 4 j + 12 k of the cell
  cell  "cell_c"   Float64      0.5 * cell_id
Variants:
  grid_blanked.vts      cells 5 and 17 blanked (vtkStructuredGrid::BlankCell: HIDDENCELL in the
                        cell vtkGhostType) and point 59 (the corner node (4, 3, 2)) blanked
                        (BlankPoint: HIDDENPOINT), which hides the one cell on it, cell 23
  grid_mirrored.vts     the grid with x negated: a left-handed curvilinear grid
  image_mirrored.vti    the image with Direction diag(-1, 1, 1): a left-handed image
  flat.vts              a 5 x 4 x 1 grid: quadrilaterals only, to be refused
  *.vtu                 the same grids converted by vtkAppendFilter (VTK's own cells), the
                        render references
"""

import os
import sys

from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkCommonExecutionModel import vtkAlgorithm, vtkStreamingDemandDrivenPipeline
from vtkmodules.vtkCommonDataModel import vtkDataObject
from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkFloatArray, vtkIntArray, vtkPoints, vtkVersion
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkRectilinearGrid, vtkStructuredGrid
from vtkmodules.vtkFiltersCore import vtkAppendFilter
from vtkmodules.vtkIOLegacy import (vtkRectilinearGridWriter, vtkStructuredGridWriter, vtkStructuredPointsWriter)
from vtkmodules.vtkIOParallelXML import (vtkXMLPImageDataWriter, vtkXMLPRectilinearGridWriter,
                                         vtkXMLPStructuredGridWriter)
from vtkmodules.vtkIOXML import (vtkXMLImageDataWriter, vtkXMLRectilinearGridWriter, vtkXMLStructuredGridWriter,
                                 vtkXMLUnstructuredGridWriter)

NI, NJ, NK = 5, 4, 3
X = [0.0, 0.5, 0.75, 1.5, 2.0]
Y = [-1.0, -0.5, 0.0, 1.0]
Z = [2.0, 2.25, 3.0]


def curvilinear(i, j, k):
    return 0.5 * i + 0.125 * j + 0.03125 * i * j, 0.25 * j + 0.0625 * k, 1.0 + 0.125 * k


def add_arrays(data, xyz):
    """Point and cell arrays from the node positions `xyz` (node order)."""
    u = vtkFloatArray()
    u.SetName("U")
    u.SetNumberOfComponents(3)
    p = vtkDoubleArray()
    p.SetName("p")
    for x, y, z in xyz:
        u.InsertNextTuple3(y, -x, 0.5 * z)
        p.InsertNextValue(x * y + z)
    data.GetPointData().AddArray(u)
    data.GetPointData().AddArray(p)
    cell_id = vtkIntArray()
    cell_id.SetName("cell_id")
    cell_c = vtkDoubleArray()
    cell_c.SetName("cell_c")
    for c in range((NI - 1) * (NJ - 1) * (NK - 1)):
        cell_id.InsertNextValue(c)
        cell_c.InsertNextValue(0.5 * c)
    data.GetCellData().AddArray(cell_id)
    data.GetCellData().AddArray(cell_c)


def node_list(position, nk=NK):
    return [position(i, j, k) for k in range(nk) for j in range(NJ) for i in range(NI)]


def structured(mirror=False, nk=NK):
    grid = vtkStructuredGrid()
    grid.SetDimensions(NI, NJ, nk)
    points = vtkPoints()
    points.SetDataTypeToFloat()
    xyz = node_list(lambda i, j, k: (lambda x, y, z: (-x if mirror else x, y, z))(*curvilinear(i, j, k)), nk)
    for x, y, z in xyz:
        points.InsertNextPoint(x, y, z)
    grid.SetPoints(points)
    if nk > 1:
        add_arrays(grid, xyz)
    return grid


def rectilinear():
    grid = vtkRectilinearGrid()
    grid.SetDimensions(NI, NJ, NK)
    for axis, values, setter in ((0, X, grid.SetXCoordinates), (1, Y, grid.SetYCoordinates),
                                 (2, Z, grid.SetZCoordinates)):
        array = vtkFloatArray()
        for v in values:
            array.InsertNextValue(v)
        setter(array)
    add_arrays(grid, node_list(lambda i, j, k: (X[i], Y[j], Z[k])))
    return grid


def image(mirror=False):
    data = vtkImageData()
    data.SetDimensions(NI, NJ, NK)
    data.SetOrigin(1.0, -2.0, 0.5)
    data.SetSpacing(0.5, 0.25, 0.125)
    sx = -1.0 if mirror else 1.0
    if mirror:
        data.SetDirectionMatrix(-1, 0, 0, 0, 1, 0, 0, 0, 1)
    add_arrays(data, node_list(lambda i, j, k: (1.0 + sx * 0.5 * i, -2.0 + 0.25 * j, 0.5 + 0.125 * k)))
    return data


def write(writer, data, path, mode=None, zlib=False):
    writer.SetInputData(data)
    writer.SetFileName(path)
    if mode == "ascii":
        writer.SetDataModeToAscii()
    elif mode == "appended":
        writer.SetDataModeToAppended()
        writer.SetEncodeAppendedData(0)
    elif mode == "binary":
        writer.SetDataModeToBinary()
    if mode is not None:
        if zlib:
            writer.SetCompressorTypeToZLib()
        else:
            writer.SetCompressorTypeToNone()
    if writer.Write() != 1:
        sys.exit(f"VTK failed to write {path}")


def as_unstructured(data, path):
    append = vtkAppendFilter()
    append.SetInputData(data)
    append.Update()
    write(vtkXMLUnstructuredGridWriter(), append.GetOutput(), path, "appended")


def legacy(writer_type, data, out, stem):
    for suffix, binary in (("ascii", False), ("binary", True)):
        w = writer_type()
        if binary:
            w.SetFileTypeToBinary()
        else:
            w.SetFileTypeToASCII()
        write(w, data, os.path.join(out, f"{stem}_legacy_{suffix}.vtk"))


class ExtentSource(VTKPythonAlgorithmBase):
    """Serves `data` the way a streaming reader does: the whole extent in RequestInformation, then
    only the extent the pipeline asks for (the writer's piece, cut by VTK's extent translator)."""

    def __init__(self, data):
        VTKPythonAlgorithmBase.__init__(self, nInputPorts=0, nOutputPorts=1, outputType=data.GetClassName())
        self.data = data

    def RequestInformation(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        info.Set(vtkStreamingDemandDrivenPipeline.WHOLE_EXTENT(), self.data.GetExtent(), 6)
        info.Set(vtkAlgorithm.CAN_PRODUCE_SUB_EXTENT(), 1)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        output = info.Get(vtkDataObject.DATA_OBJECT())
        output.ShallowCopy(self.data)
        output.Crop(info.Get(vtkStreamingDemandDrivenPipeline.UPDATE_EXTENT()))
        return 1


def parallel(writer_type, data, path):
    """Two pieces cut by VTK's extent translator, written by the parallel XML writer."""
    source = ExtentSource(data)  # held: the pipeline does not keep a Python algorithm alive
    w = writer_type()
    w.SetInputConnection(source.GetOutputPort())
    w.SetFileName(path)
    w.SetNumberOfPieces(2)
    w.SetStartPiece(0)
    w.SetEndPiece(1)
    w.SetDataModeToAppended()
    w.SetEncodeAppendedData(0)
    w.SetCompressorTypeToZLib()
    if w.Write() != 1:
        sys.exit(f"VTK failed to write {path}")


def main(out):
    os.makedirs(out, exist_ok=True)
    grid = structured()
    write(vtkXMLStructuredGridWriter(), grid, os.path.join(out, "grid.vts"), "appended", zlib=True)
    write(vtkXMLStructuredGridWriter(), grid, os.path.join(out, "grid_ascii.vts"), "ascii")
    write(vtkXMLStructuredGridWriter(), grid, os.path.join(out, "grid_binary.vts"), "binary")
    legacy(vtkStructuredGridWriter, grid, out, "grid")
    as_unstructured(grid, os.path.join(out, "grid.vtu"))
    parallel(vtkXMLPStructuredGridWriter, grid, os.path.join(out, "grid_pieces.pvts"))

    blanked = structured()
    blanked.BlankCell(5)
    blanked.BlankCell(17)
    blanked.BlankPoint(NI * NJ * NK - 1)
    write(vtkXMLStructuredGridWriter(), blanked, os.path.join(out, "grid_blanked.vts"), "ascii")
    legacy(vtkStructuredGridWriter, blanked, out, "grid_blanked")

    mirrored = structured(mirror=True)
    write(vtkXMLStructuredGridWriter(), mirrored, os.path.join(out, "grid_mirrored.vts"), "appended")
    as_unstructured(mirrored, os.path.join(out, "grid_mirrored.vtu"))

    write(vtkXMLStructuredGridWriter(), structured(nk=1), os.path.join(out, "flat.vts"), "ascii")

    rect = rectilinear()
    write(vtkXMLRectilinearGridWriter(), rect, os.path.join(out, "rect.vtr"), "appended", zlib=True)
    write(vtkXMLRectilinearGridWriter(), rect, os.path.join(out, "rect_ascii.vtr"), "ascii")
    legacy(vtkRectilinearGridWriter, rect, out, "rect")
    as_unstructured(rect, os.path.join(out, "rect.vtu"))
    parallel(vtkXMLPRectilinearGridWriter, rect, os.path.join(out, "rect_pieces.pvtr"))

    img = image()
    write(vtkXMLImageDataWriter(), img, os.path.join(out, "image.vti"), "appended", zlib=True)
    write(vtkXMLImageDataWriter(), img, os.path.join(out, "image_ascii.vti"), "ascii")
    legacy(vtkStructuredPointsWriter, img, out, "image")
    as_unstructured(img, os.path.join(out, "image.vtu"))
    parallel(vtkXMLPImageDataWriter, img, os.path.join(out, "image_pieces.pvti"))

    mirrored_image = image(mirror=True)
    write(vtkXMLImageDataWriter(), mirrored_image, os.path.join(out, "image_mirrored.vti"), "ascii")
    as_unstructured(mirrored_image, os.path.join(out, "image_mirrored.vtu"))
    print(f"VTK {vtkVersion.GetVTKVersion()} wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "structured"))
