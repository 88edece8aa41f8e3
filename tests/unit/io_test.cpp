// The .vti writer: files read back with VTK's own reader give the same arrays, and the .pvd
// series carries physical times.
#include <gtest/gtest.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkXMLImageDataReader.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "lbm/core/error.hpp"
#include "lbm/io/checkpoint.hpp"
#include "lbm/io/vti_writer.hpp"

namespace lbm {
namespace {

TEST(Vti, ReadBackGivesTheSameArrays) {
  const auto dir = std::filesystem::temp_directory_path() / "lbm_io_test";
  std::filesystem::create_directories(dir);
  io::ImageGeometry g{3, 4, 2, 0.5e-3, {-1e-3, 2e-3, 0.0}};
  io::CellArray p{"pressure", 1, {}}, u{"velocity", 3, {}};
  for (int n = 0; n < 24; ++n) {
    p.values.push_back(100.0f + n);
    u.values.insert(u.values.end(), {0.1f * n, -0.2f * n, 1e-6f * n});
  }
  const std::string path = (dir / "a.vti").string();
  io::write_vti(path, g, {p, u});
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp")) << "temporary file left behind";

  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkImageData* img = reader->GetOutput();
  ASSERT_EQ(img->GetNumberOfCells(), 24);
  double spacing[3];
  img->GetSpacing(spacing);
  EXPECT_DOUBLE_EQ(spacing[0], 0.5e-3);
  vtkDataArray* rp = img->GetCellData()->GetArray("pressure");
  vtkDataArray* ru = img->GetCellData()->GetArray("velocity");
  ASSERT_NE(rp, nullptr);
  ASSERT_NE(ru, nullptr);
  ASSERT_EQ(ru->GetNumberOfComponents(), 3);
  for (int n = 0; n < 24; ++n) {
    EXPECT_EQ(float(rp->GetTuple1(n)), p.values[std::size_t(n)]);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(float(ru->GetComponent(n, c)), u.values[std::size_t(3 * n + c)]);
  }

  io::write_pvd((dir / "s.pvd").string(), {{0.0, "a.vti"}, {0.25, "a.vti"}});
  std::ifstream in(dir / "s.pvd");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("timestep=\"0.25\""), std::string::npos) << text.str();
  std::filesystem::remove_all(dir);
}

// A checkpoint split into pieces (io/checkpoint.hpp write_manifest): a 3 x 5 x 4 box whose
// per-cell arrays are held by three pieces (y cut at 2, z cut at 1); the manifest reads as the
// whole arrays, a box read takes the wrapped box's cells, and a missing piece or a piece of another
// checkpoint is refused.
struct PiecedCheckpoint : ::testing::Test {
  const std::array<int, 3> dims{3, 5, 4};
  // One directory per test: CTest runs them in parallel.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      (std::string("lbm_io_manifest_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  const std::string manifest = (dir / "step_7.h5").string();
  std::vector<io::Piece> pieces{{"step_7.ranks/a.h5", {{0, 0, 0}, {3, 2, 1}}},
                                {"step_7.ranks/b.h5", {{0, 2, 0}, {3, 3, 1}}},
                                {"step_7.ranks/c.h5", {{0, 0, 1}, {3, 5, 3}}}};
  static double value(int x, int y, int z) { return 100.0 * z + 10.0 * y + x + 0.5; }

  void SetUp() override {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir / "step_7.ranks");
    for (const io::Piece& p : pieces) write_piece(p, "s1");
    io::Checkpoint m;
    m.strings["stamp"] = "s1";
    m.numbers["step"] = 7;
    m.f64["series_times"] = {0.25, 0.5};  // not per cell: kept in the manifest itself
    io::write_manifest(manifest, m, dims, pieces, {{"pdf_0", io::ArrayType::kF64}, {"flags", io::ArrayType::kU8}});
  }
  void write_piece(const io::Piece& p, const std::string& stamp) const {
    io::Checkpoint c;
    c.strings["stamp"] = stamp;
    auto& f = c.f64["pdf_0"];
    auto& u = c.u8["flags"];
    for (int z = p.box.lo[2]; z < p.box.lo[2] + p.box.n[2]; ++z)
      for (int y = p.box.lo[1]; y < p.box.lo[1] + p.box.n[1]; ++y)
        for (int x = 0; x < 3; ++x) f.push_back(value(x, y, z)), u.push_back(std::uint8_t(x + 3 * y + 15 * z));
    io::write_checkpoint((dir / p.file).string(), c);
  }
};

