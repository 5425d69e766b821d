# Writes the higher-order hexahedron fixtures with VTK's own classes and writers (run with
# ParaView 5.11's pvpython, VTK 9.2: `pvpython make_higher_order_fixtures.py OUT_DIR`). Not run by
# the build: the outputs are checked in. Node positions come from VTK's parametric coordinates of
# each cell type (vtkCell.GetParametricCoords), so the node order in the files is VTK's, not
# vrf's. Every file's point data is a known polynomial of position:
#   velocity = (x y, y^2 - z, x + z^2)        p = x + 2 y + 3 z
# and its cell data cell_id = 10 * (cell number) + 1.
import math
import sys

import vtk

out = sys.argv[1] if len(sys.argv) > 1 else "."


def velocity(x, y, z):
    return (x * y, y * y - z, x + z * z)


def pressure(x, y, z):
    return x + 2 * y + 3 * z


class Grid:
    def __init__(self):
        self.ug = vtk.vtkUnstructuredGrid()
        self.points = vtk.vtkPoints()
        self.points.SetDataTypeToFloat()
        self.velocity = vtk.vtkFloatArray()
        self.velocity.SetName("velocity")
        self.velocity.SetNumberOfComponents(3)
        self.p = vtk.vtkFloatArray()
        self.p.SetName("p")
        self.cell_id = vtk.vtkFloatArray()
        self.cell_id.SetName("cell_id")
        self.degrees = None
        self.index = {}  # shared nodes by position (rounded): adjacent cells reuse them

    def node(self, x):
        key = tuple(round(c, 9) for c in x)
        if key not in self.index:
            self.index[key] = self.points.InsertNextPoint(*x)
            self.velocity.InsertNextTuple3(*velocity(*x))
            self.p.InsertNextValue(pressure(*x))
        return self.index[key]

    def cell(self, cell_type, pcoords, mapping, degrees=None):
        ids = vtk.vtkIdList()
        for r, s, t in pcoords:
            ids.InsertNextId(self.node(mapping(r, s, t)))
        self.ug.InsertNextCell(cell_type, ids)
        self.cell_id.InsertNextValue(10 * (self.ug.GetNumberOfCells() - 1) + 1)
        if degrees is not None or self.degrees is not None:
            if self.degrees is None:
                self.degrees = vtk.vtkIdTypeArray()
                self.degrees.SetName("HigherOrderDegrees")
                self.degrees.SetNumberOfComponents(3)
                for _ in range(self.ug.GetNumberOfCells() - 1):
                    self.degrees.InsertNextTuple3(1, 1, 1)
            self.degrees.InsertNextTuple3(*(degrees or (1, 1, 1)))

    def finish(self):
        self.ug.SetPoints(self.points)
        self.ug.GetPointData().AddArray(self.velocity)
        self.ug.GetPointData().AddArray(self.p)
        self.ug.GetCellData().AddArray(self.cell_id)
        if self.degrees is not None:
            self.ug.GetCellData().SetHigherOrderDegrees(self.degrees)
        return self.ug


def pcoords_of(cell, order=None):
    if order is not None:
        n = (order[0] + 1) * (order[1] + 1) * (order[2] + 1)
        cell.SetOrder(*order)
        cell.GetPointIds().SetNumberOfIds(n)
        cell.GetPoints().SetNumberOfPoints(n)
        for i in range(n):
            cell.GetPointIds().SetId(i, i)
            cell.GetPoints().SetPoint(i, 0, 0, 0)
        cell.Initialize()
    pc = cell.GetParametricCoords()
    return [(pc[3 * i], pc[3 * i + 1], pc[3 * i + 2]) for i in range(cell.GetNumberOfPoints())]


QUADRATIC = pcoords_of(vtk.vtkQuadraticHexahedron())
TRIQUADRATIC = pcoords_of(vtk.vtkTriQuadraticHexahedron())


def lagrange(order):
    return pcoords_of(vtk.vtkLagrangeHexahedron(), order)


def write_vtu(ug, name):
    w = vtk.vtkXMLUnstructuredGridWriter()
    w.SetFileName(f"{out}/{name}")
    w.SetDataModeToAscii()
    w.SetInputData(ug)
    assert w.Write() == 1, name


def write_vtk(ug, name):
    w = vtk.vtkUnstructuredGridWriter()
    w.SetFileName(f"{out}/{name}")
    w.SetFileTypeToASCII()
    w.SetInputData(ug)
    assert w.Write() == 1, name


