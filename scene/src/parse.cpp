// Scene file reading: TOML syntax, unknown keys, types, ranges and the
// cross-parameter rules that no single declaration can express. Every error
// is a SceneError naming file:line and key, and saying what is allowed.
#include "schema_impl.hpp"

#include "gouge/geometry/disk.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace gouge::scene {

using namespace detail;

const Material& Scene::material(const std::string& n) const {
  if (kind == "gouge") {
    if (n == "grain") return grain;
    if (n == "formation_upper") return upper;
    if (n == "formation_lower") return lower;
  }
  auto it = materials.find(n);
  if (it == materials.end()) throw SceneError("scene has no material named \"" + n + "\"");
  return it->second;
}

namespace {

[[noreturn]] void fail(const Where& w, const std::string& what) {
  throw SceneError(w.text() + ": " + what);
}

long line_of(const toml::node& n) {
  return long(n.source().begin.line);
}

std::string leaf(const std::string& k) {
  auto p = k.rfind('.');
  return p == std::string::npos ? k : k.substr(p + 1);
}

bool has_prefix(const std::string& k, const std::string& prefix) {
  return k.size() > prefix.size() && k.compare(0, prefix.size(), prefix) == 0 &&
         k[prefix.size()] == '.';
}

std::string unknown(const std::string& key, const std::vector<std::string>& known,
                    const std::string& where_allowed) {
  std::string msg = "unknown key \"" + key + "\"";
  std::string near = closest(key, known);
  if (!near.empty()) msg += " (did you mean \"" + near + "\"?)";
  msg += "; " + where_allowed;
  return msg;
}

template <class Obj>
void read_table(Obj& o, const Table<Obj>& t, const toml::table& tbl, const std::string& file,
                const std::string& prefix, std::set<std::string>* seen) {
  for (auto&& [k, node] : tbl) {
    std::string key(k.str());
    Where w{file, line_of(node), prefix + key};
    const Field<Obj>* f = t.find(key);
    if (!f) fail(w, unknown(key, t.keys(), "`gouge check --list` shows every key"));
    f->read(o, node, w);
    if (seen) seen->insert(key);
  }
}

struct Reader {
  std::string file;
  Scene s;
  std::map<std::string, Where> set_keys; // full key -> where it was set

  void walk(const toml::table& tbl, const std::string& prefix) {
    const auto& t = scene_table();
    for (auto&& [k, node] : tbl) {
      std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
      Where w{file, line_of(node), key};
      if (key == "materials" || key == "body" || key == "load") continue; // handled below
      if (auto sub = node.as_table()) {
        // A table is valid only where some declared key lives under it.
        bool known_section = false;
        for (auto& f : t.fields)
          if (has_prefix(f.info.key, key)) known_section = true;
        if (!known_section) {
          auto keys = t.keys();
          std::vector<std::string> sections = {"materials", "body", "load"};
          for (auto& kk : keys)
            for (auto p = kk.find('.'); p != std::string::npos; p = kk.find('.', p + 1))
              sections.push_back(kk.substr(0, p));
          fail(w, unknown(key, sections, "not a section of the scene format"));
        }
        walk(*sub, key);
        continue;
      }
      const Field<Scene>* f = t.find(key);
      if (!f) {
        auto keys = t.keys();
        keys.push_back("materials");
        keys.push_back("body");
        keys.push_back("load");
        fail(w, unknown(key, keys, "`gouge check --list` shows every key"));
      }
      f->read(s, node, w);
      set_keys[key] = w;
    }
  }

  void read_materials(const toml::table& root) {
    auto node = root.get("materials");
    if (!node) return;
    auto tbl = node->as_table();
    if (!tbl)
      fail({file, line_of(*node), "materials"}, "expected a table of [materials.NAME] tables");
    for (auto&& [k, sub] : *tbl) {
      std::string name(k.str());
      Where w{file, line_of(sub), "materials." + name};
      auto st = sub.as_table();
      if (!st) fail(w, "expected a table [materials." + name + "] of material properties");
      Material m;
      if (s.kind == "gouge") {
        auto& defs = gouge_material_defaults();
        auto it = defs.find(name);
        if (it == defs.end()) {
          std::vector<std::string> names;
          names.reserve(defs.size());
          for (auto& d : defs)
            names.push_back(d.first);
          fail(w, unknown(name, names,
                          "a gouge scene has the materials grain, formation_upper and "
                          "formation_lower"));
        }
        m = it->second;
      } else {
        for (auto& f : material_table().fields)
          f.set_default(m);
      }
      m.name = name;
      read_table(m, material_table(), *st, file, "materials." + name + ".", nullptr);
      if (s.kind == "gouge") {
        if (name == "grain") s.grain = m;
        if (name == "formation_upper") s.upper = m;
        if (name == "formation_lower") s.lower = m;
      } else {
        s.materials[name] = m;
      }
    }
  }

