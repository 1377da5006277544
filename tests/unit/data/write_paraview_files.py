"""Write the ParaView test files of tests/unit/test_data_readers.cc:
    cd tests/unit/data && pvpython write_paraview_files.py
A 25 x 40 mm plane of 5 x 4 cells with the point array
void_ratio = 0.6 + 0.002 x - 0.001 y (and its cell average), saved by
ParaView's SaveData in the data modes and compressors a user may choose:
the default (appended raw, no compression), appended raw zlib, appended
base64 zlib, inline binary with and without zlib, ascii, and LZ4 (which the
reader refuses with a message)."""
from paraview.simple import (Calculator, MergeBlocks, Plane, PointDatatoCellData,
                             SaveData)

plane = Plane(Origin=[0, 0, 0], Point1=[25, 0, 0], Point2=[0, 40, 0],
              XResolution=5, YResolution=4)
grid = MergeBlocks(Input=plane)  # an unstructured grid
points = Calculator(Input=grid, ResultArrayName="void_ratio",
                    Function="0.6+0.002*coordsX-0.001*coordsY")
cells = PointDatatoCellData(Input=points)
files = [
    ("points_default", points, dict()),
    ("cells_appended_raw_zlib", cells,
     dict(DataMode="Appended", EncodeAppendedData=0, CompressorType="ZLib")),
    ("points_appended_base64_zlib", points,
     dict(DataMode="Appended", EncodeAppendedData=1, CompressorType="ZLib")),
    ("cells_binary_zlib", cells, dict(DataMode="Binary", CompressorType="ZLib")),
    ("points_binary", points, dict(DataMode="Binary", CompressorType="None")),
    ("cells_ascii", cells, dict(DataMode="Ascii")),
    ("points_lz4", points, dict(CompressorType="LZ4")),
]
for name, proxy, options in files:
    SaveData("paraview_%s.vtu" % name, proxy=proxy, **options)
