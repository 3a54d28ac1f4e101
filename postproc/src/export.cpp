// VTU + PVD export (export.hpp).
#include "gouge/postproc/export.hpp"
#include "gouge/layout/layout.hpp"
#include "gouge/postproc/run.hpp"
#include "gouge/postproc/xdmf.hpp"

#include "gouge/mesh/io.hpp"
#include "gouge/mesh/vtu.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

namespace gouge::postproc {

void write_frame_vtu(const FrameMesh& m, const Frame& f, const std::vector<int32_t>& chain_id,
                     const std::string& path) {
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(vtkIdType(m.nn));
  for (std::size_t i = 0; i < m.nn; ++i)
    pts->SetPoint(vtkIdType(i), f.x[i], f.y[i], 0.0);
  vtkNew<vtkUnstructuredGrid> g;
  g->SetPoints(pts);
  g->Allocate(vtkIdType(m.ne));
  for (std::size_t e = 0; e < m.ne; ++e) {
    vtkIdType ids[3] = {m.tri[3 * e], m.tri[3 * e + 1], m.tri[3 * e + 2]};
    g->InsertNextCell(5 /* VTK_TRIANGLE */, 3, ids);
  }
  vtkNew<vtkDoubleArray> vel, disp;
  vel->SetName("velocity");
  disp->SetName("displacement");
  for (auto* a : {vel.Get(), disp.Get()}) {
    a->SetNumberOfComponents(3);
    a->SetNumberOfTuples(vtkIdType(m.nn));
  }
  for (std::size_t i = 0; i < m.nn; ++i) {
    vel->SetTuple3(vtkIdType(i), f.vx[i], f.vy[i], 0.0);
    disp->SetTuple3(vtkIdType(i), f.x[i] - m.x0[i], f.y[i] - m.y0[i], 0.0);
  }
  g->GetPointData()->AddArray(vel);
  g->GetPointData()->AddArray(disp);
  vtkNew<vtkDoubleArray> st, s1, s2;
  st->SetName("stress");
  st->SetNumberOfComponents(9);
  st->SetNumberOfTuples(vtkIdType(m.ne));
  s1->SetName("sigma_1");
  s2->SetName("sigma_2");
  s1->SetNumberOfTuples(vtkIdType(m.ne));
  s2->SetNumberOfTuples(vtkIdType(m.ne));
  vtkNew<vtkIntArray> part, body, chain;
  part->SetName("particle");
  body->SetName("body");
  chain->SetName("chain_id");
  for (auto* a : {part.Get(), body.Get(), chain.Get()})
    a->SetNumberOfTuples(vtkIdType(m.ne));
  for (std::size_t e = 0; e < m.ne; ++e) {
    const double t9[9] = {f.sxx[e], f.sxy[e], 0, f.sxy[e], f.syy[e], 0, 0, 0, 0};
    st->SetTuple(vtkIdType(e), t9);
    s1->SetValue(vtkIdType(e), f.sigma1[e]);
    s2->SetValue(vtkIdType(e), f.sigma2[e]);
    part->SetValue(vtkIdType(e), m.particle[e]);
    body->SetValue(vtkIdType(e), m.body[e]);
    chain->SetValue(vtkIdType(e), e < chain_id.size() ? chain_id[e] : -1);
  }
  for (vtkDataArray* a : std::initializer_list<vtkDataArray*>{st, s1, s2, part, body, chain})
    g->GetCellData()->AddArray(a);

  mesh::write_vtu_grid(g, path); // atomic, and safe on a full disk
}

void write_contacts_vtu(const layout::Network& n, const std::vector<int32_t>& chain,
                        const std::string& path) {
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(vtkIdType(n.points()));
  for (std::size_t i = 0; i < n.points(); ++i)
    pts->SetPoint(vtkIdType(i), n.point[3 * i], n.point[3 * i + 1], n.point[3 * i + 2]);
  vtkNew<vtkUnstructuredGrid> g;
  g->SetPoints(pts);
  g->Allocate(vtkIdType(n.lines()));
  for (std::size_t l = 0; l < n.lines(); ++l) {
    vtkIdType ids[2] = {n.line[2 * l], n.line[2 * l + 1]};
    g->InsertNextCell(3 /* VTK_LINE */, 2, ids);
  }
  vtkNew<vtkDoubleArray> fn, ft;
  fn->SetName("normal_force");
  ft->SetName("tangential_force");
  vtkNew<vtkIntArray> sl, ct, ch;
  sl->SetName("sliding");
  ct->SetName("contact");
  ch->SetName("chain");
  for (vtkDataArray* a : std::initializer_list<vtkDataArray*>{fn, ft, sl, ct, ch})
    a->SetNumberOfTuples(vtkIdType(n.lines()));
  for (std::size_t l = 0; l < n.lines(); ++l) {
    fn->SetValue(vtkIdType(l), n.fn[l]);
    ft->SetValue(vtkIdType(l), n.ft[l]);
    sl->SetValue(vtkIdType(l), n.sliding[l]);
    ct->SetValue(vtkIdType(l), n.contact[l]);
    ch->SetValue(vtkIdType(l), l < chain.size() ? chain[l] : -1);
  }
  for (vtkDataArray* a : std::initializer_list<vtkDataArray*>{fn, ft, sl, ct, ch})
    g->GetCellData()->AddArray(a);
  mesh::write_vtu_grid(g, path);
}

void write_pvd(const std::string& path,
               const std::vector<std::pair<double, std::string>>& entries) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
       "byte_order=\"LittleEndian\">\n"
       "  <Collection>\n";
  char buf[64];
  for (const auto& [t, f] : entries) {
    std::snprintf(buf, sizeof buf, "%.17g", t);
    o << "    <DataSet timestep=\"" << buf << "\" group=\"\" part=\"0\" file=\"" << f << "\"/>\n";
  }
  o << "  </Collection>\n</VTKFile>\n";
  mesh::write_file_atomic(path, o.str());
}

