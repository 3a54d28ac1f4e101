// MSH 4.1 (ASCII) writer and reader for gouge meshes. The layout is fixed in
// docs/mesh-format.md; in short:
//   surfaces: tag 1 + body index for whole bodies, 1000 + particle id for
//             particles (each disk its own entity); physical group = body name;
//   curves:   ordered edge sets (drive_edge, load_edge, face_lower, ...), as
//             chains of 2-node lines; plus side curves carrying $Periodic;
//   points:   point sets (sensors_top, sensors_bottom, farfield, ...), one
//             point entity and one point element per member, in set order.
// Node tags are 1-based node indices. Sets named "*.all" are not written; the
// reader rebuilds them from the body's triangles. A $GougeMesh section (which
// gmsh and meshio skip, as MSH readers skip any unknown section) carries what
// MSH has no place for: each body's kind and material, and the provenance.
#include "gouge/mesh/io.hpp"

#include "gouge/mesh/check.hpp"
#include "gouge/mesh/provenance.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

namespace gouge::mesh {

namespace {

// Point sets are written as point elements in set order; every other set is
// an ordered chain of edges. A single node is always a point set.
bool is_point_set(const std::string& name, const std::vector<int32_t>& nodes) {
  if (nodes.size() == 1) return true;
  static const char* pts[] = {"sensors_top", "sensors_bottom", "farfield"};
  for (auto p : pts)
    if (name == p) return true;
  auto dot = name.rfind('.');
  if (dot != std::string::npos) {
    std::string s = name.substr(dot + 1);
    return s == "center";
  }
  return false;
}

bool is_derived_set(const std::string& name) {
  return name.size() > 4 && name.compare(name.size() - 4, 4, ".all") == 0;
}

std::string fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

const char* kind_word(BodyKind k) {
  switch (k) {
  case BodyKind::formation:
    return "formation";
  case BodyKind::gouge:
    return "gouge";
  case BodyKind::solid:
    return "solid";
  case BodyKind::disk:
    return "disk";
  }
  return "solid";
}

// $GougeMesh: the bodies in body order, then (when known) the provenance.
std::string gouge_section(const Mesh& m) {
  std::string out = "$GougeMesh\n";
  out += "bodies " + std::to_string(m.bodies.size()) + "\n";
  for (const auto& b : m.bodies)
    out += std::string(kind_word(b.kind)) + " " + quote(b.name) + " " + quote(b.material) + "\n";
  const Provenance& p = m.provenance;
  if (p.known()) {
    // The reader refuses a file whose hash does not match its key text, or
    // whose key text is not whole lines: never write one.
    if (p.shape_hash != hash_hex(fnv1a64(p.shape_key)))
      throw std::runtime_error("write_msh: the mesh's shape_hash " + p.shape_hash +
                               " is not the hash of its shape_key; this is a bug");
    std::size_t lines = 0;
    for (std::size_t i = 0; i < p.shape_key.size(); ++i)
      if (p.shape_key[i] == '\n') {
        ++lines;
        if (i + 1 < p.shape_key.size() && p.shape_key[i + 1] == '$')
          throw std::runtime_error("write_msh: a shape_key line starts with '$'; this is a bug");
      }
    if (!p.shape_key.empty() && (p.shape_key.back() != '\n' || p.shape_key[0] == '$' ||
                                 p.shape_key.find('\r') != std::string::npos))
      throw std::runtime_error("write_msh: shape_key is not whole lines; this is a bug");
    out += "mesher_version " + std::to_string(p.mesher_version) + "\n";
    out += "shape_hash " + p.shape_hash + "\n";
    out += "shape_key " + std::to_string(lines) + "\n" + p.shape_key;
  }
  return out + "$EndGougeMesh\n";
}

} // namespace

void write_msh(const Mesh& m, const std::string& path) {
  assert(indices_valid(m) && "write_msh indexes x, y, body by tri and set members unchecked");
  const std::size_t nn = m.num_nodes(), nt = m.num_triangles();
  // --- physical groups ---------------------------------------------------
  struct Phys {
    int dim, tag;
    std::string name;
  };
  std::vector<Phys> phys;
  int ptag = 1;
  std::vector<int> body_phys(m.bodies.size());
  for (std::size_t b = 0; b < m.bodies.size(); ++b) {
    body_phys[b] = ptag;
    phys.push_back({2, ptag++, m.bodies[b].name});
  }
  std::vector<std::string> curve_sets, point_sets;
  for (auto& [name, nodes] : m.node_sets) {
    if (is_derived_set(name) || nodes.empty()) continue;
    (is_point_set(name, nodes) ? point_sets : curve_sets).push_back(name);
  }
  std::map<std::string, int> set_phys;
  for (auto& s : curve_sets)
    set_phys[s] = ptag, phys.push_back({1, ptag++, s});
  for (auto& s : point_sets)
    set_phys[s] = ptag, phys.push_back({0, ptag++, s});

  // --- surface entities: one per non-particle body, one per particle ------
  struct Surf {
    int tag, body;
    std::vector<int32_t> tris;
  };
  std::map<int, Surf> surfs;
  for (std::size_t t = 0; t < nt; ++t) {
    int tag = m.particle[t] >= 0 ? 1000 + m.particle[t] : 1 + m.body[t];
    auto& s = surfs[tag];
    s.tag = tag;
    s.body = m.body[t];
    s.tris.push_back(int32_t(t));
  }
  // --- periodic side curves (one pair per body that has periodic nodes) ---
  struct Side {
    int tag_slave, tag_master;
    std::vector<std::pair<int32_t, int32_t>> pairs;
  };
  std::vector<Side> sides;
  if (m.periodic_x && !m.periodic_pairs.empty()) {
    // Group the pairs by the body owning the slave node (first triangle seen).
    std::vector<int32_t> node_body(nn, -1);
    for (std::size_t t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k)
        if (node_body[m.tri[3 * t + k]] < 0) node_body[m.tri[3 * t + k]] = m.body[t];
    std::map<int, std::vector<std::pair<int32_t, int32_t>>> by_body;
    for (auto& pr : m.periodic_pairs)
      by_body[node_body[pr.first]].push_back(pr);
    int ctag = 900;
    for (auto& [b, prs] : by_body) {
      sides.push_back({ctag, ctag + 1, prs});
      ctag += 2;
    }
  }

  // --- node ownership: point entity > curve entity > surface entity --------
  // Each node is listed once in $Nodes, under the first entity that claims it.
  std::vector<int> owner_dim(nn, -1), owner_tag(nn, 0);
  int point_tag = 1;
  struct PointEnt {
    int tag;
    int32_t node;
    int phys;
  };
  std::vector<PointEnt> points;
  for (auto& s : point_sets)
    for (int32_t v : m.node_sets.at(s)) {
      points.push_back({point_tag, v, set_phys[s]});
      if (owner_dim[v] < 0) owner_dim[v] = 0, owner_tag[v] = point_tag;
      ++point_tag;
    }
  struct CurveEnt {
    int tag;
    std::vector<int32_t> nodes;
    int phys; // 0 = none (periodic side)
  };
  std::vector<CurveEnt> curves;
  int curve_tag = 1;
  for (auto& s : curve_sets) {
    curves.push_back({curve_tag, m.node_sets.at(s), set_phys[s]});
    for (int32_t v : m.node_sets.at(s))
      if (owner_dim[v] < 0) owner_dim[v] = 1, owner_tag[v] = curve_tag;
    ++curve_tag;
  }
  for (auto& sd : sides) {
    std::vector<int32_t> sl, ms;
    for (auto& pr : sd.pairs)
      sl.push_back(pr.first), ms.push_back(pr.second);
    curves.push_back({sd.tag_slave, sl, 0});
    curves.push_back({sd.tag_master, ms, 0});
    for (auto& pr : sd.pairs) {
      if (owner_dim[pr.first] < 0) owner_dim[pr.first] = 1, owner_tag[pr.first] = sd.tag_slave;
      if (owner_dim[pr.second] < 0) owner_dim[pr.second] = 1, owner_tag[pr.second] = sd.tag_master;
    }
  }
  for (auto& [tag, s] : surfs)
    for (int32_t t : s.tris)
      for (int k = 0; k < 3; ++k) {
        int32_t v = m.tri[3 * t + k];
        if (owner_dim[v] < 0) owner_dim[v] = 2, owner_tag[v] = tag;
      }
  for (std::size_t v = 0; v < nn; ++v)
    if (owner_dim[v] < 0)
      throw std::runtime_error("write_msh: node " + std::to_string(v) +
                               " belongs to no triangle or set; the mesh is not valid");

  auto bbox = [&](const std::vector<int32_t>& nodes) {
    double b[4] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                   -std::numeric_limits<double>::max(), -std::numeric_limits<double>::max()};
    for (int32_t v : nodes) {
      b[0] = std::min(b[0], m.x[v]), b[1] = std::min(b[1], m.y[v]);
      b[2] = std::max(b[2], m.x[v]), b[3] = std::max(b[3], m.y[v]);
    }
    return std::array<double, 4>{b[0], b[1], b[2], b[3]};
  };