  template <class Obj>
  void read_array(const toml::table& root, const char* name, const Table<Obj>& t,
                  std::vector<Obj>& out, std::vector<Where>& where) {
    auto node = root.get(name);
    if (!node) return;
    Where w0{file, line_of(*node), name};
    if (s.kind != "bodies")
      fail(w0, std::string("[[") + name + "]] entries belong to kind = \"bodies\" scenes");
    auto arr = node->as_array();
    if (!arr || !arr->is_array_of_tables())
      fail(w0, std::string("expected [[") + name + "]] tables");
    for (std::size_t i = 0; i < arr->size(); ++i) {
      auto& tbl = *arr->get(i)->as_table();
      Obj o;
      for (auto& f : t.fields)
        f.set_default(o);
      std::set<std::string> seen;
      std::string prefix = std::string(name) + "[" + std::to_string(i) + "].";
      read_table(o, t, tbl, file, prefix, &seen);
      out.push_back(o);
      where.push_back({file, line_of(tbl), prefix.substr(0, prefix.size() - 1)});
      seen_fields.push_back(seen);
    }
  }
  std::vector<std::set<std::string>> seen_fields;
};

double profile_peak(const Roughness& r) {
  if (r.profile == "flat") return 0;
  if (r.profile == "self_affine") return 3.5 * r.amplitude; // rms; peaks of a Gaussian profile
  return r.amplitude;
}

bool is_multiple(double a, double b) {
  double q = a / b;
  return std::fabs(q - std::round(q)) < 1e-6 * std::max(1.0, q);
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

void validate_gouge(Reader& r) {
  Scene& s = r.s;
  auto where = [&](const std::string& key) {
    auto it = r.set_keys.find(key);
    return it != r.set_keys.end() ? it->second : Where{r.file, 0, key + " (default)"};
  };
  for (auto& [key, w] : r.set_keys) {
    auto* f = scene_table().find(key);
    if (f && f->info.kinds == "bodies") fail(w, "applies only to kind = \"bodies\" scenes");
  }
  auto& g = s.geometry;
  auto& gr = s.grains;
  if (gr.d_small > gr.d_large)
    fail(where("grains.diameter_small"), "the small diameter (" + num(gr.d_small) +
                                             " m) exceeds the large one (" + num(gr.d_large) +
                                             " m)");
  if (auto msg = geometry::check_disk_pattern(gr.pattern == "ring" ? geometry::DiskPattern::ring
                                                                   : geometry::DiskPattern::fan,
                                              gr.triangles);
      !msg.empty())
    fail(where("grains.triangles"), msg);
  double peak = profile_peak(g.roughness);
  double gap = g.layer_thickness - 2 * peak;
  if (gap < gr.d_large)
    fail(where("geometry.layer_thickness"),
         "the layer (H = " + num(g.layer_thickness) + " m, narrowest gap about " + num(gap) +
             " m after roughness peaks of " + num(peak) +
             " m) is thinner than the largest grain (" + num(gr.d_large) +
             " m); make H larger than d_large + 2 x peak");
  if (g.block_thickness_equivalent != 0 && g.block_thickness_equivalent < g.block_thickness)
    fail(where("geometry.block_thickness_equivalent"),
         "the equivalent thickness (" + num(g.block_thickness_equivalent) +
             " m) is the full block the mesh stands for and cannot be thinner than "
             "geometry.block_thickness (" +
             num(g.block_thickness) + " m); use 0 (or equal) for rigid edges");
  if (g.block_thickness <= 2 * peak)
    fail(where("geometry.block_thickness"),
         "the block must be thicker than twice the roughness peak (" + num(2 * peak) + " m)");
  if (g.layer_length < gr.d_large)
    fail(where("geometry.layer_length"), "the layer is shorter than one large grain");
  if (g.interface_size == 0) g.interface_size = s.sensors.spacing;
  if (!is_multiple(s.sensors.spacing, g.interface_size))
    fail(where("geometry.interface_size"),
         "the sensor spacing (" + num(s.sensors.spacing) +
             " m) must be a whole multiple of the interface element size (" +
             num(g.interface_size) + " m) so that every sensor sits on a node");
  if (g.periodic && !is_multiple(g.layer_length, g.interface_size)) {
    double n = std::max(1.0, std::round(g.layer_length / g.interface_size));
    fail(where("geometry.layer_length"),
         "a periodic cell must hold a whole number of interface elements (" +
             num(g.interface_size) + " m); the nearest valid length is " +
             num(n * g.interface_size) + " m");
  }
  if (g.farfield_size < g.interface_size)
    fail(where("geometry.farfield_size"),
         "the far-field element size must be at least the interface size (" +
             num(g.interface_size) + " m)");
  if (g.roughness.profile != "flat" && g.roughness.wavelength < 2 * g.interface_size)
    fail(where("geometry.roughness.wavelength"),
         "a roughness wavelength below two interface elements (" + num(2 * g.interface_size) +
             " m) cannot be meshed");
  if ((g.roughness.profile == "sawtooth" || g.roughness.profile == "sinusoid") && g.periodic &&
      !is_multiple(g.layer_length, g.roughness.wavelength)) {
    double n = std::max(1.0, std::round(g.layer_length / g.roughness.wavelength));
    fail(where("geometry.roughness.wavelength"),
         "a periodic cell must hold a whole number of roughness periods; the nearest valid "
         "wavelength is " +
             num(g.layer_length / n) + " m");
  }
  // The sawtooth's kinks (every half wavelength) must be face nodes, or the
  // mesh clips its tips.
  if (g.roughness.profile == "sawtooth" &&
      !is_multiple(0.5 * g.roughness.wavelength, g.interface_size)) {
    double k = std::max(1.0, std::round(0.5 * g.roughness.wavelength / g.interface_size));
    fail(where("geometry.roughness.wavelength"),
         "half a sawtooth wavelength must be a whole number of interface elements (" +
             num(g.interface_size) +
             " m) so that its tips are mesh nodes; the nearest valid "
             "wavelength is " +
             num(2 * k * g.interface_size) + " m");
  }
  if (g.roughness.profile == "self_affine" && g.roughness.wavelength > g.layer_length)
    fail(where("geometry.roughness.wavelength"),
         "the shortest self-affine wavelength must not exceed the layer length");
  // Sensors: the window must fit in the layer.
  auto& se = s.sensors;
  if (se.center < 0) {
    // Default: the window centred on the layer, shifted by at most half an
    // element so that every sensor lands on an interface node.
    double half = 0.5 * std::max(0, se.count - 1) * se.spacing;
    double x0 = g.interface_size * std::round((g.layer_length / 2 - half) / g.interface_size);
    se.center = x0 + half;
  }
  if (se.center > g.layer_length)
    fail(where("sensors.center"), "the window centre lies beyond the layer (x > L)");
  if (se.count > 0) {
    double half = 0.5 * (se.count - 1) * se.spacing;
    double x0 = se.center - half, x1 = se.center + half;
    // In double: L / spacing reaches 1e44 for the smallest spacings the
    // range allows, far beyond any integer type.
    const double fit = std::floor(g.layer_length / se.spacing + 1e-9) + (g.periodic ? 0 : 1);
    if (double(se.count) > fit) // then fit < count, so it prints as an integer
      fail(where("sensors.count"), std::to_string(se.count) + " sensors at " + num(se.spacing) +
                                       " m spacing do not fit in the layer of length " +
                                       num(g.layer_length) + " m; at most " +
                                       std::to_string(long(fit)) + " fit");
    if (x0 < -1e-12 || x1 > g.layer_length + 1e-12 || (g.periodic && x1 >= g.layer_length - 1e-12))
      fail(where("sensors.center"), "the sensor window [" + num(x0) + ", " + num(x1) +
                                        "] m leaves the layer [0, " + num(g.layer_length) +
                                        (g.periodic ? ") m" : "] m") + "; move the centre");
    double off = x0 / g.interface_size;
    if (std::fabs(off - std::round(off)) > 1e-6)
      fail(where("sensors.center"),
           "sensor positions must fall on the interface grid (multiples of " +
               num(g.interface_size) + " m from x = 0); the window starts at " + num(x0) + " m");
  }
  double ymin = g.layer_thickness / 2 + peak, ymax = g.layer_thickness / 2 + g.block_thickness;
  for (std::size_t i = 0; i < se.farfield.size(); ++i) {
    auto [x, y] = se.farfield[i];
    if (x < 0 || x > g.layer_length || std::fabs(y) <= ymin || std::fabs(y) >= ymax)
      fail(where("sensors.farfield"),
           "far-field point " + std::to_string(i) + " (" + num(x) + ", " + num(y) +
               ") m is not inside a block; allowed 0 <= x <= " + num(g.layer_length) + " and " +
               num(ymin) + " < |y| < " + num(ymax) + " m");
  }
  // output.sensor_interval = 0: half the grain shear-wave transit time, the
  // time a shear wave takes to cross a mean grain, as the run sees it.
  if (s.output.sensor_interval == 0)
    s.output.sensor_interval = 0.5 * 0.5 * (s.grains.d_small + s.grains.d_large) /
                               wave_speeds(s.grain, s.run.mass_scaling).cs;
  if (s.output.frame_interval < s.output.sensor_interval)
    fail(where("output.frame_interval"), "frames cannot be sampled more often than sensors");
}

const std::vector<std::string> disk_only = {"center", "radius", "triangles", "pattern", "rotation"};
const std::vector<std::string> rect_only = {"origin", "size", "cells", "absorbing_edge",
                                            "absorbing_thickness"};

void validate_bodies(Reader& r, const std::vector<Where>& bw, const std::vector<Where>& lw) {
  Scene& s = r.s;
  if (s.output.sensor_interval == 0) s.output.sensor_interval = 1e-5; // no grains: no transit time
  for (auto& [key, w] : r.set_keys) {
    auto* f = scene_table().find(key);
    if (f && f->info.kinds == "gouge") fail(w, "applies only to kind = \"gouge\" scenes");
  }
  if (s.bodies.empty())
    fail({r.file, 0, "body"}, "a bodies scene needs at least one [[body]] table");
  std::set<std::string> names;
  for (std::size_t i = 0; i < s.bodies.size(); ++i) {
    auto& b = s.bodies[i];
    const Where& w = bw[i];
    if (b.name.empty()) fail(w, "every body needs a name");
    for (char c : b.name)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
        fail(w, "body name \"" + b.name + "\" may hold only letters, digits and _");
    if (!names.insert(b.name).second) fail(w, "duplicate body name \"" + b.name + "\"");
    if (b.material.empty()) fail(w, "body \"" + b.name + "\" needs a material");
    if (!s.materials.count(b.material)) {
      std::vector<std::string> mats;
      for (auto& m : s.materials)
        mats.push_back(m.first);
      std::string msg = "material \"" + b.material + "\" is not defined";
      auto near = closest(b.material, mats);
      if (!near.empty()) msg += " (did you mean \"" + near + "\"?)";
      fail(w, msg + "; add a [materials." + b.material + "] table");
    }
    auto& seen = r.seen_fields[i];
    for (const auto& k : b.shape == "disk" ? rect_only : disk_only)
      if (seen.count(k)) fail(w, "\"" + k + "\" does not apply to a " + b.shape + " body");
    if (b.shape == "disk") {
      auto msg = geometry::check_disk_pattern(b.pattern == "ring" ? geometry::DiskPattern::ring
                                                                  : geometry::DiskPattern::fan,
                                              b.triangles);
      if (!msg.empty()) fail(w, msg);
    } else {
      if (!(b.size[0] > 0 && b.size[1] > 0)) fail(w, "rectangle size must be positive");
      if (b.absorbing_edge != "none" && !(b.absorbing_thickness > 0))
        fail(w, "absorbing_edge = \"" + b.absorbing_edge +
                    "\" needs absorbing_thickness > 0 (the removed thickness behind it)");
      if (b.absorbing_edge != "none" && b.fixed)
        fail(w, "a fixed body cannot have an absorbing edge (its nodes are all held)");
    }
  }
  static const std::set<std::string> sets = {"left", "right", "top", "bottom", "all", "center"};
  for (std::size_t i = 0; i < s.loads.size(); ++i) {
    auto& l = s.loads[i];
    const Where& w = lw[i];
    auto dot = l.nodes.find('.');
    if (l.nodes.empty() || dot == std::string::npos)
      fail(w, "nodes must name a set as <body>.<set>, e.g. \"plate.left\"");
    std::string body = l.nodes.substr(0, dot), set = l.nodes.substr(dot + 1);
    if (!names.count(body)) {
      std::string msg = "no body named \"" + body + "\"";
      auto near = closest(body, std::vector<std::string>(names.begin(), names.end()));
      if (!near.empty()) msg += " (did you mean \"" + near + "\"?)";
      fail(w, msg);
    }
    if (!sets.count(set)) {
      std::string msg = "unknown node set \"" + set + "\"";
      auto near = closest(set, std::vector<std::string>(sets.begin(), sets.end()));
      if (!near.empty()) msg += " (did you mean \"" + near + "\"?)";
      fail(w, msg + "; sets are left, right, top, bottom, all, center");
    }
    if (l.time_function != "constant" && !(l.duration > 0))
      fail(w, "time_function \"" + l.time_function + "\" needs a positive duration");
  }
}

std::string resolved_text(Scene& s) {
  std::ostringstream os;
  os << "# resolved scene (every key, SI units)\n";
  std::string section = "";
  for (auto& f : scene_table().fields) {
    if (f.info.kinds.find(s.kind) == std::string::npos) continue;
    auto p = f.info.key.rfind('.');
    std::string sec = p == std::string::npos ? "" : f.info.key.substr(0, p);
    if (sec != section) {
      os << "\n[" << sec << "]\n";
      section = sec;
    }
    os << leaf(f.info.key) << " = " << f.show(s) << "\n";
  }
  auto mat = [&](const std::string& name, Material m) {
    os << "\n[materials." << toml_key(name) << "]\n";
    for (auto& f : material_table().fields)
      os << f.info.key << " = " << f.show(m) << "\n";
  };
  if (s.kind == "gouge") {
    mat("grain", s.grain);
    mat("formation_upper", s.upper);
    mat("formation_lower", s.lower);
  } else {
    for (auto& [n, m] : s.materials)
      mat(n, m);
    for (auto& b : s.bodies) {
      os << "\n[[body]]\n";
      BodySpec c = b;
      for (auto& f : body_table().fields) {
        bool disk_key = false, rect_key = false;
        for (const auto& k : disk_only)
          disk_key |= f.info.key == k;
        for (const auto& k : rect_only)
          rect_key |= f.info.key == k;
        if ((b.shape == "disk" && rect_key) || (b.shape == "rectangle" && disk_key)) continue;
        os << f.info.key << " = " << f.show(c) << "\n";
      }
    }
    for (auto& l : s.loads) {
      os << "\n[[load]]\n";
      Load c = l;
      for (auto& f : load_table().fields)
        os << f.info.key << " = " << f.show(c) << "\n";
    }
  }
  return os.str();
}

Scene parse_table(const toml::table& root, const std::string& file) {
  Reader r;
  r.file = file;
  for (auto& f : scene_table().fields)
    f.set_default(r.s);
  r.s.grain = gouge_material_defaults().at("grain");
  r.s.upper = gouge_material_defaults().at("formation_upper");
  r.s.lower = gouge_material_defaults().at("formation_lower");
  // kind first: it decides which keys are allowed.
  if (auto k = root.get("kind"))
    scene_table().find("kind")->read(r.s, *k, {file, line_of(*k), "kind"});
  r.walk(root, "");
  r.read_materials(root);
  std::vector<Where> bw, lw;
  r.read_array(root, "body", body_table(), r.s.bodies, bw);
  std::size_t nb = r.seen_fields.size();
  r.read_array(root, "load", load_table(), r.s.loads, lw);
  r.seen_fields.resize(nb);
  r.s.source = file;
  if (r.s.kind == "gouge")
    validate_gouge(r);
  else
    validate_bodies(r, bw, lw);
  r.s.resolved_toml = resolved_text(r.s);
  return r.s;
}

} // namespace

Scene parse(const std::string& text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << origin << ":" << e.source().begin.line << ":" << e.source().begin.column
       << ": TOML syntax error: " << e.description();
    throw SceneError(os.str());
  }
  return parse_table(root, origin);
}

Scene load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError("cannot open scene file \"" + path + "\": " + std::strerror(errno));
  // A directory opens on Linux but reads nothing; it must not pass for an
  // empty scene.
  if (std::filesystem::is_directory(path))
    throw SceneError("scene file \"" + path + "\" is a directory, not a TOML file");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  // A file with no key at all is a mistake (an editor that saved nothing, a
  // copy that failed), not a request for the paper-sized defaults.
  std::istringstream lines(text);
  bool any = false;
  for (std::string l; !any && std::getline(lines, l);) {
    const auto b = l.find_first_not_of(" \t\r");
    any = b != std::string::npos && l[b] != '#';
  }
  if (!any)
    throw SceneError("scene file \"" + path +
                     "\" is empty (no table or key): a scene needs at least `kind = \"gouge\"`; "
                     "start from data/scenes/tiny.toml");
  return parse(text, path);
}

Scene defaults() {
  return parse("", "<defaults>");
}

} // namespace gouge::scene
