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

}  // namespace
}  // namespace lbm
