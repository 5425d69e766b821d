#!/usr/bin/env pvpython
"""Writes the Exodus II and CGNS fixtures in tests/data/real/ with other tools' writers, so that
vrf's readers are tested on what those tools write: ParaView 5.11's vtkExodusIIWriter and
vtkCGNSWriter (run under /usr/bin/pvpython), and the CGNS tools of Debian's cgns-convert (CGNS
3.4): plot3d_to_cgns for structured zones, tecplot_to_cgns and convert_location for an
unstructured zone with vertex and cell-centre solutions. Run by make_fixtures.sh, never by the build: the
outputs are checked in.

The mesh is a 6 x 4 x 3 box of hexahedra, sheared in y: node (i, j, k) at
x = 0.25 i, y = 0.25 j + 0.0625 i, z = 0.5 k (dyadic: every writer holds the values exactly).
Time steps t = 0, 0.5, 1 with s = 1 + t. Arrays (the formulas the tests check against):
  point "Velocity"   vector   s (y, -x, 0.5 z)          (Exodus: VelocityX/Y/Z; CGNS: the same)
  point "omega_x", "omega_y", "omega_z"  scalars  (x z, y z, s)   (MOOSE-style component names)
  point "p"          scalar   x y + z + t
  cell  "c"          scalar   cx + 2 cy + 3 cz + t at the cell centre (Exodus element variable,
                              CGNS CellCenter solution)
  cell  "ElementBlockIds"  Exodus only: block 1 for i < 3, block 2 for i >= 3
Files:
  box.exo                 vtkExodusIIWriter, all three time steps, two HEX8 element blocks
  box_t0.vtu              vtkXMLUnstructuredGridWriter, the same mesh at t = 0 (the render reference)
  box.cgns                tecplot_to_cgns on a Tecplot ASCII FEPOINT/BRICK zone (X, Y, Z, VelocityX/Y/Z,
                          p at t = 0), then convert_location -c -S CellData: one unstructured zone,
                          a HEXA_8 section, solution NodeVariables at Vertex and CellData at
                          CellCenter (the mean of each cell's corner values)
  box_cgns4.cgns          vtkCGNSWriter, one unstructured zone, t = 0. ParaView 5.11 bundles CGNS 4,
                          whose files Debian 12's CGNS 3.4 refuses ("written with a more recent
                          version of the CGNS library"): kept to test that refusal
  box_zones.cgns          plot3d_to_cgns -c on a formatted two-block Plot3D grid and Q file
                          (blocks i = 0..3 and 3..6, sharing the face i = 3; density 1, momentum
                          = Velocity at t = 0), so two structured zones with VelocityX/Y/Z
  box_mixed.exo           vtkExodusIIWriter, t = 0: the box plus 2 tetrahedra (VTK_TETRA) and 3 quads
                          (VTK_QUAD) on the faces, so blocks HEX8, TETRA4 and a surface block
  box_quads.exo           the same without the tetrahedra: HEX8 and a surface block
  box_tets.cgns           tecplot_to_cgns on two Tecplot zones: the box (BRICK) and 2 tetrahedra
                          (FETETRAHEDRON): a HEXA_8 zone and a TETRA_4 zone
The Plot3D and Tecplot text files are this script's input to the CGNS tools and are deleted
afterwards. The Exodus file's title holds the time it was written, so a re-run differs there.
"""

import os
import subprocess
import sys
import tempfile

from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkFloatArray, vtkIntArray, vtkPoints
from vtkmodules.vtkCommonDataModel import VTK_HEXAHEDRON, vtkUnstructuredGrid
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline
from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase
from vtkmodules.vtkIOExodus import vtkExodusIIWriter
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridWriter
from paraview.modules.vtkPVVTKExtensionsIOCGNSWriter import vtkCGNSWriter

NX, NY, NZ = 6, 4, 3
TIMES = [0.0, 0.5, 1.0]


def node_xyz(i, j, k):
    return 0.25 * i, 0.25 * j + 0.0625 * i, 0.5 * k


def node_id(i, j, k):
    return i + (NX + 1) * j + (NX + 1) * (NY + 1) * k


