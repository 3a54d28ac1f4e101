// XDMF 3 over the run's HDF5 files (xdmf.hpp).
//
// The structure follows what meshio's xdmf.TimeSeriesReader (meshio 5) reads
// and ParaView's XDMF3 reader accepts: one Temporal Collection grid; each
// step a Uniform grid with its Time, one Geometry and one Topology DataItem
// and Attributes of one plain HDF DataItem each (no HyperSlab, no Function).
// meshio takes the mesh from the first step and reads only Time and
// Attributes of the others; ParaView reads each step whole. The geometry is
// the reference mesh (z = 0); the motion is the displacement attribute
// (ParaView: Warp By Vector).
#include "gouge/postproc/xdmf.hpp"
#include "gouge/layout/h5.hpp"
#include "gouge/layout/layout.hpp"
#include "gouge/mesh/io.hpp"
#include "gouge/postproc/common.hpp"
#include "gouge/postproc/run.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

namespace gouge::postproc {
namespace {
namespace L = gouge::layout;
namespace LF = gouge::layout::frames;
namespace fs = std::filesystem;
using gouge::layout::H5Quiet;

// Rows of a dataset (-1 when absent or unreadable); cols gets its second extent (0 for 1-D).
long rows_of(hid_t f, const std::string& path, long* cols = nullptr) {
  if (f < 0) return -1;
  // Every parent must exist for H5Lexists on a nested path.
  for (std::size_t pos = path.find('/', 1); pos != std::string::npos; pos = path.find('/', pos + 1))
    if (H5Lexists(f, path.substr(0, pos).c_str(), H5P_DEFAULT) <= 0) return -1;
  if (H5Lexists(f, path.c_str(), H5P_DEFAULT) <= 0) return -1;
  hid_t d = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
  if (d < 0) return -1;
  hid_t sp = H5Dget_space(d);
  hsize_t dims[2] = {0, 0};
  const int r = H5Sget_simple_extent_ndims(sp);
  if (r >= 1 && r <= 2) H5Sget_simple_extent_dims(sp, dims, nullptr);
  H5Sclose(sp);
  H5Dclose(d);
  if (r < 1 || r > 2) return -1;
  if (cols) *cols = r == 2 ? long(dims[1]) : 0;
  return long(dims[0]);
}

struct Item {
  std::string file, path, type; // type: Float8, Int4, UChar1
  long rows = 0, cols = 0;
};
std::string data_item(const Item& it, const char* indent) {
  std::ostringstream o;
  const char* dt = it.type == "Float8" ? "Float" : it.type == "Int4" ? "Int" : "UChar";
  const char* pr = it.type == "Float8" ? "8" : it.type == "Int4" ? "4" : "1";
  o << indent << "<DataItem DataType=\"" << dt << "\" Precision=\"" << pr << "\" Dimensions=\""
    << it.rows;
  if (it.cols) o << " " << it.cols;
  o << "\" Format=\"HDF\">" << it.file << ":" << it.path << "</DataItem>\n";
  return o.str();
}
std::string attribute(const std::string& name, const char* type, const char* center,
                      const Item& it) {
  return "        <Attribute Name=\"" + name + "\" AttributeType=\"" + type + "\" Center=\"" +
         center + "\">\n" + data_item(it, "          ") + "        </Attribute>\n";
}
std::string time_str(double t) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", t);
  return b;
}
std::string header(int complete, const char* what) {
  // `complete` is frames.h5's at the time of writing: 0 for a run stopped
  // early or still running (then the file lists the frames written so far).
  return "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n"
         "    <Information Name=\"gouge\" Value=\"" +
         std::string(what) + "\"/>\n    <Information Name=\"layout_version\" Value=\"" +
         std::to_string(L::kVersion) + "\"/>\n    <Information Name=\"complete\" Value=\"" +
         std::to_string(complete) + "\"/>\n";
}

// Writes the XDMF datasets of one frame into the side file (copy mode).
std::size_t copy_frame(H5Out& out, long k, const FrameMesh& m, const Frame& f, double period) {
  std::vector<double> d3(3 * m.nn), v3(3 * m.nn);
  for (std::size_t i = 0; i < m.nn; ++i) {
    d3[3 * i] = f.x[i] - m.x0[i];
    d3[3 * i + 1] = f.y[i] - m.y0[i];
    d3[3 * i + 2] = 0;
    v3[3 * i] = f.vx[i];
    v3[3 * i + 1] = f.vy[i];
    v3[3 * i + 2] = 0;
  }
  out.f64(L::in_frame(k, LF::displacement3), LF::displacement3, d3, 3);
  out.f64(L::in_frame(k, LF::velocity3), LF::velocity3, v3, 3);
  const L::Network n = frame_network(m, f, period);
  out.f64(L::in_frame(k, LF::net_point), LF::net_point, n.point, 3);
  out.i32(L::in_frame(k, LF::net_line), LF::net_line, n.line, 2);
  out.i32(L::in_frame(k, LF::net_contact), LF::net_contact, n.contact);
  out.f64(L::in_frame(k, LF::net_normal_force), LF::net_normal_force, n.fn);
  out.f64(L::in_frame(k, LF::net_tangential_force), LF::net_tangential_force, n.ft);
  out.u8(L::in_frame(k, LF::net_sliding), LF::net_sliding, n.sliding);
  return 8 * (d3.size() + v3.size() + n.point.size() + n.fn.size() + n.ft.size()) +
         4 * (n.line.size() + n.contact.size()) + n.sliding.size();
}

// Whether frame k's XDMF datasets are all in f with consistent shapes (a
// frame cut short by a kill while they were written counts as missing).
bool has_all(hid_t f, long k, long nn) {
  long c = 0;
  for (const L::Dataset* d : {&LF::displacement3, &LF::velocity3})
    if (rows_of(f, L::in_frame(k, *d), &c) != nn || c != 3) return false;
  if (rows_of(f, L::in_frame(k, LF::net_point), &c) < 0 || c != 3) return false;
  const long nl = rows_of(f, L::in_frame(k, LF::net_line), &c);
  if (nl < 0 || c != 2) return false;
  for (const L::Dataset* d :
       {&LF::net_contact, &LF::net_normal_force, &LF::net_tangential_force, &LF::net_sliding})
    if (rows_of(f, L::in_frame(k, *d), &c) != nl || c != 0) return false;
  return true;
}
} // namespace

