// The data readers of common/ (CSV tables, VTU files) on files written by
// deal.II's DataOut and by ParaView (tests/unit/data, written by
// write_paraview_files.py with ParaView 5.11 in every data mode a user may
// choose), and the checked file writing and manifests.
#include "common/csv_table.h"
#include "common/file_manifest.h"
#include "common/input_error.h"
#include "common/output_file.h"
#include "common/vtu_reader.h"

#include <deal.II/base/data_out_base.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

using namespace cosserat;

namespace
{
const std::string data_dir = COSSERAT_TEST_DATA_DIR;

double linear(double x, double y)
{
  return 0.6 + 0.002 * x - 0.001 * y;
}

std::string temp(const std::string& name)
{
  const std::string dir = ::testing::TempDir() + "/cosserat_readers";
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

std::string write(const std::string& name, const std::string& text)
{
  const std::string path = temp(name);
  std::ofstream(path) << text;
  return path;
}

std::string error_of(const std::function<void()>& f)
{
  try
  {
    f();
  }
  catch (const std::exception& e)
  {
    return e.what();
  }
  return "";
}

/// A deal.II field void_ratio = linear(x, y) on 5 x 8 cells of 25 x 40 mm,
/// as point data (by vertex) or cell data, written with @p flags.
std::string dealii_file(const std::string& name, bool cell_data,
                        dealii::DataOutBase::VtkFlags::ZlibCompressionLevel level)
{
  dealii::Triangulation<2> tria;
  dealii::GridGenerator::subdivided_hyper_rectangle(tria, {5, 8}, dealii::Point<2>(0, 0),
                                                    dealii::Point<2>(25, 40));
  dealii::Vector<double> e(tria.n_active_cells());
  for (const auto& cell : tria.active_cell_iterators())
    e[cell->active_cell_index()] = linear(cell->center()[0], cell->center()[1]);
  dealii::DataOut<2> out;
  out.attach_triangulation(tria);
  if (cell_data)
    out.add_data_vector(e, "void_ratio", dealii::DataOut<2>::type_cell_data);
  out.build_patches();
  dealii::DataOutBase::VtkFlags flags;
  flags.compression_level = level;
  out.set_flags(flags);
  const std::string path = temp(name);
  std::ofstream file(path);
  out.write_vtu(file);
  return path;
}
} // namespace

TEST(CsvTable, ReadsTheColumnsByTheirNamesAndNamesTheLineOfABadField)
{
  const auto path = write("table.csv", "# a comment\nvoid_ratio, x ,y,other\n\n"
                                       "0.6,1,2,a\n# between\n0.7,3,4,b\n");
  const CsvTable t = read_csv_table(path, {{"x"}, {"y"}, {"e", "void_ratio"}});
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1], (std::vector<double>{3, 4, 0.7}));
  EXPECT_EQ(t.lines, (std::vector<unsigned int>{4, 6}));
  EXPECT_EQ(t.origin(1), "file '" + path + "', line 6");
  const auto bad = write("bad.csv", "x,y,e\n0,0,0.6\n1,0,abc\n");
  EXPECT_NE(error_of(
                [&] {
                  read_csv_table(bad, {{"x"}, {"y"}, {"e"}});
                })
                .find("line 3"),
            std::string::npos);
  const auto no_column = write("no_column.csv", "x,y,z\n0,0,0\n");
  EXPECT_NE(error_of(
                [&] {
                  read_csv_table(no_column, {{"x"}, {"y"}, {"e", "void_ratio"}});
                })
                .find("x, y and e (or void_ratio)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { read_csv_table(write("empty.csv", "# nothing\n"), {{"x"}}); })
                .find("empty"),
            std::string::npos);
}

TEST(VtuFile, ReadsTheFilesDealiiWritesCompressedAndUncompressed)
{
  using Z = dealii::DataOutBase::VtkFlags;
  for (const auto level : {Z::best_compression, Z::no_compression})
  {
    const VtuFile vtu(dealii_file("dealii.vtu", true, level));
    // DataOut writes each cell as a patch of its own four vertices
    EXPECT_EQ(vtu.n_cells(), 40u);
    EXPECT_EQ(vtu.n_points(), 160u);
    std::vector<double> e;
    ASSERT_TRUE(vtu.point_array("void_ratio", e));
    for (std::size_t c = 0; c < vtu.n_cells(); ++c)
    {
      const auto ids = vtu.cell_points(c);
      double x = 0, y = 0;
      for (const auto v : ids)
      {
        x += vtu.coordinate(v, 0) / ids.size();
        y += vtu.coordinate(v, 1) / ids.size();
        EXPECT_EQ(e[v], e[ids.front()]); // constant on its cell
      }
      EXPECT_NEAR(e[ids.front()], linear(x, y), 1e-6) << "cell " << c; // Float32
    }
    EXPECT_FALSE(vtu.point_array("nothing", e));
  }
}