TEST_F(PiecedCheckpoint, ReadsAsTheWholeBox) {
  const io::Checkpoint c = io::read_checkpoint(manifest);
  EXPECT_EQ(c.number("step"), 7);
  EXPECT_EQ(c.doubles("series_times"), (std::vector<double>{0.25, 0.5}));
  const auto& f = c.doubles("pdf_0");
  const auto& u = c.bytes("flags");
  ASSERT_EQ(f.size(), 60u);
  ASSERT_EQ(u.size(), 60u);
  for (int z = 0, n = 0; z < 4; ++z)
    for (int y = 0; y < 5; ++y)
      for (int x = 0; x < 3; ++x, ++n) {
        EXPECT_EQ(f[std::size_t(n)], value(x, y, z)) << x << " " << y << " " << z;
        EXPECT_EQ(u[std::size_t(n)], x + 3 * y + 15 * z) << x << " " << y << " " << z;
      }
}

// A rank's box with its halo across both periodic edges: y from -1 (wrapped to 4) for 4 cells,
// z from 2 for 4 cells (3, then 0 and 1 wrapped); x whole. Read from the manifest and from the
// same arrays in one file, the box's cells are the same.
TEST_F(PiecedCheckpoint, BoxReadTakesTheWrappedBox) {
  const io::BoxRead box{dims, {{0, -1, 2}, {3, 4, 4}}};
  const io::Checkpoint c = io::read_checkpoint(manifest, &box);
  io::Checkpoint whole = io::read_checkpoint(manifest);
  whole.strings.erase("pieces");
  io::write_checkpoint((dir / "single.h5").string(), whole);
  const io::Checkpoint s = io::read_checkpoint((dir / "single.h5").string(), &box);
  EXPECT_EQ(c.doubles("series_times").size(), 2u) << "an array not per cell is read whole";
  ASSERT_EQ(c.doubles("pdf_0").size(), 48u);
  for (int z = 0, n = 0; z < 4; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 3; ++x, ++n)
        EXPECT_EQ(c.doubles("pdf_0")[std::size_t(n)], value(x, (y + 4) % 5, (z + 2) % 4)) << x << " " << y << " " << z;
  EXPECT_EQ(c.doubles("pdf_0"), s.doubles("pdf_0"));
  EXPECT_EQ(c.bytes("flags"), s.bytes("flags"));
  const io::BoxRead cut_x{dims, {{1, 0, 0}, {2, 5, 4}}};
  EXPECT_THROW(io::read_checkpoint(manifest, &cut_x), Error);
}

/// The message of reading the manifest ("read": it was read).
std::string refusal(const std::string& manifest) {
  try {
    io::read_checkpoint(manifest);
  } catch (const Error& e) {
    return e.what();
  }
  return "read";
}

TEST_F(PiecedCheckpoint, AMissingPieceIsRefused) {
  std::filesystem::remove(dir / pieces[1].file);
  const std::string why = refusal(manifest);  // HDF5 alone would read zeros
  EXPECT_NE(why.find("step_7.ranks/b.h5 is missing"), std::string::npos) << why;
}

TEST_F(PiecedCheckpoint, APieceOfAnotherCheckpointIsRefused) {
  write_piece(pieces[2], "s2");
  const std::string why = refusal(manifest);
  EXPECT_NE(why.find("belongs to another checkpoint"), std::string::npos) << why;
}

TEST_F(PiecedCheckpoint, PiecesThatDoNotTileTheBoxAreRefused) {
  io::Checkpoint m;
  m.strings["stamp"] = "s1";
  auto two = pieces;
  two.pop_back();
  EXPECT_THROW(io::write_manifest((dir / "bad.h5").string(), m, dims, two, {{"pdf_0", io::ArrayType::kF64}}), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.h5"));
}

}  // namespace
}  // namespace lbm