# quadratic_pair.vtu: two VTK_QUADRATIC_HEXAHEDRON cells of an affine (sheared) map sharing the
# face r = 1 of the first, r = 0 of the second. On an affine cell the 20-node serendipity space
# holds every quadratic polynomial, so the created face and body centres carry the exact velocity.
def sheared(x0):
    return lambda r, s, t: (x0 + r + 0.2 * s, 0.5 * s + 0.1 * t, 0.75 * t + 0.1 * (x0 + r))


g = Grid()
g.cell(vtk.VTK_QUADRATIC_HEXAHEDRON, QUADRATIC, sheared(0.0))
g.cell(vtk.VTK_QUADRATIC_HEXAHEDRON, QUADRATIC, sheared(1.0))
write_vtu(g.finish(), "quadratic_pair.vtu")


# mixed.vtu / mixed.vtk: one cell of each kind side by side on a curved (polynomial) map, and a
# linear hexahedron: VTK_QUADRATIC_HEXAHEDRON, VTK_TRIQUADRATIC_HEXAHEDRON,
# VTK_LAGRANGE_HEXAHEDRON of order 3 (uniform: no HigherOrderDegrees), VTK_HEXAHEDRON.
def curved(x0):
    return lambda r, s, t: (x0 + r + 0.15 * s * t, s + 0.1 * r * r, t + 0.1 * r * s)


HEX = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
g = Grid()
g.cell(vtk.VTK_QUADRATIC_HEXAHEDRON, QUADRATIC, curved(0.0))
g.cell(vtk.VTK_TRIQUADRATIC_HEXAHEDRON, TRIQUADRATIC, curved(2.0))
g.cell(vtk.VTK_LAGRANGE_HEXAHEDRON, lagrange((3, 3, 3)), curved(4.0))
g.cell(vtk.VTK_HEXAHEDRON, HEX, curved(6.0))
mixed = g.finish()
write_vtu(mixed, "mixed.vtu")
write_vtk(mixed, "mixed.vtk")


# lagrange_degrees.vtu: a linear hexahedron, then a VTK_LAGRANGE_HEXAHEDRON of orders 2 x 3 x 1
# given by the HigherOrderDegrees cell array (24 nodes), on the curved map.
g = Grid()
g.cell(vtk.VTK_HEXAHEDRON, HEX, curved(-2.0), degrees=(1, 1, 1))
g.cell(vtk.VTK_LAGRANGE_HEXAHEDRON, lagrange((2, 3, 1)), curved(0.0), degrees=(2, 3, 1))
write_vtu(g.finish(), "lagrange_degrees.vtu")


# annulus_triquadratic.vtu and annulus_linear.vtu: a quarter annulus, r in [0.5, 1], angle in
# [0, pi/2], z in [0, 0.5], as 2 x 2 x 1 VTK_TRIQUADRATIC_HEXAHEDRON cells, and the same nodes as
# the 32 linear hexahedra between them (each triquadratic cell's 8 children, i fastest, then j,
# then k, in cell order): the render test compares the two.
def annulus(a, b, c):
    def m(r, s, t):
        radius = 0.5 + 0.25 * (a + r)
        angle = 0.25 * math.pi * (b + s)
        return (radius * math.cos(angle), radius * math.sin(angle), 0.5 * (c + t))
    return m


quadratic_cells = [(a, b, 0) for b in range(2) for a in range(2)]
g = Grid()
for a, b, c in quadratic_cells:
    g.cell(vtk.VTK_TRIQUADRATIC_HEXAHEDRON, TRIQUADRATIC, annulus(a, b, c))
write_vtu(g.finish(), "annulus_triquadratic.vtu")
lin = Grid()
lin.index = g.index  # the same node ids, in the same order
lin.points, lin.velocity, lin.p = g.points, g.velocity, g.p
for a, b, c in quadratic_cells:
    m = annulus(a, b, c)
    for k in range(2):
        for j in range(2):
            for i in range(2):
                lin.cell(vtk.VTK_HEXAHEDRON, [(0.5 * (i + x), 0.5 * (j + y), 0.5 * (k + z)) for x, y, z in HEX], m)
lin_ug = lin.finish()
# The linear file's cell_id is its parent's, as vrf copies it to the children.
parent_id = vtk.vtkFloatArray()
parent_id.SetName("cell_id")
for cell in range(lin_ug.GetNumberOfCells()):
    parent_id.InsertNextValue(10 * (cell // 8) + 1)
lin_ug.GetCellData().RemoveArray("cell_id")
lin_ug.GetCellData().AddArray(parent_id)
write_vtu(lin_ug, "annulus_linear.vtu")
