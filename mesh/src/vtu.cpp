// mesh.vtu: the mesh for ParaView, with cell data body, material, particle.
// Drawn by VTK's XML writer into memory (inline base64 binary, uncompressed),
// then written to PATH.tmp and renamed into place.
#include "gouge/mesh/vtu.hpp"

#include "gouge/mesh/io.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <stdexcept>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkErrorCode.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

namespace gouge::mesh {

void write_vtu(const Mesh& m, const std::string& path) {
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(vtkIdType(m.num_nodes()));
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    pts->SetPoint(vtkIdType(i), m.x[i], m.y[i], 0.0);
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(pts);
  grid->Allocate(vtkIdType(m.num_triangles()));
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    vtkIdType ids[3] = {m.tri[3 * t], m.tri[3 * t + 1], m.tri[3 * t + 2]};
    grid->InsertNextCell(5 /* VTK_TRIANGLE */, 3, ids);
  }
  // body = index of the body (the order of the 2-D physical groups in
  // mesh.msh); material = index of the body's material among the distinct
  // material names, taken in body order (docs/mesh-format.md). Names are not
  // stored as string field data because meshio cannot read those.
  std::map<std::string, int> mat_id;
  for (auto& b : m.bodies)
    if (!mat_id.count(b.material)) {
      int id = int(mat_id.size());
      mat_id[b.material] = id;
    }
  vtkNew<vtkIntArray> body, material, particle;
  body->SetName("body");
  material->SetName("material");
  particle->SetName("particle");
  for (auto* a : {body.Get(), material.Get(), particle.Get()})
    a->SetNumberOfTuples(vtkIdType(m.num_triangles()));
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    body->SetValue(vtkIdType(t), m.body[t]);
    material->SetValue(vtkIdType(t), mat_id[m.bodies[m.body[t]].material]);
    particle->SetValue(vtkIdType(t), m.particle[t]);
  }
  grid->GetCellData()->AddArray(body);
  grid->GetCellData()->AddArray(material);
  grid->GetCellData()->AddArray(particle);

  write_vtu_grid(grid, path);
}

void write_vtu_grid(vtkUnstructuredGrid* g, const std::string& path) {
  vtkNew<vtkXMLUnstructuredGridWriter> w;
  w->WriteToOutputStringOn();
  w->SetInputData(g);
  w->SetDataModeToBinary(); // inline base64: meshio cannot read raw appended data
  w->SetCompressorTypeToNone();
  if (w->Write() != 1 || w->GetErrorCode() != vtkErrorCode::NoError)
    throw std::runtime_error("cannot write \"" + path + "\": VTK writer failed");
  write_file_atomic(path, w->GetOutputString());
}

} // namespace gouge::mesh