  std::ostringstream os;
  os << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n" << gouge_section(m);
  os << "$PhysicalNames\n" << phys.size() << "\n";
  for (auto& p : phys)
    os << p.dim << " " << p.tag << " \"" << p.name << "\"\n";
  os << "$EndPhysicalNames\n";

  os << "$Entities\n" << points.size() << " " << curves.size() << " " << surfs.size() << " 0\n";
  for (auto& p : points)
    os << p.tag << " " << fmt(m.x[p.node]) << " " << fmt(m.y[p.node]) << " 0 1 " << p.phys << "\n";
  for (auto& c : curves) {
    auto b = bbox(c.nodes);
    os << c.tag << " " << fmt(b[0]) << " " << fmt(b[1]) << " 0 " << fmt(b[2]) << " " << fmt(b[3])
       << " 0 " << (c.phys ? "1 " + std::to_string(c.phys) : std::string("0")) << " 0\n";
  }
  for (auto& [tag, s] : surfs) {
    std::vector<int32_t> nodes;
    for (int32_t t : s.tris)
      for (int k = 0; k < 3; ++k)
        nodes.push_back(m.tri[3 * t + k]);
    auto b = bbox(nodes);
    os << tag << " " << fmt(b[0]) << " " << fmt(b[1]) << " 0 " << fmt(b[2]) << " " << fmt(b[3])
       << " 0 1 " << body_phys[s.body] << " 0\n";
  }
  os << "$EndEntities\n";