layout::Network frame_network(const FrameMesh& m, const Frame& f, double period) {
  const std::size_t gc = f.grain_fn.size();
  std::vector<double> pt = f.grain_point, ft = f.grain_ft;
  std::vector<int32_t> parts = f.grain_particles;
  if (ft.size() != gc) ft.assign(gc, 0.0);
  if (pt.size() != 2 * gc) {
    // No contact points: block ends cannot be placed, so those contacts draw no line.
    pt.assign(2 * gc, 0.0);
    for (std::size_t c = 0; c < gc; ++c)
      if (parts[2 * c] < 0 || parts[2 * c + 1] < 0) parts[2 * c] = parts[2 * c + 1] = -1;
  }
  std::vector<uint8_t> sl = f.grain_sliding;
  sl.resize(gc, 0);
  return layout::build_network(m.nn, f.x.data(), f.y.data(), m.ne, m.tri.data(), m.particle.data(),
                               period, gc, parts.data(), pt.data(), f.grain_fn.data(), ft.data(),
                               sl.data());
}

std::vector<int32_t> network_chains(const FrameMesh& m, const layout::Network& n, const Frame& f,
                                    const ChainAnalysis& ca) {
  (void)f;
  // Chains present in each particle, smallest id (largest chain) first.
  std::vector<std::set<int32_t>> in(n.particles);
  for (std::size_t e = 0; e < m.ne && e < ca.chain_of.size(); ++e)
    if (m.particle[e] >= 0 && std::size_t(m.particle[e]) < n.particles && ca.chain_of[e] >= 0)
      in[std::size_t(m.particle[e])].insert(ca.chain_of[e]);
  std::vector<int32_t> out(n.lines(), -1);
  for (std::size_t l = 0; l < n.lines(); ++l) {
    const int32_t a = n.line[2 * l], b = n.line[2 * l + 1];
    const auto& A = in[std::size_t(a)];
    if (std::size_t(b) < n.particles) {
      const auto& B = in[std::size_t(b)];
      for (int32_t c : A)
        if (B.count(c)) {
          out[l] = c;
          break;
        }
      continue;
    }
    // A block end or a split half: the other grain of a split line is the
    // line's partner of the same contact; a block end takes a chain of its
    // grain that touches a block.
    const int32_t c = n.contact[l];
    int32_t other = -1;
    // (build_network adds the two halves of a contact one after the other)
    if (l > 0 && n.contact[l - 1] == c) other = n.line[2 * (l - 1)];
    if (l + 1 < n.lines() && n.contact[l + 1] == c) other = n.line[2 * (l + 1)];
    if (other >= 0) {
      const auto& B = in[std::size_t(other)];
      for (int32_t ch : A)
        if (B.count(ch)) {
          out[l] = ch;
          break;
        }
    } else {
      for (int32_t ch : A) {
        const Chain& C = ca.chains[std::size_t(ch)];
        if (C.touches_top || C.touches_bottom) {
          out[l] = ch;
          break;
        }
      }
    }
  }
  return out;
}