def box(t):
    s = 1.0 + t
    grid = vtkUnstructuredGrid()
    points = vtkPoints()
    points.SetDataTypeToDouble()
    u = vtkDoubleArray()
    u.SetName("Velocity")
    u.SetNumberOfComponents(3)
    omega = []
    for c in "xyz":
        a = vtkDoubleArray()
        a.SetName("omega_" + c)
        omega.append(a)
    p = vtkDoubleArray()
    p.SetName("p")
    for k in range(NZ + 1):
        for j in range(NY + 1):
            for i in range(NX + 1):
                x, y, z = node_xyz(i, j, k)
                points.InsertNextPoint(x, y, z)
                u.InsertNextTuple3(s * y, -s * x, s * 0.5 * z)
                omega[0].InsertNextValue(x * z)
                omega[1].InsertNextValue(y * z)
                omega[2].InsertNextValue(s)
                p.InsertNextValue(x * y + z + t)
    grid.SetPoints(points)
    for a in [u] + omega + [p]:
        grid.GetPointData().AddArray(a)
    c = vtkDoubleArray()
    c.SetName("c")
    blocks = vtkIntArray()
    blocks.SetName("ElementBlockIds")
    grid.Allocate(NX * NY * NZ)
    for k in range(NZ):
        for j in range(NY):
            for i in range(NX):
                n = lambda a, b, d: node_id(i + a, j + b, k + d)
                grid.InsertNextCell(VTK_HEXAHEDRON, 8, [n(0, 0, 0), n(1, 0, 0), n(1, 1, 0), n(0, 1, 0),
                                                        n(0, 0, 1), n(1, 0, 1), n(1, 1, 1), n(0, 1, 1)])
                corners = [node_xyz(i + a, j + b, k + d) for a in (0, 1) for b in (0, 1) for d in (0, 1)]
                cx, cy, cz = (sum(q[m] for q in corners) / 8.0 for m in range(3))
                c.InsertNextValue(cx + 2 * cy + 3 * cz + t)
                blocks.InsertNextValue(1 if i < 3 else 2)
    grid.GetCellData().AddArray(c)
    grid.GetCellData().AddArray(blocks)
    return grid


