"""Reads the .pvd series tests/mpi/vtk.cpp wrote with VTK's own parallel reader
(vtkXMLPUnstructuredGridReader for each .pvtu frame the series names; the .pvd, a ParaView format,
is read as XML) and checks that every frame holds every grain once: the total point count, the
ids 0..n-1 each once, and the velocity field with 3 components.
    check_pvtu.py <folder> <grains> <pieces>
"""
import os
import sys
import xml.etree.ElementTree as ET

from vtkmodules.vtkIOXML import vtkXMLPUnstructuredGridReader

folder, n, pieces = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
failures = []


def check(what, ok):
    if not ok:
        failures.append(what)
        print("FAIL", what)


frames = [d.get("file") for d in ET.parse(os.path.join(folder, "grains.pvd")).getroot().iter("DataSet")]
check("two frames in the series", len(frames) == 2)
for f in frames:
    r = vtkXMLPUnstructuredGridReader()
    r.SetFileName(os.path.join(folder, f))
    r.Update()
    check(f + ": read without error", r.GetErrorCode() == 0)
    check(f + ": %d pieces" % pieces, r.GetNumberOfPieces() == pieces)
    g = r.GetOutput()
    check(f + ": %d points (got %d)" % (n, g.GetNumberOfPoints()), g.GetNumberOfPoints() == n)
    ids = g.GetPointData().GetArray("id")
    vel = g.GetPointData().GetArray("velocity_m_s")
    check(f + ": an id field", ids is not None)
    check(f + ": a velocity field of 3 components", vel is not None and vel.GetNumberOfComponents() == 3)
    if ids is not None:
        got = sorted(int(ids.GetTuple1(i)) for i in range(ids.GetNumberOfTuples()))
        check(f + ": every id once", got == list(range(n)))
    print(f, g.GetNumberOfPoints(), "points in", r.GetNumberOfPieces(), "pieces")
sys.exit(1 if failures else 0)