  // $Nodes: blocks in entity order (points, curves, surfaces), nodes ascending.
  std::map<std::pair<int, int>, std::vector<int32_t>> blocks;
  for (std::size_t v = 0; v < nn; ++v)
    blocks[{owner_dim[v], owner_tag[v]}].push_back(int32_t(v));
  os << "$Nodes\n" << blocks.size() << " " << nn << " 1 " << nn << "\n";
  for (auto& [key, nodes] : blocks) {
    os << key.first << " " << key.second << " 0 " << nodes.size() << "\n";
    for (int32_t v : nodes)
      os << v + 1 << "\n";
    for (int32_t v : nodes)
      os << fmt(m.x[v]) << " " << fmt(m.y[v]) << " 0\n";
  }
  os << "$EndNodes\n";

  // $Elements: points (type 15), lines (type 1), triangles (type 2).
  std::size_t nlines = 0;
  for (auto& c : curves)
    if (c.phys) nlines += c.nodes.size() - 1;
  std::size_t nblocks = points.size() + surfs.size();
  for (auto& c : curves)
    if (c.phys && c.nodes.size() > 1) ++nblocks;
  std::size_t nel = points.size() + nlines + nt;
  os << "$Elements\n" << nblocks << " " << nel << " 1 " << nel << "\n";
  std::size_t etag = 1;
  for (auto& p : points)
    os << "0 " << p.tag << " 15 1\n" << etag++ << " " << p.node + 1 << "\n";
  for (auto& c : curves) {
    if (!c.phys || c.nodes.size() < 2) continue;
    os << "1 " << c.tag << " 1 " << c.nodes.size() - 1 << "\n";
    for (std::size_t i = 0; i + 1 < c.nodes.size(); ++i)
      os << etag++ << " " << c.nodes[i] + 1 << " " << c.nodes[i + 1] + 1 << "\n";
  }
  for (auto& [tag, s] : surfs) {
    os << "2 " << tag << " 2 " << s.tris.size() << "\n";
    for (int32_t t : s.tris)
      os << etag++ << " " << m.tri[3 * t] + 1 << " " << m.tri[3 * t + 1] + 1 << " "
         << m.tri[3 * t + 2] + 1 << "\n";
  }
  os << "$EndElements\n";

