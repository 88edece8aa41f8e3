#include "lbm/io/vti_writer.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLPolyDataWriter.h>

#include <fmt/format.h>

#include <cstdio>
#include <string>

#include "lbm/core/error.hpp"
#include "lbm/io/atomic_file.hpp"

namespace lbm::io {

namespace {
/// Runs an XML writer into memory, then writes its bytes atomically (io/atomic_file.hpp).
template <class Writer>
void write_atomic(Writer& writer, const std::string& path, const char* what) {
  writer->WriteToOutputStringOn();
  if (writer->Write() != 1) throw Error(std::string(what) + ": cannot encode " + path);
  write_file_atomic(path, writer->GetOutputString());
}
}  // namespace

namespace {
void write_image(const std::string& path, const ImageGeometry& g, const PieceExtent& e,
                 const std::vector<CellArray>& arrays) {
  vtkNew<vtkImageData> image;
  // Cell data: the image has one more point than cells along each axis.
  image->SetExtent(e.lo[0], e.lo[0] + e.n[0], e.lo[1], e.lo[1] + e.n[1], e.lo[2], e.lo[2] + e.n[2]);
  image->SetSpacing(g.spacing, g.spacing, g.spacing);
  image->SetOrigin(g.origin[0], g.origin[1], g.origin[2]);
  const vtkIdType cells = vtkIdType(e.n[0]) * e.n[1] * e.n[2];
  for (const CellArray& a : arrays) {
    if (vtkIdType(a.values.size()) != cells * a.components)
      throw Error("vti: array " + a.name + " has " + std::to_string(a.values.size()) + " values, expected " +
                  std::to_string(cells * a.components));
    vtkNew<vtkFloatArray> arr;
    arr->SetName(a.name.c_str());
    arr->SetNumberOfComponents(a.components);
    // VTK reads the caller's values in place (save = 1: VTK does not free them; the writer only
    // reads): no second copy of a snapshot in memory.
    arr->SetArray(const_cast<float*>(a.values.data()), cells * a.components, 1);
    image->GetCellData()->AddArray(arr);
  }
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  writer->SetDataModeToAppended();
  writer->SetCompressorTypeToZLib();
  writer->EncodeAppendedDataOff();
  write_atomic(writer, path, "vti");
}
}  // namespace

void write_vti(const std::string& path, const ImageGeometry& g, const std::vector<CellArray>& arrays) {
  write_image(path, g, PieceExtent{{0, 0, 0}, {g.nx, g.ny, g.nz}}, arrays);
}

void write_vti_piece(const std::string& path, const ImageGeometry& g, const PieceExtent& piece,
                     const std::vector<CellArray>& arrays) {
  write_image(path, g, piece, arrays);
}

void write_pvti(const std::string& path, const ImageGeometry& g,
                const std::vector<std::pair<PieceExtent, std::string>>& pieces, const std::vector<CellArray>& arrays) {
  auto extent = [](const PieceExtent& e) {
    return fmt::format("{} {} {} {} {} {}", e.lo[0], e.lo[0] + e.n[0], e.lo[1], e.lo[1] + e.n[1], e.lo[2],
                       e.lo[2] + e.n[2]);
  };
  std::string x = fmt::format(
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PImageData\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n  <PImageData WholeExtent=\"{}\" GhostLevel=\"0\" Origin=\"{:.17g} {:.17g} {:.17g}\" "
      "Spacing=\"{:.17g} {:.17g} {:.17g}\">\n    <PCellData>\n",
      extent(PieceExtent{{0, 0, 0}, {g.nx, g.ny, g.nz}}), g.origin[0], g.origin[1], g.origin[2], g.spacing, g.spacing,
      g.spacing);
  for (const CellArray& a : arrays)
    x += fmt::format("      <PDataArray type=\"Float32\" Name=\"{}\" NumberOfComponents=\"{}\"/>\n", a.name,
                     a.components);
  x += "    </PCellData>\n";
  for (const auto& [e, file] : pieces) x += fmt::format("    <Piece Extent=\"{}\" Source=\"{}\"/>\n", extent(e), file);
  x += "  </PImageData>\n</VTKFile>\n";
  write_file_atomic(path, x);
}

void write_vtp(const std::string& path, const SurfaceMesh& mesh) {
  vtkNew<vtkPoints> points;
  for (const auto& p : mesh.points) points->InsertNextPoint(p[0], p[1], p[2]);
  vtkNew<vtkCellArray> polys;
  for (const auto& q : mesh.quads) {
    const vtkIdType ids[4] = {q[0], q[1], q[2], q[3]};
    polys->InsertNextCell(4, ids);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(polys);
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetInputData(poly);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  write_atomic(writer, path, "vtp");
}

void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& entries) {
  std::string text = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  char line[512];
  for (const auto& [t, file] : entries) {
    std::snprintf(line, sizeof line, "    <DataSet timestep=\"%.9g\" part=\"0\" file=\"%s\"/>\n", t, file.c_str());
    text += line;
  }
  text += "  </Collection>\n</VTKFile>\n";
  write_file_atomic(path, text);
}

}  // namespace lbm::io