ExportSummary export_run(const std::string& dir, const ExportParams& p) {
  ExportSummary s;
  FramesFile ff(dir + "/" + layout::kFramesFile);
  s.warnings = ff.warnings();
  if (ff.size() == 0)
    throw InputError("'" + dir +
                     "/frames.h5' holds no complete frame: nothing to export (run longer than "
                     "output.frame_interval?)");
  const RunInfo info = run_info(ff.scene_toml());
  ChainParams cp = p.chains;
  if (!(cp.layer_thickness > 0)) cp.layer_thickness = info.H;
  if (!(cp.period > 0)) cp.period = info.period();
  if (cp.normal_stress == 0) cp.normal_stress = info.normal_stress;
  const std::vector<int8_t> side = block_side(ff.mesh());
  if (::mkdir((dir + "/vtu").c_str(), 0777) != 0 && errno != EEXIST)
    throw std::runtime_error("cannot create directory '" + dir + "/vtu': " + std::strerror(errno));
  std::vector<std::pair<double, std::string>> entries, contacts;
  const std::size_t every = p.every ? p.every : 1;
  for (std::size_t i = 0; i < ff.size(); i += every) {
    Frame f = ff.read(i);
    ChainAnalysis ca = find_chains(chain_input(ff.mesh(), side, f), cp);
    char name[64];
    std::snprintf(name, sizeof name, "vtu/frame_%05ld.vtu", ff.number(i));
    write_frame_vtu(ff.mesh(), f, ca.chain_of, dir + "/" + name);
    entries.emplace_back(f.time, name);
    const layout::Network n = frame_network(ff.mesh(), f, cp.period);
    std::snprintf(name, sizeof name, "vtu/contacts_%06ld.vtu", ff.number(i));
    write_contacts_vtu(n, network_chains(ff.mesh(), n, f, ca), dir + "/" + name);
    contacts.emplace_back(f.time, name);
    ++s.frames;
  }
  write_pvd(dir + "/fields.pvd", entries);
  write_pvd(dir + "/contacts.pvd", contacts);
  return s;
}

VtuInfo read_vtu_info(const std::string& path) {
  VtuInfo v;
  vtkNew<vtkXMLUnstructuredGridReader> r;
  if (!r->CanReadFile(path.c_str())) throw InputError("VTK cannot read '" + path + "'");
  r->SetFileName(path.c_str());
  r->Update();
  vtkUnstructuredGrid* g = r->GetOutput();
  v.points = long(g->GetNumberOfPoints());
  v.cells = long(g->GetNumberOfCells());
  for (int i = 0; i < g->GetPointData()->GetNumberOfArrays(); ++i)
    v.point_arrays.push_back(g->GetPointData()->GetArrayName(i));
  for (int i = 0; i < g->GetCellData()->GetNumberOfArrays(); ++i)
    v.cell_arrays.push_back(g->GetCellData()->GetArrayName(i));
  return v;
}

} // namespace gouge::postproc