  if (!sides.empty()) {
    os << "$Periodic\n" << sides.size() << "\n";
    for (auto& sd : sides) {
      os << "1 " << sd.tag_slave << " " << sd.tag_master << "\n";
      os << "16 1 0 0 " << fmt(m.period) << " 0 1 0 0 0 0 1 0 0 0 0 1\n";
      os << sd.pairs.size() << "\n";
      for (auto& pr : sd.pairs)
        os << pr.first + 1 << " " << pr.second + 1 << "\n";
    }
    os << "$EndPeriodic\n";
  }

  write_file_atomic(path, os.str());
}

// ---- reader -------------------------------------------------------------------

namespace {

struct Lexer {
  std::istream& in;
  std::string file;
  long line = 0;
  std::istringstream cur;

  std::string next_line() {
    std::string s;
    if (!std::getline(in, s)) fail("unexpected end of file");
    ++line;
    if (!s.empty() && s.back() == '\r') s.pop_back();
    return s;
  }
  std::istringstream& rec() {
    cur.clear();
    cur.str(next_line());
    return cur;
  }
  std::size_t max_count = 0; // the file's size in bytes: no record is shorter than a byte
  [[noreturn]] void fail(const std::string& what) const {
    throw MeshFileError(file + ":" + std::to_string(line) + ": " + what);
  }
  template <class T> T get(std::istringstream& s, const char* what) {
    T v;
    if (!(s >> v)) fail(std::string("expected ") + what);
    return v;
  }
  // A count that sizes a loop or an array: non-negative and no larger than the
  // file could hold, so a corrupted header cannot ask for terabytes.
  std::size_t count(std::istringstream& s, const char* what) {
    const long long v = get<long long>(s, what);
    if (v < 0) fail(std::string(what) + " " + std::to_string(v) + " is negative");
    if (std::size_t(v) > max_count)
      fail(std::string(what) + " " + std::to_string(v) + " is more than a file of " +
           std::to_string(max_count) + " bytes can hold (corrupted or truncated file?)");
    return std::size_t(v);
  }
};

// Reads a string written by quote() starting at line[pos] (spaces skipped);
// advances pos past it. False when it is not one.
bool unquote(const std::string& line, std::size_t& pos, std::string& out) {
  while (pos < line.size() && line[pos] == ' ')
    ++pos;
  if (pos >= line.size() || line[pos] != '"') return false;
  out.clear();
  for (++pos; pos < line.size(); ++pos) {
    char c = line[pos];
    if (c == '"') {
      ++pos;
      return true;
    }
    if (c != '\\') {
      out += c;
      continue;
    }
    if (++pos >= line.size()) return false;
    switch (line[pos]) {
    case '\\':
    case '"':
      out += line[pos];
      break;
    case 'n':
      out += '\n';
      break;
    case 'r':
      out += '\r';
      break;
    case 't':
      out += '\t';
      break;
    case 'x': {
      if (pos + 2 >= line.size()) return false;
      const std::string hex = line.substr(pos + 1, 2);
      if (hex.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos) return false;
      out += char(std::stoi(hex, nullptr, 16));
      pos += 2;
      break;
    }
    default:
      return false;
    }
  }
  return false; // no closing quote
}

bool body_kind(const std::string& w, BodyKind& k) {
  for (BodyKind c : {BodyKind::formation, BodyKind::gouge, BodyKind::solid, BodyKind::disk})
    if (w == kind_word(c)) {
      k = c;
      return true;
    }
  return false;
}

} // namespace

Mesh read_msh(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MeshFileError("cannot open mesh file \"" + path + "\"");
  return read_msh(in, path);
}

