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

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "lbm/core/error.hpp"

namespace lbm::io {

namespace {
std::string temporary_name(const std::string& path) { return path + ".tmp"; }

void commit(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error("cannot rename " + tmp + " to " + path + ": " + ec.message());
}
}  // namespace

void write_vti(const std::string& path, const ImageGeometry& g, const std::vector<CellArray>& arrays) {
  vtkNew<vtkImageData> image;
  // Cell data: the image has one more point than cells along each axis.
  image->SetDimensions(g.nx + 1, g.ny + 1, g.nz + 1);
  image->SetSpacing(g.spacing, g.spacing, g.spacing);
  image->SetOrigin(g.origin[0], g.origin[1], g.origin[2]);
  const vtkIdType cells = vtkIdType(g.nx) * g.ny * g.nz;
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
  const std::string tmp = temporary_name(path);
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetFileName(tmp.c_str());
  writer->SetInputData(image);
  writer->SetDataModeToAppended();
  writer->SetCompressorTypeToZLib();
  writer->EncodeAppendedDataOff();
  if (writer->Write() != 1) throw Error("vti: cannot write " + tmp);
  commit(tmp, path);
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
  const std::string tmp = temporary_name(path);
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName(tmp.c_str());
  writer->SetInputData(poly);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  if (writer->Write() != 1) throw Error("vtp: cannot write " + tmp);
  commit(tmp, path);
}

void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& entries) {
  const std::string tmp = temporary_name(path);
  {
    std::ofstream out(tmp);
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
    char line[512];
    for (const auto& [t, file] : entries) {
      std::snprintf(line, sizeof line, "    <DataSet timestep=\"%.9g\" part=\"0\" file=\"%s\"/>\n", t, file.c_str());
      out << line;
    }
    out << "  </Collection>\n</VTKFile>\n";
    if (!out) throw Error("pvd: cannot write " + tmp);
  }
  commit(tmp, path);
}

}  // namespace lbm::io
