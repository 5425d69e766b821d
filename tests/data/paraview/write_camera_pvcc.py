# Writes camera_saved_by_paraview.pvcc with ParaView's own camera-configuration writer (the one
# behind the GUI's "Save camera" button), for a camera whose values are set here:
#   pvpython --force-offscreen-rendering tests/data/paraview/write_camera_pvcc.py OUT.pvcc
# tests/interchange/camera_exchange_test.cpp reads the file and expects these values.
import sys

from paraview.simple import CreateRenderView
import paraview.modules.vtkRemotingMisc as remoting_misc

view = CreateRenderView()
view.CameraPosition = [3.0, -4.0, 12.0]
view.CameraFocalPoint = [0.5, 0.25, -1.0]
view.CameraViewUp = [0.0, 1.0, 0.0]
view.CameraViewAngle = 35.0
view.CameraParallelScale = 2.75
view.CameraParallelProjection = 1
writer = remoting_misc.vtkSMCameraConfigurationWriter()
writer.SetRenderViewProxy(view.SMProxy)
if not writer.WriteConfiguration(sys.argv[1]):
    sys.exit("ParaView could not write " + sys.argv[1])