class TimeSeries(VTKPythonAlgorithmBase):
    """The box at TIMES, as a time-aware source (what vtkExodusIIWriter's WriteAllTimeSteps walks)."""

    def __init__(self):
        VTKPythonAlgorithmBase.__init__(self, nInputPorts=0, nOutputPorts=1, outputType="vtkUnstructuredGrid")

    def RequestInformation(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        key = vtkStreamingDemandDrivenPipeline
        info.Remove(key.TIME_STEPS())
        for t in TIMES:
            info.Append(key.TIME_STEPS(), t)
        info.Set(key.TIME_RANGE(), [TIMES[0], TIMES[-1]], 2)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        t = info.Get(vtkStreamingDemandDrivenPipeline.UPDATE_TIME_STEP()) if info.Has(
            vtkStreamingDemandDrivenPipeline.UPDATE_TIME_STEP()) else TIMES[0]
        out = vtkUnstructuredGrid.GetData(outInfo)
        out.ShallowCopy(box(t))
        return 1


def check(ok, what):
    if not ok:
        sys.exit("make_exodus_cgns_fixtures.py: failed to write " + what)


def write_plot3d(xyz_path, q_path):
    """Two blocks i = 0..3 and 3..6 (whole format, formatted, multi-block): the grid, then a Q file
    with density 1, momentum = Velocity at t = 0, energy 2.5 (any positive value)."""
    blocks = [(0, 3), (3, 6)]
    with open(xyz_path, "w") as xyz, open(q_path, "w") as q:
        xyz.write(f"{len(blocks)}\n")
        q.write(f"{len(blocks)}\n")
        for i0, i1 in blocks:
            xyz.write(f"{i1 - i0 + 1} {NY + 1} {NZ + 1}\n")
            q.write(f"{i1 - i0 + 1} {NY + 1} {NZ + 1}\n")
        for i0, i1 in blocks:
            nodes = [(i, j, k) for k in range(NZ + 1) for j in range(NY + 1) for i in range(i0, i1 + 1)]
            for m in range(3):
                xyz.write(" ".join(repr(node_xyz(*n)[m]) for n in nodes) + "\n")
            q.write("0.5 0.0 0.0 0.0\n")  # mach, alpha, reynolds, time
            vel = [(y, -x, 0.5 * z) for x, y, z in (node_xyz(*n) for n in nodes)]
            q.write(" ".join("1.0" for _ in nodes) + "\n")
            for m in range(3):
                q.write(" ".join(repr(v[m]) for v in vel) + "\n")
            q.write(" ".join("2.5" for _ in nodes) + "\n")


def with_extras(grid, tets, quads):
    """The box plus `tets` tetrahedra and `quads` quads built on its corner nodes (new cells get
    block ids 3, 4 and cell value 0)."""
    from vtkmodules.vtkCommonDataModel import VTK_QUAD, VTK_TETRA
    out = vtkUnstructuredGrid()
    out.DeepCopy(grid)
    c = out.GetCellData().GetArray("c")
    blocks = out.GetCellData().GetArray("ElementBlockIds")
    for t in range(tets):
        out.InsertNextCell(VTK_TETRA, 4, [node_id(t, 0, 0), node_id(t + 1, 0, 0), node_id(t, 1, 0), node_id(t, 0, 1)])
        c.InsertNextValue(0.0)
        blocks.InsertNextValue(3)
    for q in range(quads):
        out.InsertNextCell(VTK_QUAD, 4, [node_id(q, 0, 0), node_id(q + 1, 0, 0), node_id(q + 1, 0, 1), node_id(q, 0, 1)])
        c.InsertNextValue(0.0)
        blocks.InsertNextValue(4)
    return out


def write_tecplot(path, tet_zone=False):
    """One FEPOINT zone of BRICK elements (1-based node numbers, VTK_HEXAHEDRON corner order)."""
    with open(path, "w") as f:
        f.write('TITLE = "box"\nVARIABLES = "X" "Y" "Z" "VelocityX" "VelocityY" "VelocityZ" "p"\n')
        f.write(f'ZONE T="box", N={(NX + 1) * (NY + 1) * (NZ + 1)}, E={NX * NY * NZ}, F=FEPOINT, ET=BRICK\n')
        for k in range(NZ + 1):
            for j in range(NY + 1):
                for i in range(NX + 1):
                    x, y, z = node_xyz(i, j, k)
                    f.write(" ".join(repr(v) for v in (x, y, z, y, -x, 0.5 * z, x * y + z)) + "\n")
        for k in range(NZ):
            for j in range(NY):
                for i in range(NX):
                    n = lambda a, b, d: node_id(i + a, j + b, k + d) + 1
                    f.write(" ".join(str(v) for v in (n(0, 0, 0), n(1, 0, 0), n(1, 1, 0), n(0, 1, 0),
                                                       n(0, 0, 1), n(1, 0, 1), n(1, 1, 1), n(0, 1, 1))) + "\n")
        if tet_zone:  # two tetrahedra below the box (z < 0), their own 5 nodes
            f.write('ZONE T="tets", N=5, E=2, F=FEPOINT, ET=TETRAHEDRON\n')
            for x, y, z in ((0, 0, -0.5), (0.25, 0, -0.5), (0, 0.25, -0.5), (0, 0, -1), (0.25, 0.25, -0.5)):
                f.write(" ".join(repr(float(v)) for v in (x, y, z, y, -x, 0.5 * z, x * y + z)) + "\n")
            f.write("1 2 3 4\n2 5 3 4\n")


def main(out):
    os.makedirs(out, exist_ok=True)

    series = TimeSeries()  # held: the pipeline does not keep a Python algorithm alive
    exo = vtkExodusIIWriter()
    exo.SetInputConnection(series.GetOutputPort())
    exo.SetFileName(os.path.join(out, "box.exo"))
    exo.WriteAllTimeStepsOn()
    check(exo.Write() == 1, "box.exo")

    for name, tets in (("box_mixed.exo", 2), ("box_quads.exo", 0)):
        extra = vtkExodusIIWriter()
        extra.SetInputData(with_extras(box(0.0), tets, 3))
        extra.SetFileName(os.path.join(out, name))
        check(extra.Write() == 1, name)

    vtu = vtkXMLUnstructuredGridWriter()
    vtu.SetInputData(box(0.0))
    vtu.SetFileName(os.path.join(out, "box_t0.vtu"))
    vtu.SetDataModeToAscii()
    check(vtu.Write() == 1, "box_t0.vtu")

    single = box(0.0)
    single.GetCellData().RemoveArray("ElementBlockIds")
    cgns = vtkCGNSWriter()
    cgns.SetInputData(single)
    cgns.SetFileName(os.path.join(out, "box_cgns4.cgns"))
    check(cgns.Write() == 1, "box_cgns4.cgns")

    with tempfile.TemporaryDirectory() as work:
        xyz, q = os.path.join(work, "box.xyz"), os.path.join(work, "box.q")
        write_plot3d(xyz, q)
        target = os.path.join(out, "box_zones.cgns")
        if os.path.exists(target):
            os.remove(target)
        subprocess.run(["plot3d_to_cgns", "-f", "-d", "-c", xyz, q, target], check=True,
                       stdout=subprocess.DEVNULL)
        tecplot = os.path.join(work, "box.dat")
        write_tecplot(tecplot)
        target = os.path.join(out, "box.cgns")
        if os.path.exists(target):
            os.remove(target)
        subprocess.run(["tecplot_to_cgns", tecplot, target], check=True, stdout=subprocess.DEVNULL)
        subprocess.run(["convert_location", "-c", "-S", "CellData", target], check=True, stdout=subprocess.DEVNULL)
        write_tecplot(tecplot, tet_zone=True)
        target = os.path.join(out, "box_tets.cgns")
        if os.path.exists(target):
            os.remove(target)
        subprocess.run(["tecplot_to_cgns", tecplot, target], check=True, stdout=subprocess.DEVNULL)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__)))
