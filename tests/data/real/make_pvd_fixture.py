#!/usr/bin/env pvpython
"""Writes tests/data/real/pvd/ with ParaView's own PVD writer (Debian 12 package `paraview` 5.11,
run as `/usr/bin/pvpython --force-offscreen-rendering make_pvd_fixture.py OUTDIR`), so that the
.pvd reader is tested on what ParaView writes. Not run by the build or CI: the outputs are
checked in.

A temporal ProgrammableSource yields, at the times 0, 0.5 and 1.25, a 2 x 2 x 1 box of
hexahedra, node (i, j, k) at (0.5 i, 0.5 j, 0.5 k), with the point array
  "velocity"  Float32 x3  (1 + t) * (-y, x, 0.25)
(dyadic values, exact in ascii), and the XMLPVDWriter writes every time step (ascii, so the
files stay small and readable): box_series.pvd and box_series/box_series_<N>.vtu.
"""

import os
import sys

from paraview.simple import ProgrammableSource, XMLPVDWriter

TIMES = [0.0, 0.5, 1.25]

out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "pvd")
os.makedirs(out, exist_ok=True)

source = ProgrammableSource()
source.OutputDataSetType = "vtkUnstructuredGrid"
source.ScriptRequestInformation = f"""
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp
info = self.GetOutputInformation(0)
info.Remove(sddp.TIME_STEPS())
for t in {TIMES!r}:
    info.Append(sddp.TIME_STEPS(), t)
info.Remove(sddp.TIME_RANGE())
info.Append(sddp.TIME_RANGE(), {TIMES[0]!r})
info.Append(sddp.TIME_RANGE(), {TIMES[-1]!r})
"""
source.Script = """
from vtkmodules.vtkCommonCore import vtkFloatArray, vtkPoints
from vtkmodules.vtkCommonDataModel import VTK_HEXAHEDRON
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp
info = self.GetOutputInformation(0)
t = info.Get(sddp.UPDATE_TIME_STEP()) if info.Has(sddp.UPDATE_TIME_STEP()) else 0.0
grid = self.GetOutput()
points = vtkPoints()
points.SetDataTypeToFloat()
velocity = vtkFloatArray()
velocity.SetName("velocity")
velocity.SetNumberOfComponents(3)
node = lambda i, j, k: i + 3 * j + 9 * k
for k in range(2):
    for j in range(3):
        for i in range(3):
            x, y, z = 0.5 * i, 0.5 * j, 0.5 * k
            points.InsertNextPoint(x, y, z)
            velocity.InsertNextTuple3((1 + t) * -y, (1 + t) * x, (1 + t) * 0.25)
grid.SetPoints(points)
grid.GetPointData().AddArray(velocity)
grid.Allocate(4)
for j in range(2):
    for i in range(2):
        n = lambda a, b, c: node(i + a, j + b, c)
        grid.InsertNextCell(VTK_HEXAHEDRON, 8, [n(0, 0, 0), n(1, 0, 0), n(1, 1, 0), n(0, 1, 0),
                                                n(0, 0, 1), n(1, 0, 1), n(1, 1, 1), n(0, 1, 1)])
"""
writer = XMLPVDWriter(FileName=os.path.join(out, "box_series.pvd"), Input=source)
writer.DataMode = "Ascii"
writer.WriteTimeSteps = 1
writer.UpdatePipeline()
