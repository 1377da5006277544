"""Open what the programs write in ParaView itself (pvbatch) and check it.

    pvbatch paraview_check.py fe DIR [--killed] [--png FILE]
    pvbatch paraview_check.py dem DIR

fe:  DIR/solution.pvd: every array the README names is there at every time
     step, the number of time steps and their values are those of the pvd,
     the first is 0 and they increase; every file the index names exists and
     is read whole (for --killed: a run killed by SIGKILL, whose index must
     name complete pieces only); with --png, one picture of omega at the
     last step.
dem: DIR/particles.pvd and DIR/contacts.pvd: their arrays and time steps,
     particles and contacts present.
Exit status 0 when everything holds, 1 otherwise (one line per failure).
"""
import os
import sys
import xml.etree.ElementTree as ET

from paraview import servermanager
from paraview.simple import (ColorBy, GetActiveViewOrCreate, PVDReader, ResetCamera,
                             SaveScreenshot, Show)

failures = []


def fail(text):
    failures.append(text)
    print("FAIL: " + text)


def pvd_entries(path):
    """(time, file) of each DataSet of a pvd, in file order."""
    root = ET.parse(path).getroot()
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


def complete_xml(path):
    """Whether @p path is a whole VTK XML file (it parses and ends its root)."""
    try:
        ET.parse(path)
        return True
    except (ET.ParseError, OSError):
        return False


def arrays(reader):
    return set(reader.PointData.keys()) | set(reader.CellData.keys())


def check_series(pvd, wanted, kind):
    """Open @p pvd in ParaView; check time steps, files and @p wanted arrays.
    Returns the reader and the number of cells at each time step."""
    entries = pvd_entries(pvd)
    folder = os.path.dirname(pvd)
    for time, name in entries:
        path = os.path.join(folder, name)
        if not os.path.isfile(path):
            fail("%s names %s, which is missing" % (pvd, name))
            continue
        if not complete_xml(path):
            fail("%s names %s, which is not a complete XML file" % (pvd, name))
        if name.endswith(".pvtu"):
            for piece in ET.parse(path).getroot().iter("Piece"):
                piece_path = os.path.join(folder, piece.get("Source"))
                if not complete_xml(piece_path):
                    fail("%s names the piece %s, which is missing or incomplete"
                         % (name, piece.get("Source")))
    reader = PVDReader(FileName=pvd)
    times = list(reader.TimestepValues) if len(entries) > 1 else [entries[0][0]]
    pvd_times = [t for t, _ in entries]
    if len(times) != len(pvd_times) or any(abs(a - b) > 1e-12 * max(1, abs(b))
                                           for a, b in zip(times, sorted(pvd_times))):
        fail("%s: ParaView sees the times %s, the index lists %s" % (pvd, times, pvd_times))
    if pvd_times != sorted(pvd_times) or len(set(pvd_times)) != len(pvd_times):
        fail("%s: the times do not increase: %s" % (pvd, pvd_times))
    cells = []
    for t in times:
        reader.UpdatePipeline(t)
        info = reader.GetDataInformation()
        cells.append(info.GetNumberOfCells())
        missing = sorted(set(wanted) - arrays(reader))
        if missing:
            fail("%s at time %g: no array %s (has %s)" % (pvd, t, ", ".join(missing),
                                                        ", ".join(sorted(arrays(reader)))))
    print("%s: %d time steps from %g to %g, %s cells, arrays %s" % (
        os.path.basename(pvd), len(times), times[0], times[-1],
        "/".join(str(c) for c in sorted(set(cells))), ", ".join(sorted(arrays(reader)))))
    return reader, times, cells


def check_fe(folder, killed, png):
    wanted = ["displacement", "omega", "T11", "T22", "T33", "T12", "T21", "M31", "M32",
              "void_ratio", "accumulated_deviatoric_strain", "continuum_rotation",
              "relative_rotation", "mpi_rank"]
    reader, times, cells = check_series(os.path.join(folder, "solution.pvd"), wanted, "fe")
    if times[0] != 0.0:
        fail("the first time of solution.pvd is %g, not the load factor 0" % times[0])
    if len(set(cells)) != 1 or cells[0] <= 0:
        fail("the number of cells changes or is zero: %s" % cells)
    if not killed:
        # the last entry is the last converged step: its load factor is the
        # lambda column of the last response row
        with open(os.path.join(folder, "response.csv")) as f:
            rows = [line.strip().split(",") for line in f if line.strip()]
        header = rows[0]
        if "lambda" in header:
            last = float(rows[-1][header.index("lambda")])
            if abs(times[-1] - last) > 1e-9:
                fail("the last time %g is not the last load factor %g" % (times[-1], last))
    if png:
        reader.UpdatePipeline(times[-1])
        view = GetActiveViewOrCreate("RenderView")
        view.ViewSize = [400, 800]
        view.ViewTime = times[-1]
        display = Show(reader, view)
        ColorBy(display, ("POINTS", "omega"))
        display.RescaleTransferFunctionToDataRange(True)
        ResetCamera(view)
        SaveScreenshot(png, view, ImageResolution=[400, 800])
        from vtkmodules.vtkIOImage import vtkPNGReader
        from vtkmodules.util.numpy_support import vtk_to_numpy
        image = vtkPNGReader()
        image.SetFileName(png)
        image.Update()
        pixels = vtk_to_numpy(image.GetOutput().GetPointData().GetScalars())
        colours = len(set(map(tuple, pixels[:, :3].tolist())))
        print("%s: %d x %d pixels, %d colours" % (os.path.basename(png),
                                                 *image.GetOutput().GetDimensions()[:2],
                                                 colours))
        if colours < 20:
            fail("the picture of omega has %d colours only: nothing was drawn" % colours)


def check_dem(folder):
    _, _, particles = check_series(os.path.join(folder, "particles.pvd"),
                                   ["radius", "velocity", "spin", "coordination"], "dem")
    _, _, contacts = check_series(os.path.join(folder, "contacts.pvd"),
                                  ["normal_force", "tangential_force", "force",
                                   "wall_contact"], "dem")
    if min(particles) <= 0:
        fail("a particle snapshot without particles: %s" % particles)
    if max(contacts) <= 0:
        fail("no contact in any contact snapshot: %s" % contacts)


def main(argv):
    if len(argv) < 3 or argv[1] not in ("fe", "dem"):
        print(__doc__)
        return 2
    folder = argv[2]
    if argv[1] == "fe":
        png = argv[argv.index("--png") + 1] if "--png" in argv else ""
        check_fe(folder, "--killed" in argv, png)
    else:
        check_dem(folder)
    return 1 if failures else 0


if __name__ == "__main__":
    status = main(sys.argv)
    sys.stdout.flush()
    # skip the teardown: under Xvfb, destroying the render window's GL context
    # can raise a GLXBadContext X error after all the work is done
    os._exit(status)