Mesh read_msh(std::istream& in, const std::string& path) {
  // The bytes that remain bound every count (Lexer::count); a stream that
  // cannot seek is not bounded this way.
  std::size_t remaining = std::numeric_limits<std::size_t>::max();
  const std::streampos here = in.tellg();
  if (here != std::streampos(-1) && in.seekg(0, std::ios::end)) {
    const std::streamoff end = in.tellg() - here;
    remaining = end > 0 ? std::size_t(end) : 0;
    in.seekg(here);
  }
  in.clear();
  Lexer L{in, path, 0, {}};
  L.max_count = remaining;
  Mesh m;
  std::map<std::pair<int, int>, std::string> phys_name; // (dim, tag) -> name
  std::map<std::pair<int, int>, int> ent_phys;          // (dim, entity) -> physical tag
  std::map<int64_t, int32_t> tag_to_index;
  std::vector<std::array<int64_t, 5>> tri_raw; // node tags + surface entity
  std::vector<std::pair<std::string, std::vector<int64_t>>> set_raw;
  std::map<std::string, std::size_t> set_pos;
  std::vector<std::pair<int64_t, int64_t>> periodic_raw;
  double period = 0;
  bool saw_format = false, saw_nodes = false, saw_elements = false, saw_periodic = false;
  bool saw_gouge = false, saw_bodies = false, saw_key = false;
  std::vector<Body> file_bodies; // from $GougeMesh
  std::size_t unnamed_curves = 0;

  std::string s;
  while (std::getline(in, s)) {
    ++L.line;
    if (!s.empty() && s.back() == '\r') s.pop_back();
    if (s.empty()) continue;
    if (s == "$MeshFormat") {
      auto& r = L.rec();
      std::string ver = L.get<std::string>(r, "version");
      int ft = L.get<int>(r, "file type");
      if (ver != "4.1") L.fail("MSH version " + ver + " is not supported; gouge reads MSH 4.1");
      if (ft != 0) L.fail("binary MSH is not supported; write ASCII (file type 0)");
      if (L.next_line() != "$EndMeshFormat") L.fail("expected $EndMeshFormat");
      saw_format = true;
    } else if (s == "$PhysicalNames") {
      auto& r = L.rec();
      const std::size_t n = L.count(r, "physical name count");
      for (std::size_t i = 0; i < n; ++i) {
        std::string ln = L.next_line();
        std::istringstream rr(ln);
        int dim, tag;
        if (!(rr >> dim >> tag)) L.fail("bad physical name record");
        auto q0 = ln.find('"'), q1 = ln.rfind('"');
        if (q0 == std::string::npos || q1 <= q0) L.fail("physical name must be quoted");
        phys_name[{dim, tag}] = ln.substr(q0 + 1, q1 - q0 - 1);
      }
      if (L.next_line() != "$EndPhysicalNames") L.fail("expected $EndPhysicalNames");
    } else if (s == "$Entities") {
      auto& r = L.rec();
      std::size_t np = L.count(r, "point entity count"), nc = L.count(r, "curve entity count"),
                  ns = L.count(r, "surface entity count"), nv = L.count(r, "volume entity count");
      auto read_ent = [&](int dim) {
        auto& e = L.rec();
        int tag = L.get<int>(e, "entity tag");
        int ncoord = dim == 0 ? 3 : 6;
        for (int k = 0; k < ncoord; ++k)
          L.get<double>(e, "coordinate");
        const std::size_t nphys = L.count(e, "physical count");
        for (std::size_t k = 0; k < nphys; ++k) {
          int p = L.get<int>(e, "physical tag");
          if (k == 0) ent_phys[{dim, tag}] = p;
        }
        // write_msh gives a curve no physical group only for a periodic side.
        if (dim == 1 && nphys == 0) ++unnamed_curves;
      };
      for (std::size_t i = 0; i < np; ++i)
        read_ent(0);
      for (std::size_t i = 0; i < nc; ++i)
        read_ent(1);
      for (std::size_t i = 0; i < ns; ++i)
        read_ent(2);
      if (nv) L.fail("volume entities are not supported in a 2-D gouge mesh");
      if (L.next_line() != "$EndEntities") L.fail("expected $EndEntities");
    } else if (s == "$Nodes") {
      if (saw_nodes) L.fail("a second $Nodes section");
      auto& r = L.rec();
      std::size_t nb = L.count(r, "node block count"), nn = L.count(r, "node count");
      // Node indices are int32 everywhere downstream.
      if (nn > std::size_t(std::numeric_limits<int32_t>::max()))
        L.fail("node count " + std::to_string(nn) + " exceeds the int32 range of node indices");
      m.x.assign(nn, 0);
      m.y.assign(nn, 0);
      std::vector<uint8_t> seen(nn, 0);
      std::size_t filled = 0;
      for (std::size_t b = 0; b < nb; ++b) {
        auto& h = L.rec();
        L.get<int>(h, "entity dim");
        L.get<int>(h, "entity tag");
        if (L.get<int>(h, "parametric flag") != 0) L.fail("parametric nodes are not supported");
        std::size_t k = L.count(h, "node count of a block");
        std::vector<int64_t> tags(k);
        for (auto& t : tags) {
          auto& tr = L.rec();
          t = L.get<int64_t>(tr, "node tag");
        }
        for (auto t : tags) {
          auto& cr = L.rec();
          double x = L.get<double>(cr, "x"), y = L.get<double>(cr, "y");
          if (!std::isfinite(x) || !std::isfinite(y)) L.fail("non-finite node coordinate");
          if (t < 1 || std::size_t(t) > nn)
            L.fail("node tag " + std::to_string(t) + " outside 1.." + std::to_string(nn) +
                   " (gouge meshes use dense tags)");
          if (seen[t - 1]++) L.fail("node tag " + std::to_string(t) + " appears twice");
          m.x[t - 1] = x, m.y[t - 1] = y;
          tag_to_index[t] = int32_t(t - 1);
          ++filled;
        }
      }
      if (filled != nn) L.fail("node count does not match the header");
      if (L.next_line() != "$EndNodes") L.fail("expected $EndNodes");
      saw_nodes = true;
    } else if (s == "$Elements") {
      if (saw_elements) L.fail("a second $Elements section");
      auto& r = L.rec();
      std::size_t nb = L.count(r, "element block count");
      for (std::size_t b = 0; b < nb; ++b) {
        auto& h = L.rec();
        int dim = L.get<int>(h, "entity dim");
        int tag = L.get<int>(h, "entity tag");
        int type = L.get<int>(h, "element type");
        std::size_t k = L.count(h, "element count");
        int nv = type == 15 ? 1 : type == 1 ? 2 : type == 2 ? 3 : -1;
        if (nv < 0)
          L.fail("element type " + std::to_string(type) +
                 " is not supported (gouge uses points 15, lines 1, triangles 2)");
        auto pit = ent_phys.find({dim, tag});
        std::string group;
        if (pit != ent_phys.end()) {
          auto nit = phys_name.find({dim, pit->second});
          if (nit != phys_name.end()) group = nit->second;
        }
        for (std::size_t e = 0; e < k; ++e) {
          auto& er = L.rec();
          L.get<int64_t>(er, "element tag");
          int64_t v[3];
          for (int i = 0; i < nv; ++i) {
            v[i] = L.get<int64_t>(er, "node tag");
            if (!tag_to_index.count(v[i]))
              L.fail("element refers to unknown node " + std::to_string(v[i]));
          }
          if (type == 2 && (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]))
            L.fail("triangle with a repeated node");
          if (type == 2) {
            tri_raw.push_back({v[0], v[1], v[2], tag, pit != ent_phys.end() ? pit->second : -1});
          } else if (!group.empty()) {
            auto [it, fresh] = set_pos.try_emplace(group, set_raw.size());
            if (fresh) set_raw.push_back({group, {}});
            auto& lst = set_raw[it->second].second;
            if (type == 15)
              lst.push_back(v[0]);
            else {
              if (lst.empty())
                lst.push_back(v[0]);
              else if (lst.back() != v[0])
                L.fail("edge set \"" + group + "\" is not a chain");
              lst.push_back(v[1]);
            }
          }
        }
      }
      if (L.next_line() != "$EndElements") L.fail("expected $EndElements");
      saw_elements = true;
    } else if (s == "$Periodic") {
      auto& r = L.rec();
      std::size_t nl = L.count(r, "periodic link count");
      for (std::size_t i = 0; i < nl; ++i) {
        L.rec();
        auto& a = L.rec();
        const std::size_t na = L.count(a, "affine count");
        if (na != 0 && na != 16) L.fail("affine count must be 0 or 16, got " + std::to_string(na));
        std::vector<double> aff(na);
        for (auto& v : aff)
          v = L.get<double>(a, "affine value");
        if (na == 16) period = aff[3];
        auto& c = L.rec();
        std::size_t np = L.count(c, "pair count");
        for (std::size_t j = 0; j < np; ++j) {
          auto& pr = L.rec();
          int64_t a1 = L.get<int64_t>(pr, "node"), a2 = L.get<int64_t>(pr, "master node");
          if (!tag_to_index.count(a1) || !tag_to_index.count(a2))
            L.fail("periodic pair refers to unknown node " +
                   std::to_string(tag_to_index.count(a1) ? a2 : a1));
          periodic_raw.push_back({a1, a2});
        }
      }
      if (L.next_line() != "$EndPeriodic") L.fail("expected $EndPeriodic");
      saw_periodic = true;
    } else if (s == "$GougeMesh") {
      if (saw_gouge) L.fail("a second $GougeMesh section");
      saw_gouge = true;
      for (std::string ln = L.next_line(); ln != "$EndGougeMesh"; ln = L.next_line()) {
        std::istringstream r(ln);
        const std::string word = L.get<std::string>(r, "a $GougeMesh record");
        if (word == "bodies") {
          if (saw_bodies) L.fail("a second bodies record in $GougeMesh");
          saw_bodies = true;
          const std::size_t n = L.count(r, "body count");
          for (std::size_t i = 0; i < n; ++i) {
            const std::string b = L.next_line();
            const std::size_t sp = b.find(' ');
            Body body{};
            if (sp == std::string::npos || !body_kind(b.substr(0, sp), body.kind))
              L.fail("expected a body: KIND \"NAME\" \"MATERIAL\" with KIND one of formation, "
                     "gouge, solid, disk");
            std::size_t pos = sp;
            if (!unquote(b, pos, body.name) || !unquote(b, pos, body.material) ||
                b.find_first_not_of(' ', pos) != std::string::npos)
              L.fail("expected a body: KIND \"NAME\" \"MATERIAL\", both names quoted");
            file_bodies.push_back(body);
          }
        } else if (word == "mesher_version") {
          m.provenance.mesher_version = L.get<int>(r, "mesher version");
          if (m.provenance.mesher_version < 1)
            L.fail("mesher_version must be 1 or more, got " +
                   std::to_string(m.provenance.mesher_version));
        } else if (word == "shape_hash") {
          m.provenance.shape_hash = L.get<std::string>(r, "shape hash");
          if (m.provenance.shape_hash.size() != 16 ||
              m.provenance.shape_hash.find_first_not_of("0123456789abcdef") != std::string::npos)
            L.fail("shape_hash must be 16 lowercase hexadecimal digits, got \"" +
                   m.provenance.shape_hash + "\"");
        } else if (word == "shape_key") {
          if (saw_key) L.fail("a second shape_key record in $GougeMesh");
          saw_key = true;
          const std::size_t n = L.count(r, "shape_key line count");
          for (std::size_t i = 0; i < n; ++i)
            m.provenance.shape_key += L.next_line() + "\n";
        } else {
          L.fail("unknown $GougeMesh record \"" + word +
                 "\" (this gouge knows bodies, mesher_version, shape_hash, shape_key; was the "
                 "file written by a newer one?)");
        }
      }
    } else if (s[0] == '$') {
      // Unknown sections are skipped, as gmsh does.
      std::string end = "$End" + s.substr(1);
      std::string t;
      while (std::getline(in, t)) {
        ++L.line;
        if (!t.empty() && t.back() == '\r') t.pop_back();
        if (t == end) break;
      }
    }
  }
  if (!saw_format) throw MeshFileError(path + ": not an MSH file ($MeshFormat missing)");
  if (!saw_nodes || !saw_elements)
    throw MeshFileError(path + ": $Nodes or $Elements missing; the file is incomplete");
  // The periodic sides are declared in $Entities but linked in $Periodic, the
  // last section: without it a file cut there would read as a non-periodic mesh.
  if (unnamed_curves > 0 && !saw_periodic)
    throw MeshFileError(path + ": periodic side curves are declared but the $Periodic section is "
                               "missing; the file is incomplete");

  // Provenance: all three records or none, and the hash is that of the text.
  const Provenance& pv = m.provenance;
  if (saw_gouge && (pv.mesher_version > 0 || !pv.shape_hash.empty() || saw_key) &&
      !(pv.mesher_version > 0 && !pv.shape_hash.empty() && saw_key))
    throw MeshFileError(path + ": $GougeMesh has part of the provenance; it needs all of "
                               "mesher_version, shape_hash and shape_key, or none");
  if (pv.known() && pv.shape_hash != hash_hex(fnv1a64(pv.shape_key)))
    throw MeshFileError(path + ": $GougeMesh shape_hash " + pv.shape_hash +
                        " is not the FNV-1a hash of its shape_key (" +
                        hash_hex(fnv1a64(pv.shape_key)) + "); the file was edited or damaged");

  // Bodies: one per 2-D physical group, in physical-tag order.
  std::map<int, int32_t> phys_body;
  for (auto& [key, name] : phys_name)
    if (key.first == 2) {
      phys_body[key.second] = int32_t(m.bodies.size());
      BodyKind kind = name == "gouge"                    ? BodyKind::gouge
                      : name.rfind("formation_", 0) == 0 ? BodyKind::formation
                                                         : BodyKind::solid;
      std::string mat = name == "gouge" ? "grain" : kind == BodyKind::formation ? name : "";
      m.bodies.push_back({name, kind, mat});
    }
  // $GougeMesh names every body's kind and material; without it (a file from
  // before it, or from another program) they are inferred from the names
  // above, and the material of a verification body is unknown ("").
  if (saw_bodies) {
    bool same = file_bodies.size() == m.bodies.size();
    for (std::size_t b = 0; same && b < m.bodies.size(); ++b)
      same = file_bodies[b].name == m.bodies[b].name;
    if (!same) {
      auto names = [](const std::vector<Body>& v) {
        std::string out;
        for (const auto& b : v)
          out += (out.empty() ? "\"" : ", \"") + b.name + "\"";
        return out.empty() ? std::string("none") : out;
      };
      throw MeshFileError(path + ": $GougeMesh lists the bodies " + names(file_bodies) +
                          " but the 2-D physical groups are " + names(m.bodies) +
                          "; the file was edited or damaged");
    }
    m.bodies = file_bodies;
  }
  std::set<int32_t> disk_bodies;
  for (auto& t : tri_raw) {
    for (int k = 0; k < 3; ++k)
      m.tri.push_back(tag_to_index.at(t[k]));
    auto it = phys_body.find(int(t[4]));
    if (it == phys_body.end())
      throw MeshFileError(path + ": triangles of surface " + std::to_string(t[3]) +
                          " belong to no physical group");
    m.body.push_back(it->second);
    int32_t p = t[3] >= 1000 ? int32_t(t[3] - 1000) : -1;
    m.particle.push_back(p);
    if (p >= 0 && m.bodies[it->second].kind == BodyKind::solid) disk_bodies.insert(it->second);
  }
  if (!saw_bodies)
    for (int32_t b : disk_bodies)
      m.bodies[b].kind = BodyKind::disk;
  for (auto& [name, tags] : set_raw) {
    auto& v = m.node_sets[name];
    for (auto t : tags)
      v.push_back(tag_to_index.at(t));
  }
  // "<body>.all" for verification bodies.
  for (std::size_t b = 0; b < m.bodies.size(); ++b) {
    if (m.bodies[b].kind != BodyKind::solid && m.bodies[b].kind != BodyKind::disk) continue;
    std::set<int32_t> all;
    for (std::size_t t = 0; t < m.num_triangles(); ++t)
      if (m.body[t] == int32_t(b))
        for (int k = 0; k < 3; ++k)
          all.insert(m.tri[3 * t + k]);
    m.node_sets[m.bodies[b].name + ".all"] = std::vector<int32_t>(all.begin(), all.end());
  }
  if (!periodic_raw.empty()) {
    m.periodic_x = true;
    m.period = period;
    for (auto& [a, b] : periodic_raw)
      m.periodic_pairs.push_back({tag_to_index.at(a), tag_to_index.at(b)});
  }
  // Every index above came through tag_to_index or phys_body, so it is in range.
  assert(indices_valid(m));
  return m;
}

} // namespace gouge::mesh