TEST(VtuFile, ReadsTheFilesParaviewWritesInEveryDataMode)
{
  for (const std::string name :
       {"points_default", "points_appended_base64_zlib", "points_binary"})
  {
    const VtuFile vtu(data_dir + "/paraview_" + name + ".vtu");
    ASSERT_EQ(vtu.n_points(), 30u) << name;
    ASSERT_EQ(vtu.n_cells(), 20u) << name;
    std::vector<double> e;
    ASSERT_TRUE(vtu.point_array("void_ratio", e)) << name;
    for (std::size_t i = 0; i < vtu.n_points(); ++i)
      EXPECT_NEAR(e[i], linear(vtu.coordinate(i, 0), vtu.coordinate(i, 1)), 1e-12)
          << name << " point " << i;
  }
  for (const std::string name :
       {"cells_appended_raw_zlib", "cells_binary_zlib", "cells_ascii"})
  {
    const VtuFile vtu(data_dir + "/paraview_" + name + ".vtu");
    ASSERT_EQ(vtu.n_cells(), 20u) << name;
    std::vector<double> e;
    ASSERT_TRUE(vtu.cell_array("void_ratio", e)) << name;
    for (std::size_t c = 0; c < vtu.n_cells(); ++c)
    {
      double x = 0, y = 0;
      const auto ids = vtu.cell_points(c);
      for (const auto v : ids)
      {
        x += vtu.coordinate(v, 0) / ids.size();
        y += vtu.coordinate(v, 1) / ids.size();
      }
      // the average of a linear field over the corners is its centre value
      EXPECT_NEAR(e[c], linear(x, y), 1e-9) << name << " cell " << c;
    }
  }
  const std::string lz4 =
      error_of([&] { VtuFile(data_dir + "/paraview_points_lz4.vtu"); });
  EXPECT_NE(lz4.find("vtkLZ4DataCompressor"), std::string::npos) << lz4;
  EXPECT_NE(lz4.find("Compressor Type = ZLib or None"), std::string::npos) << lz4;
}

TEST(VtuFile, DamagedFilesAreRefusedWithTheFileNamed)
{
  const std::string good =
      dealii_file("good.vtu", true, dealii::DataOutBase::VtkFlags::best_compression);
  std::ifstream in(good);
  std::stringstream s;
  s << in.rdbuf();
  const std::string text = s.str();
  const auto cut = write("cut.vtu", text.substr(0, text.size() / 2));
  const std::string m = error_of(
      [&]
      {
        VtuFile v(cut);
        std::vector<double> e;
        v.point_array("void_ratio", e);
      });
  EXPECT_NE(m.find("file '" + cut + "'"), std::string::npos) << "[" << m << "]";
  EXPECT_NE(
      error_of([&]
               { VtuFile(write("not.vtu", "<VTKFile type=\"PolyData\"></VTKFile>")); })
          .find("not a VTU"),
      std::string::npos);
}

TEST(OutputFile, WritesAtomicallyAndNamesTheFileAndTheReasonOfAFailure)
{
  const std::string path = temp("atomic.txt");
  write_file_atomically(path, "first");
  write_file_atomically(path, "second");
  std::ifstream in(path);
  std::string content;
  in >> content;
  EXPECT_EQ(content, "second");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  const std::string missing = temp("no_such_folder") + "/x/out.csv";
  const std::string m = error_of([&] { write_file_atomically(missing, "x"); });
  EXPECT_NE(m.find("cannot write '" + missing + "'"), std::string::npos) << m;
  EXPECT_NE(m.find("No such file or directory"), std::string::npos) << m;
  EXPECT_THROW(write_file_atomically(missing, "x"), OutputError);
}

TEST(FileManifest, FindsAFlippedByteATruncationAndAMissingFile)
{
  const std::string dir = temp("manifest");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  write_file_atomically(dir + "/a.bin", std::string(1000, 'a'));
  write_file_atomically(dir + "/b.bin", "bbbb");
  write_manifest(dir, "test format 1");
  EXPECT_EQ(check_manifest(dir, "test format 1"), "");
  EXPECT_NE(check_manifest(dir, "test format 2").find("this program reads"),
            std::string::npos);
  {
    std::fstream f(dir + "/a.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(500);
    f.put('x');
  }
  EXPECT_NE(check_manifest(dir, "test format 1").find("a.bin' is corrupt"),
            std::string::npos);
  write_file_atomically(dir + "/a.bin", std::string(999, 'a'));
  EXPECT_NE(check_manifest(dir, "test format 1").find("has 999 bytes, but 1000"),
            std::string::npos);
  std::filesystem::remove(dir + "/b.bin");
  write_file_atomically(dir + "/a.bin", std::string(1000, 'a'));
  EXPECT_NE(check_manifest(dir, "test format 1").find("b.bin' is missing"),
            std::string::npos);
}
