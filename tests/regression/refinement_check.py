#!/usr/bin/python3
"""Where an adaptively refined run put its fine cells.

    /usr/bin/python3 tests/regression/refinement_check.py SOLUTION.pvd LEVELS

Reads the last step (scripts/vtu_io.py) and checks that the cells are LEVELS
refinement levels deep at most and at least once, that the cell with the
largest accumulated_deviatoric_strain is one of the finest, and that the
refined cells cover less than half of the specimen. Exit 0 when all hold.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import vtu_io  # noqa: E402


def main(argv):
    mesh = vtu_io.read_result(argv[1], -1)
    levels = int(argv[2])
    # cell fields are written on each cell's own vertices
    level = mesh.field("refinement_level")[mesh.cells].mean(axis=1)
    strain = mesh.field("accumulated_deviatoric_strain")[mesh.cells].mean(axis=1)
    xy = mesh.points[mesh.cells][:, :, :2]
    x, y = xy[:, :, 0], xy[:, :, 1]
    area = 0.5 * np.abs(np.sum(x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y, axis=1))
    base, finest = level.min(), level.max()
    failures = []
    if finest - base != levels:
        failures.append("the mesh is %g levels deep, expected %d" % (finest - base, levels))
    at = int(np.argmax(strain))
    if level[at] != finest:
        failures.append("the largest accumulated strain (%.4g at %s) lies in a cell of level %g, "
                        "the finest is %g" % (strain[at], xy[at].mean(axis=0), level[at], finest))
    refined = area[level > base].sum() / area.sum()
    if not refined < 0.5:
        failures.append("refined cells cover %.0f %% of the specimen" % (100 * refined))
    print("refinement_check: %d cells, levels %g..%g, refined area %.1f %%, largest accumulated "
          "strain %.4g in a level-%g cell" % (len(level), base, finest, 100 * refined, strain[at], level[at]))
    for f in failures:
        print("FAIL: " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
