// mesh.vtu: the mesh for ParaView, with cell data body, material, particle.
// Written through VTK's XML writer (binary, uncompressed, appended) to
// PATH.tmp and renamed into place.
#include "gouge/mesh/io.hpp"

#include <cstdio>
#include <map>
#include <stdexcept>

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkStringArray.h>
#include <vtkFieldData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

namespace gouge::mesh {

void write_vtu(const Mesh& m, const std::string& path) {
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(vtkIdType(m.num_nodes()));
  for (std::size_t i = 0; i < m.num_nodes(); ++i) pts->SetPoint(vtkIdType(i), m.x[i], m.y[i], 0.0);
  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(pts);
  grid->Allocate(vtkIdType(m.num_triangles()));
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    vtkIdType ids[3] = {m.tri[3 * t], m.tri[3 * t + 1], m.tri[3 * t + 2]};
    grid->InsertNextCell(5 /* VTK_TRIANGLE */, 3, ids);
  }
  // Material ids index the list of distinct material names, in body order;
  // both name lists are stored as field data.
  std::map<std::string, int> mat_id;
  vtkNew<vtkStringArray> body_names, mat_names;
  body_names->SetName("body_names");
  mat_names->SetName("material_names");
  for (auto& b : m.bodies) {
    body_names->InsertNextValue(b.name);
    if (!mat_id.count(b.material)) {
      int id = int(mat_id.size());
      mat_id[b.material] = id;
      mat_names->InsertNextValue(b.material);
    }
  }
  vtkNew<vtkIntArray> body, material, particle;
  body->SetName("body");
  material->SetName("material");
  particle->SetName("particle");
  for (auto* a : {body.Get(), material.Get(), particle.Get()}) a->SetNumberOfTuples(vtkIdType(m.num_triangles()));
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    body->SetValue(vtkIdType(t), m.body[t]);
    material->SetValue(vtkIdType(t), mat_id[m.bodies[m.body[t]].material]);
    particle->SetValue(vtkIdType(t), m.particle[t]);
  }
  grid->GetCellData()->AddArray(body);
  grid->GetCellData()->AddArray(material);
  grid->GetCellData()->AddArray(particle);
  grid->GetFieldData()->AddArray(body_names);
  grid->GetFieldData()->AddArray(mat_names);

  std::string tmp = path + ".tmp";
  vtkNew<vtkXMLUnstructuredGridWriter> w;
  w->SetFileName(tmp.c_str());
  w->SetInputData(grid);
  w->SetDataModeToAppended();
  w->EncodeAppendedDataOff();
  w->SetCompressorTypeToNone();
  if (w->Write() != 1) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write \"" + path + "\" (VTK writer failed)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename \"" + tmp + "\" to \"" + path + "\"");
  }
}

} // namespace gouge::mesh