XdmfSummary write_xdmf(const std::string& dir, const XdmfParams& p) {
  XdmfSummary s;
  const std::string frames_path = dir + "/" + L::kFramesFile;
  FramesFile ff(frames_path);
  s.warnings = ff.warnings();
  s.complete = ff.complete();
  if (ff.size() == 0)
    throw InputError("'" + frames_path +
                     "' holds no complete frame: no XDMF to write (run longer than "
                     "output.frame_interval?)");
  const FrameMesh& m = ff.mesh();
  const double period = run_info(ff.scene_toml()).period();
  H5Quiet quiet;
  const hid_t F = H5Fopen(frames_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (F < 0) throw InputError("cannot open '" + frames_path + "'");
  const std::string side_path = dir + "/" + L::kXdmfSideFile;
  const std::string chains_path = dir + "/" + L::chains_h5::kFile;
  hid_t X = -1, C = -1;
  std::vector<std::string> file_of(ff.size()); // where frame i's XDMF datasets are
  try {
    std::vector<std::size_t> missing;
    for (std::size_t i = 0; i < ff.size(); ++i)
      if (has_all(F, ff.number(i), long(m.nn)))
        file_of[i] = L::kFramesFile;
      else
        missing.push_back(i);
    if (!missing.empty() && p.copy_missing) {
      // Every frame that frames.h5 lacks goes into a new side file.
      const std::string tmp = side_path + ".tmp";
      {
        H5Out out(tmp);
        out.attr_i32(L::attr::layout_version, L::kVersion);
        for (std::size_t i : missing) {
          s.copied_bytes += copy_frame(out, ff.number(i), m, ff.read(i), period);
          file_of[i] = L::kXdmfSideFile;
          ++s.copied_frames;
        }
        out.close();
      }
      if (std::rename(tmp.c_str(), side_path.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw std::runtime_error("cannot rename '" + tmp + "' to '" + side_path + "'");
      }
      X = H5Fopen(side_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      if (X < 0) throw std::runtime_error("cannot reopen '" + side_path + "'");
    } else if (!missing.empty()) {
      if (fs::exists(side_path)) X = H5Fopen(side_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      for (std::size_t i : missing)
        if (X >= 0 && has_all(X, ff.number(i), long(m.nn)))
          file_of[i] = L::kXdmfSideFile;
        else
          ++s.left_out;
      if (s.left_out)
        s.warnings.push_back(std::to_string(s.left_out) + " of " + std::to_string(ff.size()) +
                             " frames lack the XDMF datasets (a run of an older gouge) and are "
                             "left out of the XDMF files: `gouge export --xdmf " +
                             dir + "` writes them into " + side_path);
    } else if (p.copy_missing && fs::exists(side_path)) {
      std::remove(side_path.c_str()); // frames.h5 has everything: a stale side file would mislead
    }
    if (fs::exists(chains_path)) C = H5Fopen(chains_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);

    const long nn = long(m.nn), ne = long(m.ne);
    const std::string fr_file = L::kFramesFile;
    std::ostringstream fx, cx;
    fx << header(s.complete, "frames: the mesh and its fields per frame");
    fx << "    <Grid Name=\"frames\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    cx << header(s.complete, "contacts: the contact network per frame");
    cx << "    <Grid Name=\"contacts\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    const std::string chains_rel = L::chains_h5::kFile;
    for (std::size_t i = 0; i < ff.size(); ++i) {
      if (file_of[i].empty()) continue;
      const long k = ff.number(i);
      const std::string& src = file_of[i];
      const hid_t S = src == L::kFramesFile ? F : X;
      char name[32];
      std::snprintf(name, sizeof name, "%06ld", k);
      // frames.xmf
      fx << "      <Grid Name=\"frame_" << name << "\" GridType=\"Uniform\">\n";
      fx << "        <Time Value=\"" << time_str(ff.time(i)) << "\"/>\n";
      fx << "        <Geometry GeometryType=\"XY\">\n"
         << data_item({fr_file, LF::reference_position.path, "Float8", nn, 2}, "          ")
         << "        </Geometry>\n";
      fx << "        <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << ne << "\">\n"
         << data_item({fr_file, LF::tri.path, "Int4", ne, 3}, "          ")
         << "        </Topology>\n";
      fx << attribute("displacement", "Vector", "Node",
                      {src, L::in_frame(k, LF::displacement3), "Float8", nn, 3});
      fx << attribute("velocity", "Vector", "Node",
                      {src, L::in_frame(k, LF::velocity3), "Float8", nn, 3});
      fx << attribute("sigma1", "Scalar", "Cell",
                      {fr_file, L::in_frame(k, LF::sigma1), "Float8", ne, 0});
      fx << attribute("sigma2", "Scalar", "Cell",
                      {fr_file, L::in_frame(k, LF::sigma2), "Float8", ne, 0});
      // Three components xx, yy, xy (XDMF's Tensor6 would need zz, which
      // plane strain does not store): a 3-component cell array.
      fx << attribute("stress_xx_yy_xy", "Vector", "Cell",
                      {fr_file, L::in_frame(k, LF::stress), "Float8", ne, 3});
      fx << attribute("body", "Scalar", "Cell", {fr_file, LF::body.path, "Int4", ne, 0});
      fx << attribute("particle", "Scalar", "Cell", {fr_file, LF::particle.path, "Int4", ne, 0});
      const bool chains = C >= 0 && rows_of(C, L::in_frame(k, L::chains_h5::chain)) == ne &&
                          rows_of(C, L::in_frame(k, L::chains_h5::isolated)) == ne;
      if (chains) {
        ++s.chain_frames;
        fx << attribute("chain", "Scalar", "Cell",
                        {chains_rel, L::in_frame(k, L::chains_h5::chain), "Int4", ne, 0});
        fx << attribute("chain_isolated", "Scalar", "Cell",
                        {chains_rel, L::in_frame(k, L::chains_h5::isolated), "UChar1", ne, 0});
      }
      fx << "      </Grid>\n";
      // contacts.xmf
      const long np = rows_of(S, L::in_frame(k, LF::net_point));
      const long nl = rows_of(S, L::in_frame(k, LF::net_line));
      cx << "      <Grid Name=\"contacts_" << name << "\" GridType=\"Uniform\">\n";
      cx << "        <Time Value=\"" << time_str(ff.time(i)) << "\"/>\n";
      cx << "        <Geometry GeometryType=\"XYZ\">\n"
         << data_item({src, L::in_frame(k, LF::net_point), "Float8", np, 3}, "          ")
         << "        </Geometry>\n";
      cx << "        <Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" "
            "NumberOfElements=\""
         << nl << "\">\n"
         << data_item({src, L::in_frame(k, LF::net_line), "Int4", nl, 2}, "          ")
         << "        </Topology>\n";
      cx << attribute("normal_force", "Scalar", "Cell",
                      {src, L::in_frame(k, LF::net_normal_force), "Float8", nl, 0});
      cx << attribute("tangential_force", "Scalar", "Cell",
                      {src, L::in_frame(k, LF::net_tangential_force), "Float8", nl, 0});
      cx << attribute("sliding", "Scalar", "Cell",
                      {src, L::in_frame(k, LF::net_sliding), "UChar1", nl, 0});
      cx << attribute("contact", "Scalar", "Cell",
                      {src, L::in_frame(k, LF::net_contact), "Int4", nl, 0});
      if (C >= 0 && rows_of(C, L::in_frame(k, L::chains_h5::network_chain)) == nl)
        cx << attribute("chain", "Scalar", "Cell",
                        {chains_rel, L::in_frame(k, L::chains_h5::network_chain), "Int4", nl, 0});
      cx << "      </Grid>\n";
      ++s.frames;
    }
    fx << "    </Grid>\n  </Domain>\n</Xdmf>\n";
    cx << "    </Grid>\n  </Domain>\n</Xdmf>\n";
    if (s.frames == 0)
      throw InputError("no frame of '" + frames_path +
                       "' has the XDMF datasets: run `gouge export --xdmf " + dir + "`");
    mesh::write_file_atomic(dir + "/" + L::kFramesXdmf, fx.str());
    mesh::write_file_atomic(dir + "/" + L::kContactsXdmf, cx.str());
  } catch (...) {
    if (X >= 0) H5Fclose(X);
    if (C >= 0) H5Fclose(C);
    H5Fclose(F);
    throw;
  }
  if (X >= 0) H5Fclose(X);
  if (C >= 0) H5Fclose(C);
  H5Fclose(F);
  return s;
}

} // namespace gouge::postproc
