// Every scene parameter, declared once: key, type, SI unit, default, allowed
// range and a help line. The parser, the validation, `gouge check`, the
// resolved-scene echo written into every output file and the parameter table
// of docs/scene-format.md all read these declarations (style.md, point 4;
// deal.II's ParameterHandler is the model).
#include "gouge/scene/schema.hpp"
#include "gouge/scene/scene.hpp"
#include "schema_impl.hpp"

#include "gouge/geometry/disk.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>

namespace gouge::scene {
namespace detail {

// ---- a small declaration vocabulary ----------------------------------------

namespace {

// Shortest text that reads back to the same double.
std::string fmt_real(double v) {
  std::string s;
  for (int prec = 1; prec <= 17; ++prec) {
    std::ostringstream os;
    os.precision(prec);
    os << v;
    s = os.str();
    if (std::strtod(s.c_str(), nullptr) == v) break;
  }
  // Keep TOML floats recognisable as floats.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string range_text(double lo, bool lo_open, double hi, bool hi_open) {
  auto b = [](double v) {
    if (std::isinf(v)) return std::string(v > 0 ? "inf" : "-inf");
    std::ostringstream os;
    os << v;
    return os.str();
  };
  return std::string(lo_open ? "(" : "[") + b(lo) + ", " + b(hi) + (hi_open ? ")" : "]");
}

bool in_range(double v, double lo, bool lo_open, double hi, bool hi_open) {
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

[[noreturn]] void bad(const Where& w, const std::string& what) {
  throw SceneError(w.text() + ": " + what);
}

double as_real(const toml::node& n, const Where& w) {
  if (auto v = n.as_floating_point()) return v->get();
  if (auto v = n.as_integer()) return double(v->get());
  bad(w, "expected a number, got " + type_name(n));
}

} // namespace

std::string Where::text() const {
  std::ostringstream os;
  os << file;
  if (line > 0) os << ":" << line;
  os << ": " << key;
  return os.str();
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
  case toml::node_type::string:
    return "a string";
  case toml::node_type::integer:
    return "an integer";
  case toml::node_type::floating_point:
    return "a number";
  case toml::node_type::boolean:
    return "a boolean";
  case toml::node_type::array:
    return "an array";
  case toml::node_type::table:
    return "a table";
  default:
    return "a date/time";
  }
}

template <class Obj>
void Table<Obj>::real(std::string key, std::string unit, double def, double lo, bool lo_open,
                      double hi, bool hi_open, std::string help, std::function<double&(Obj&)> ref) {
  Field<Obj> f;
  f.info = {key, "real", unit, fmt_real(def), range_text(lo, lo_open, hi, hi_open), help, ""};
  f.set_default = [ref, def](Obj& o) { ref(o) = def; };
  f.read = [=](Obj& o, const toml::node& n, const Where& w) {
    double v = as_real(n, w);
    if (!std::isfinite(v)) bad(w, "must be finite");
    if (!in_range(v, lo, lo_open, hi, hi_open))
      bad(w, "value " + fmt_real(v) + " " + unit + " is out of range; allowed " +
                 range_text(lo, lo_open, hi, hi_open) + " " + unit);
    ref(o) = v;
  };
  f.show = [ref](Obj& o) { return fmt_real(ref(o)); };
  fields.push_back(std::move(f));
}

template <class Obj>
void Table<Obj>::integer(std::string key, std::string unit, int64_t def, int64_t lo, int64_t hi,
                         std::string help, std::function<void(Obj&, int64_t)> set,
                         std::function<int64_t(Obj&)> get) {
  Field<Obj> f;
  f.info = {key,
            "integer",
            unit,
            std::to_string(def),
            "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
            help,
            ""};
  f.set_default = [set, def](Obj& o) { set(o, def); };
  f.read = [=](Obj& o, const toml::node& n, const Where& w) {
    auto v = n.as_integer();
    if (!v) bad(w, "expected an integer, got " + type_name(n));
    int64_t x = v->get();
    if (x < lo || x > hi)
      bad(w, "value " + std::to_string(x) + " is out of range; allowed [" + std::to_string(lo) +
                 ", " + std::to_string(hi) + "]");
    set(o, x);
  };
  f.show = [get](Obj& o) { return std::to_string(get(o)); };
  fields.push_back(std::move(f));
}

template <class Obj>
void Table<Obj>::boolean(std::string key, bool def, std::string help,
                         std::function<bool&(Obj&)> ref) {
  Field<Obj> f;
  f.info = {key, "boolean", "-", def ? "true" : "false", "true | false", help, ""};
  f.set_default = [ref, def](Obj& o) { ref(o) = def; };
  f.read = [ref](Obj& o, const toml::node& n, const Where& w) {
    auto v = n.as_boolean();
    if (!v) bad(w, "expected true or false, got " + type_name(n));
    ref(o) = v->get();
  };
  f.show = [ref](Obj& o) { return std::string(ref(o) ? "true" : "false"); };
  fields.push_back(std::move(f));
}

template <class Obj>
void Table<Obj>::choice(std::string key, const std::string& def,
                        const std::vector<std::string>& choices, std::string help,
                        std::function<std::string&(Obj&)> ref) {
  Field<Obj> f;
  std::string all;
  for (auto& c : choices)
    all += (all.empty() ? "" : " | ") + c;
  f.info = {key, "string", "-", "\"" + def + "\"", all, help, ""};
  f.set_default = [ref, def](Obj& o) { ref(o) = def; };
  f.read = [=](Obj& o, const toml::node& n, const Where& w) {
    auto v = n.as_string();
    if (!v) bad(w, "expected a string, got " + type_name(n));
    std::string s = v->get();
    for (auto& c : choices)
      if (c == s) {
        ref(o) = s;
        return;
      }
    std::string msg = "\"" + s + "\" is not allowed; choose one of " + all;
    std::string near = closest(s, choices);
    if (!near.empty()) msg += " (did you mean \"" + near + "\"?)";
    bad(w, msg);
  };
  f.show = [ref](Obj& o) { return "\"" + ref(o) + "\""; };
  fields.push_back(std::move(f));
}

template <class Obj>
void Table<Obj>::text(std::string key, const std::string& def, std::string help,
                      std::function<std::string&(Obj&)> ref) {
  Field<Obj> f;
  f.info = {key, "string", "-", def.empty() ? "\"\"" : "\"" + def + "\"", "any", help, ""};
  f.set_default = [ref, def](Obj& o) { ref(o) = def; };
  f.read = [ref](Obj& o, const toml::node& n, const Where& w) {
    auto v = n.as_string();
    if (!v) bad(w, "expected a string, got " + type_name(n));
    ref(o) = v->get();
  };
  f.show = [ref](Obj& o) { return toml_quote(ref(o)); };
  fields.push_back(std::move(f));
}

template <class Obj>
void Table<Obj>::vec2(std::string key, std::string unit, std::array<double, 2> def,
                      std::string help, std::function<std::array<double, 2>&(Obj&)> ref) {
  Field<Obj> f;
  f.info = {key,      "[real, real]", unit, "[" + fmt_real(def[0]) + ", " + fmt_real(def[1]) + "]",
            "finite", help,           ""};
  f.set_default = [ref, def](Obj& o) { ref(o) = def; };
  f.read = [ref](Obj& o, const toml::node& n, const Where& w) {
    auto a = n.as_array();
    if (!a || a->size() != 2) bad(w, "expected an array of two numbers, e.g. [0.0, 1.0]");
    for (int i = 0; i < 2; ++i) {
      double v = as_real(*a->get(i), w);
      if (!std::isfinite(v)) bad(w, "must be finite");
      ref(o)[i] = v;
    }
  };
  f.show = [ref](Obj& o) { return "[" + fmt_real(ref(o)[0]) + ", " + fmt_real(ref(o)[1]) + "]"; };
  fields.push_back(std::move(f));
}

template <class Obj>
void Table<Obj>::points(std::string key, std::string unit, std::string help,
                        std::function<std::vector<std::array<double, 2>>&(Obj&)> ref) {
  Field<Obj> f;
  f.info = {key, "[[real, real], ...]", unit, "[]", "finite", help, ""};
  f.set_default = [ref](Obj& o) { ref(o).clear(); };
  f.read = [ref](Obj& o, const toml::node& n, const Where& w) {
    auto a = n.as_array();
    if (!a) bad(w, "expected an array of [x, y] points");
    ref(o).clear();
    for (std::size_t i = 0; i < a->size(); ++i) {
      auto p = a->get(i)->as_array();
      if (!p || p->size() != 2)
        bad(w, "entry " + std::to_string(i) + " must be an [x, y] pair of numbers");
      std::array<double, 2> xy{as_real(*p->get(0), w), as_real(*p->get(1), w)};
      if (!std::isfinite(xy[0]) || !std::isfinite(xy[1])) bad(w, "must be finite");
      ref(o).push_back(xy);
    }
  };
  f.show = [ref](Obj& o) {
    std::string s = "[";
    for (auto& p : ref(o))
      s += std::string(s.size() > 1 ? ", " : "") + "[" + fmt_real(p[0]) + ", " + fmt_real(p[1]) +
           "]";
    return s + "]";
  };
  fields.push_back(std::move(f));
}

template <class Obj>
void Table<Obj>::flags2(std::string key, std::array<bool, 2> def, std::string help,
                        std::function<std::array<bool, 2>&(Obj&)> ref) {
  Field<Obj> f;
  auto b = [](bool v) { return std::string(v ? "true" : "false"); };
  f.info = {key, "[boolean, boolean]", "-", "[" + b(def[0]) + ", " + b(def[1]) + "]", "", help, ""};
  f.set_default = [ref, def](Obj& o) { ref(o) = def; };
  f.read = [ref](Obj& o, const toml::node& n, const Where& w) {
    auto a = n.as_array();
    if (!a || a->size() != 2 || !a->get(0)->as_boolean() || !a->get(1)->as_boolean())
      bad(w, "expected two booleans, e.g. [true, false]");
    ref(o) = {a->get(0)->as_boolean()->get(), a->get(1)->as_boolean()->get()};
  };
  f.show = [ref, b](Obj& o) { return "[" + b(ref(o)[0]) + ", " + b(ref(o)[1]) + "]"; };
  fields.push_back(std::move(f));
}

template <class Obj>
void Table<Obj>::int2(std::string key, std::array<int, 2> def, int lo, int hi, std::string help,
                      std::function<std::array<int, 2>&(Obj&)> ref) {
  Field<Obj> f;
  f.info = {key,
            "[integer, integer]",
            "-",
            "[" + std::to_string(def[0]) + ", " + std::to_string(def[1]) + "]",
            "each in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
            help,
            ""};
  f.set_default = [ref, def](Obj& o) { ref(o) = def; };
  f.read = [=](Obj& o, const toml::node& n, const Where& w) {
    auto a = n.as_array();
    if (!a || a->size() != 2 || !a->get(0)->as_integer() || !a->get(1)->as_integer())
      bad(w, "expected two integers, e.g. [40, 20]");
    for (int i = 0; i < 2; ++i) {
      int64_t v = a->get(i)->as_integer()->get();
      if (v < lo || v > hi)
        bad(w, "each entry must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      ref(o)[i] = int(v);
    }
  };
  f.show = [ref](Obj& o) {
    return "[" + std::to_string(ref(o)[0]) + ", " + std::to_string(ref(o)[1]) + "]";
  };
  fields.push_back(std::move(f));
}

template <class Obj> const Field<Obj>* Table<Obj>::find(const std::string& key) const {
  for (auto& f : fields)
    if (f.info.key == key) return &f;
  return nullptr;
}

template <class Obj> std::vector<std::string> Table<Obj>::keys() const {
  std::vector<std::string> k;
  for (auto& f : fields)
    k.push_back(f.info.key);
  return k;
}

template struct Table<Scene>;
template struct Table<Material>;
template struct Table<BodySpec>;
template struct Table<Load>;

// ---- Levenshtein "did you mean" ---------------------------------------------

static std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string toml_quote(const std::string& s) {
  // TOML forbids raw control characters (but tab) in basic strings; an
  // unescaped newline in a name made the echoed scene unreadable.
  std::string out = "\"";
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04X", unsigned(u));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string toml_key(const std::string& s) {
  bool bare = !s.empty();
  for (char c : s)
    bare = bare && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-');
  return bare ? s : toml_quote(s);
}

std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::string::npos;
  auto leaf = [](const std::string& k) {
    auto p = k.rfind('.');
    return p == std::string::npos ? k : k.substr(p + 1);
  };
  for (auto& c : candidates) {
    std::size_t d = std::min(edit_distance(word, c),
                             edit_distance(leaf(word), leaf(c)) + (leaf(word) == word ? 0 : 1));
    if (d < best_d) best_d = d, best = c;
  }
  // Accept a suggestion within about a third of the word's length, or one the
  // word is an abbreviation of ("sinus" -> "sinusoid").
  if (best_d <= std::max<std::size_t>(2, leaf(word).size() / 3)) return best;
  if (word.size() >= 3)
    for (auto& c : candidates)
      if (leaf(c).rfind(leaf(word), 0) == 0) return c;
  return {};
}

// ---- the declarations --------------------------------------------------------

constexpr double inf = HUGE_VAL;

static void declare_material(Table<Material>& t) {
  t.real("density", "kg/m^3", 2500, 0, true, 1e6, false, "mass density (before run.mass_scaling)",
         [](Material& m) -> double& { return m.density; });
  t.real("youngs_modulus", "Pa", 1e9, 0, true, 1e13, false, "Young's modulus E",
         [](Material& m) -> double& { return m.youngs_modulus; });
  t.real("poisson_ratio", "-", 0.25, 0, false, 0.5, true,
         "Poisson's ratio nu (plane strain needs nu < 0.5)",
         [](Material& m) -> double& { return m.poisson_ratio; });
  t.real(
      "damping", "-", 0.0, 0, false, 1, true,
      "viscous element damping as a fraction of critical (Munjiza 2004, k_s = 2 h xi sqrt(E rho))",
      [](Material& m) -> double& { return m.damping; });
}

const Table<Material>& material_table() {
  static Table<Material> t = [] {
    Table<Material> t;
    declare_material(t);
    return t;
  }();
  return t;
}

// Defaults of the three gouge materials differ; they are declared here, once,
// as overrides of the generic material declaration above.
// Sources (our assumptions; the paper's Table I is not available to us):
//  grain: glass-like density 2500 kg/m^3 and nu 0.25 with a softened E = 1 GPa
//         (stiffness number kappa = E/N ~ 3.6e4 at N = 28 kPa, still in the
//         rigid-grain regime of GDR MiDi 2004, and 8x fewer steps than glass);
//  formation: rock-like density 2700 kg/m^3, nu 0.25, E = 1 GPa default; the
//         scene files scale it with block thickness (docs/solver-notes.md, "Truncated blocks").
const std::map<std::string, Material>& gouge_material_defaults() {
  static std::map<std::string, Material> m = {
      {"grain", {"grain", 2500, 1e9, 0.25, 0.0}},
      {"formation_upper", {"formation_upper", 2700, 1e9, 0.25, 0.0}},
      {"formation_lower", {"formation_lower", 2700, 1e9, 0.25, 0.0}},
  };
  return m;
}

const Table<Scene>& scene_table() {
  static Table<Scene> t = [] {
    Table<Scene> t;
    auto G = "gouge", GB = "gouge, bodies";
    auto mark = [&t](const char* kinds) { t.fields.back().info.kinds = kinds; };

    t.choice("kind", "gouge", {"gouge", "bodies"},
             "gouge: the sheared-layer experiment; bodies: a list of disks and rectangles",
             [](Scene& s) -> std::string& { return s.kind; });
    mark(GB);
    t.text("name", "", "short name of the scene, echoed into outputs",
           [](Scene& s) -> std::string& { return s.name; });
    mark(GB);
    t.text("description", "", "free text", [](Scene& s) -> std::string& { return s.description; });
    mark(GB);
    t.vec2("gravity", "m/s^2", {0, 0}, "body acceleration (off by default)",
           [](Scene& s) -> std::array<double, 2>& { return s.gravity; });
    mark(GB);

    // geometry ------------------------------------------------------------
    t.real("geometry.layer_length", "m", 0.024, 0, true, 10, false,
           "L, length of the gouge layer (the cell length when periodic)",
           [](Scene& s) -> double& { return s.geometry.layer_length; });
    mark(G);
    t.real("geometry.layer_thickness", "m", 0.01, 0, true, 1, false,
           "H, nominal gap between the two formation faces",
           [](Scene& s) -> double& { return s.geometry.layer_thickness; });
    mark(G);
    t.real("geometry.block_thickness", "m", 0.02, 0, true, 10, false,
           "T, thickness of each formation block",
           [](Scene& s) -> double& { return s.geometry.block_thickness; });
    mark(G);
    t.real("geometry.block_thickness_equivalent", "m", 0, 0, false, 100, false,
           "H_full, the block thickness the meshed T stands for: the outer (drive and load) "
           "edges get the removed H_full - T as springs (its static compliance) and "
           "Lysmer-Kuhlemeyer dashpots (absorbing above ~1.6 c / (H_full - T)); 0 or equal "
           "to block_thickness = off (rigid edges)",
           [](Scene& s) -> double& { return s.geometry.block_thickness_equivalent; });
    mark(G);
    t.boolean("geometry.periodic", true,
              "periodic along x: nodes at x=0 and x=L match and the packing wraps",
              [](Scene& s) -> bool& { return s.geometry.periodic; });
    mark(G);
    t.real("geometry.interface_size", "m", 0, 0, false, 0.1, false,
           "element size along the rough faces; 0 = sensors.spacing",
           [](Scene& s) -> double& { return s.geometry.interface_size; });
    mark(G);
    t.real("geometry.farfield_size", "m", 5e-3, 0, true, 1, false,
           "element size at the blocks' outer edges",
           [](Scene& s) -> double& { return s.geometry.farfield_size; });
    mark(G);
    t.real("geometry.grading", "-", 0.3, 0, true, 10, false,
           "growth of the element size per unit distance from the face (dh/dd)",
           [](Scene& s) -> double& { return s.geometry.grading; });
    mark(G);
    t.choice("geometry.roughness.profile", "sawtooth",
             {"flat", "sawtooth", "sinusoid", "self_affine"},
             "shape of both formation faces toward the gouge",
             [](Scene& s) -> std::string& { return s.geometry.roughness.profile; });
    mark(G);
    t.real("geometry.roughness.amplitude", "m", 0.2e-3, 0, false, 0.1, false,
           "half peak-to-peak height (sawtooth, sinusoid) or rms height (self_affine)",
           [](Scene& s) -> double& { return s.geometry.roughness.amplitude; });
    mark(G);
    t.real("geometry.roughness.wavelength", "m", 2.4e-3, 0, true, 10, false,
           "period (sawtooth, sinusoid) or shortest wavelength (self_affine)",
           [](Scene& s) -> double& { return s.geometry.roughness.wavelength; });
    mark(G);
    t.real("geometry.roughness.hurst", "-", 0.8, 0, true, 1, false,
           "Hurst exponent of the self-affine profile",
           [](Scene& s) -> double& { return s.geometry.roughness.hurst; });
    mark(G);
    t.integer(
        "geometry.roughness.seed", "-", 1, 0, (int64_t(1) << 62), "seed of the self-affine profile",
        [](Scene& s, int64_t v) { s.geometry.roughness.seed = v; },
        [](Scene& s) { return s.geometry.roughness.seed; });
    mark(G);

    // grains ----------------------------------------------------------------
    t.real("grains.diameter_small", "m", 1.2e-3, 0, true, 0.1, false, "small disk diameter",
           [](Scene& s) -> double& { return s.grains.d_small; });
    mark(G);
    t.real("grains.diameter_large", "m", 1.6e-3, 0, true, 0.1, false, "large disk diameter",
           [](Scene& s) -> double& { return s.grains.d_large; });
    mark(G);
    t.real("grains.number_ratio", "-", 1.0, 0, true, 100, false,
           "number of small disks per large disk",
           [](Scene& s) -> double& { return s.grains.number_ratio; });
    mark(G);
    t.integer(
        "grains.triangles", "-", 24, 6, 100000, "constant-strain triangles per disk",
        [](Scene& s, int64_t v) { s.grains.triangles = int(v); },
        [](Scene& s) { return int64_t(s.grains.triangles); });
    mark(G);
    t.choice("grains.pattern", "fan", {"fan", "ring"},
             "fan: wedges around a centre node; ring: concentric rings, N = 6 k^2",
             [](Scene& s) -> std::string& { return s.grains.pattern; });
    mark(G);
    t.choice("grains.mass_lumping", "standard", {"standard", "inertia"},
             "standard: rho A / 3 per element vertex (Munjiza's lineage; a 24-fan carries "
             "(2/3) m r^2 instead of 0.494 m r^2); inertia: rescaled so that each disk keeps "
             "its mass and the meshed polygon's polar moment",
             [](Scene& s) -> std::string& { return s.grains.mass_lumping; });
    mark(G);
    t.integer(
        "grains.seed", "-", 1, 0, (int64_t(1) << 62), "packing seed",
        [](Scene& s, int64_t v) { s.grains.seed = v; }, [](Scene& s) { return s.grains.seed; });
    mark(G);

    // contact ---------------------------------------------------------------
    t.real(
        "contact.penalty_factor", "-", 100, 0, true, 1e6, false,
        "alpha; the normal penalty is p = alpha min(E_a, E_b) of the two elements (Munjiza 2004, "
        "sec. 2.4-2.6)",
        [](Scene& s) -> double& { return s.contact.penalty_factor; });
    mark(GB);
    t.real("contact.friction_grain", "-", 0.3, 0, false, 10, false,
           "Coulomb friction coefficient between grains (and between verification bodies)",
           [](Scene& s) -> double& { return s.contact.friction_grain; });
    mark(GB);
    t.real("contact.friction_block", "-", 0.3, 0, false, 10, false,
           "Coulomb friction coefficient between grains and the formation",
           [](Scene& s) -> double& { return s.contact.friction_block; });
    mark(G);
    t.real("contact.normal_damping", "-", 0.1, 0, false, 1, true,
           "normal contact damping as a fraction of critical",
           [](Scene& s) -> double& { return s.contact.normal_damping; });
    mark(GB);
    t.real("contact.tangential_ratio", "-", 0.5, 0, true, 10, false,
           "tangential spring stiffness over the normal penalty",
           [](Scene& s) -> double& { return s.contact.tangential_ratio; });
    mark(GB);
    t.text("contact.law", "grain",
           "contact law by name: grain = Munjiza potential per triangle pair, pairs clustered "
           "into grain contacts with one normal, one critical-fraction dashpot and one Coulomb "
           "spring each; pair = the same pieces on every triangle pair (Munjiza's lineage); "
           "the solver's registry lists the others",
           [](Scene& s) -> std::string& { return s.contact.law; });
    mark(GB);
    t.real("contact.buffer", "-", 0.1, 0, true, 1, false,
           "Verlet skin of the broad phase, as a fraction of the smallest grain radius",
           [](Scene& s) -> double& { return s.contact.buffer; });
    mark(GB);

    // drive -----------------------------------------------------------------
    t.real("drive.velocity", "m/s", 0.5e-3, 0, false, 100, false,
           "V0, x-velocity of the drive edge (top of the upper block)",
           [](Scene& s) -> double& { return s.drive.velocity; });
    mark(G);
    t.real("drive.ramp_time", "s", 0, 0, false, 10, true,
           "the drive velocity rises from 0 to V0 as (1 - cos(pi t / ramp_time)) / 2 over this "
           "time at the start of shear, so the step does not ring the blocks; 0 = a step",
           [](Scene& s) -> double& { return s.drive.ramp_time; });
    mark(G);
    t.real("drive.normal_stress", "Pa", 28e3, 0, true, 1e10, false,
           "N, normal stress applied through the load edge (bottom of the lower block)",
           [](Scene& s) -> double& { return s.drive.normal_stress; });
    mark(G);
    t.real("drive.consolidation_time", "s", 0.01, 0, false, 1e4, false,
           "longest consolidation stage (normal load on, no drive)",
           [](Scene& s) -> double& { return s.drive.consolidation_time; });
    mark(G);
    t.real("drive.consolidation_ke", "-", 1e-2, 0, true, 1, false,
           "consolidation ends when kinetic energy / (M V0^2 / 2) falls below this (M: all "
           "moving mass) and the normal force is within 2 % of N L",
           [](Scene& s) -> double& { return s.drive.consolidation_ke; });
    mark(G);
    t.real("drive.load_mass", "kg/m", 0, 0, false, inf, true,
           "mass of the rigid load edge per unit thickness; 0 = the lower block's mass",
           [](Scene& s) -> double& { return s.drive.load_mass; });
    mark(G);

    // sensors ---------------------------------------------------------------
    t.integer(
        "sensors.count", "-", 80, 0, 1000000, "T and B sensor pairs",
        [](Scene& s, int64_t v) { s.sensors.count = int(v); },
        [](Scene& s) { return int64_t(s.sensors.count); });
    mark(G);
    t.real("sensors.spacing", "m", 0.24e-3, 0, true, 1, false, "distance between sensors along x",
           [](Scene& s) -> double& { return s.sensors.spacing; });
    mark(G);
    t.real("sensors.center", "m", -1, -1, false, 10, false,
           "x of the sensor window centre; -1 = L/2",
           [](Scene& s) -> double& { return s.sensors.center; });
    mark(G);
    t.points("sensors.farfield", "m", "far-field points (x, y) inside a block, the AE receivers",
             [](Scene& s) -> std::vector<std::array<double, 2>>& { return s.sensors.farfield; });
    mark(G);

    // output ------------------------------------------------------------------
    t.real("output.sensor_interval", "s", 0, 0, false, inf, true,
           "simulated time between sensor samples (sensors.h5); 0 = half the grain shear-wave "
           "transit time d/c_s (d the mean grain diameter, c_s with run.mass_scaling), so that "
           "events resolve a grain's transit; bodies scenes: 0 = 1e-5 s",
           [](Scene& s) -> double& { return s.output.sensor_interval; });
    mark(GB);
    t.real("output.frame_interval", "s", 1e-3, 0, true, inf, true,
           "simulated time between field frames (frames.h5)",
           [](Scene& s) -> double& { return s.output.frame_interval; });
    mark(GB);
    t.real("output.flush_interval", "s", 5, 0, true, inf, true,
           "wall-clock seconds between HDF5 flushes",
           [](Scene& s) -> double& { return s.output.flush_interval; });
    mark(GB);
    // The far-field prediction's input; it grows with the layer's length, so
    // a long layer can turn it off (docs/farfield.md, docs/output-format.md).
    t.boolean("output.face_record", true,
              "record the grains' mean contact force and the displacement of every block-face "
              "node at each sample (sensors.h5 /face, read by gouge green / analyze for the "
              "far-field prediction); costs 32 bytes per face node per sample",
              [](Scene& s) -> bool& { return s.output.face_record; });
    mark(G);
    // A step count, not a time: a checkpoint and a step both cost in
    // proportion to the mesh, so a fixed count keeps the checkpoints' share
    // of the run time the same at every size (docs/performance.md).
    t.integer(
        "output.checkpoint_interval", "steps", 100000, 0, int64_t(1) << 40,
        "steps between checkpoints (DIR/checkpoint.h5, for gouge run --resume); one is also "
        "written at SIGINT/SIGTERM and when the run ends; 0 = only then",
        [](Scene& s, int64_t v) { s.output.checkpoint_interval = long(v); },
        [](Scene& s) { return int64_t(s.output.checkpoint_interval); });
    mark(GB);

    // run -------------------------------------------------------------------
    t.real("run.duration", "s", 0.1, 0, true, 1e6, false,
           "simulated time of the shear stage (gouge) or of the whole run (bodies)",
           [](Scene& s) -> double& { return s.run.duration; });
    mark(GB);
    t.real("run.dt_safety", "-", 0.8, 0, true, 1, false,
           "time step as a fraction of the static stability bound (measured 1.3-15x below the "
           "exact limit, docs/verification.md; 0.8 keeps a margin of 1.6x or more)",
           [](Scene& s) -> double& { return s.run.dt_safety; });
    mark(GB);
    t.real("run.mass_scaling", "-", 1, 1, false, 1e12, false,
           "density multiplier for all materials (buys a larger dt, changes the inertial number)",
           [](Scene& s) -> double& { return s.run.mass_scaling; });
    mark(GB);
    t.integer(
        "run.threads", "-", 0, 0, 1024, "OpenMP threads; 0 = all cores",
        [](Scene& s, int64_t v) { s.run.threads = int(v); },
        [](Scene& s) { return int64_t(s.run.threads); });
    mark(GB);

    // solver ------------------------------------------------------------------
    // Numerical controls, measured in docs/solver-notes.md.
    t.real("solver.consolidation_min_fraction", "-", 0.2, 0, false, 1, false,
           "share of drive.consolidation_time before the kinetic-energy test may end consolidation",
           [](Scene& s) -> double& { return s.solver.consolidation_min_fraction; });
    mark(G);
    t.real("solver.consolidation_damping", "1/s", 0, -1, false, inf, true,
           "mass-proportional damping during consolidation (it caps the load edge's approach "
           "speed at N L / (M c), so the local damping alone is the default); "
           "-1 = 50 / drive.consolidation_time",
           [](Scene& s) -> double& { return s.solver.consolidation_damping; });
    mark(G);
    t.real("solver.consolidation_local_damping", "-", 0.7, 0, false, 1, true,
           "Cundall local damping during consolidation (each free node's force reduced by "
           "alpha |f| against its velocity)",
           [](Scene& s) -> double& { return s.solver.consolidation_local_damping; });
    mark(G);
    t.real("solver.shear_damping", "1/s", 0, 0, false, inf, true,
           "mass-proportional damping during shear (gouge) or the whole run (bodies)",
           [](Scene& s) -> double& { return s.solver.shear_damping; });
    mark(GB);
    t.real("solver.energy_growth_factor", "-", 10, 1, true, inf, true,
           "the run stops when stored energy exceeds this factor times (initial energy + |work|); "
           "bodies scenes with no load and no gravity use at most 1.5",
           [](Scene& s) -> double& { return s.solver.energy_growth_factor; });
    mark(GB);
    t.integer(
        "solver.check_interval", "steps", 50, 1, 1000000, "period of the NaN / Inf scan",
        [](Scene& s, int64_t v) { s.solver.check_interval = int(v); },
        [](Scene& s) { return int64_t(s.solver.check_interval); });
    mark(GB);
    t.integer(
        "solver.parallel_min", "elements", 8192, 0, int64_t(1) << 40,
        "scenes with fewer elements run on one thread (on the shared 2-core machine 2 threads "
        "lost below about 3500 elements and gained from about 5000; docs/performance.md)",
        [](Scene& s, int64_t v) { s.solver.parallel_min = v; },
        [](Scene& s) { return s.solver.parallel_min; });
    mark(GB);
    t.boolean(
        "solver.contact_dt_min_altitude", false,
        "time-step bound: the contact stiffness 3 p / h per unit edge length from each "
        "element's smallest altitude (holds at any penetration depth) instead of its altitude "
        "over the boundary edge",
        [](Scene& s) -> bool& { return s.solver.contact_dt_min_altitude; });
    mark(GB);
    t.integer(
        "solver.flush_samples", "samples", 200, 0, int64_t(1) << 40,
        "flush the HDF5 files every this many sensor samples (deterministic); 0 = off",
        [](Scene& s, int64_t v) { s.solver.flush_samples = v; },
        [](Scene& s) { return s.solver.flush_samples; });
    mark(GB);
    // Run guards (solver/src/guards.cpp, docs/verification.md "Run guards"):
    // each stops the run with exit 1 and the files marked incomplete.
    t.real("solver.guard_dissipation", "-", 0.01, 0, false, inf, true,
           "the run stops when the cumulative friction or damping dissipation falls below its "
           "running maximum by more than this factor x omega dt x (initial energy + absolute work "
           "summed per step), omega = 2 / dt_stable; checked after every step; 0 = off",
           [](Scene& s) -> double& { return s.solver.guard_dissipation; });
    mark(GB);
    t.real("solver.guard_residual", "-", 0.25, 0, false, inf, true,
           "the run stops when the energy book's absolute residual at a sensor sample exceeds this "
           "factor x omega dt x (initial energy + absolute work summed per step), omega = 2 / "
           "dt_stable; 0 = off",
           [](Scene& s) -> double& { return s.solver.guard_residual; });
    mark(GB);
    t.real("solver.guard_penetration", "-", 0.25, 0, false, 1.0 / 3.0, true,
           "the run stops when a vertex of a touching triangle lies deeper inside its partner than "
           "this fraction of the partner's altitude over its boundary edge (Munjiza's force stops "
           "pushing it out past 1/3, the centroid); checked every solver.check_interval steps; "
           "0 = off",
           [](Scene& s) -> double& { return s.solver.guard_penetration; });
    mark(GB);
    return t;
  }();
  return t;
}

const Table<BodySpec>& body_table() {
  static Table<BodySpec> t = [] {
    Table<BodySpec> t;
    t.text("name", "", "unique body name; node sets are named <name>.<set>",
           [](BodySpec& b) -> std::string& { return b.name; });
    t.choice("shape", "disk", {"disk", "rectangle"}, "body shape",
             [](BodySpec& b) -> std::string& { return b.shape; });
    t.text("material", "", "name of a [materials.NAME] table",
           [](BodySpec& b) -> std::string& { return b.material; });
    t.vec2("center", "m", {0, 0}, "disk centre",
           [](BodySpec& b) -> std::array<double, 2>& { return b.center; });
    t.real("radius", "m", 1e-3, 0, true, 10, false, "disk radius",
           [](BodySpec& b) -> double& { return b.radius; });
    t.integer(
        "triangles", "-", 24, 6, 1000000, "disk: constant-strain triangles",
        [](BodySpec& b, int64_t v) { b.triangles = int(v); },
        [](BodySpec& b) { return int64_t(b.triangles); });
    t.choice("pattern", "fan", {"fan", "ring"}, "disk: fan or ring (N = 6 k^2)",
             [](BodySpec& b) -> std::string& { return b.pattern; });
    t.choice("mass_lumping", "standard", {"standard", "inertia"},
             "standard: rho A / 3 per element vertex; inertia: keeps the body's mass and the "
             "meshed polygon's polar moment (see grains.mass_lumping)",
             [](BodySpec& b) -> std::string& { return b.mass_lumping; });
    t.real("rotation", "rad", 0, -inf, true, inf, true, "disk: rotation of the mesh pattern",
           [](BodySpec& b) -> double& { return b.rotation; });
    t.vec2("origin", "m", {0, 0}, "rectangle: lower-left corner",
           [](BodySpec& b) -> std::array<double, 2>& { return b.origin; });
    t.vec2("size", "m", {1e-2, 1e-2}, "rectangle: width and height",
           [](BodySpec& b) -> std::array<double, 2>& { return b.size; });
    t.int2("cells", {10, 10}, 1, 100000,
           "rectangle: structured cells along x and y (two triangles per cell)",
           [](BodySpec& b) -> std::array<int, 2>& { return b.cells; });
    t.vec2("velocity", "m/s", {0, 0}, "initial velocity of every node",
           [](BodySpec& b) -> std::array<double, 2>& { return b.velocity; });
    t.real("angular_velocity", "rad/s", 0, -inf, true, inf, true,
           "initial spin about the body's centroid (counter-clockwise positive)",
           [](BodySpec& b) -> double& { return b.angular_velocity; });
    t.boolean("fixed", false, "every node held still (a kinematic constraint, not stiffness)",
              [](BodySpec& b) -> bool& { return b.fixed; });
    t.choice("absorbing_edge", "none", {"none", "left", "right", "bottom", "top"},
             "rectangle: the edge that stands for more of the same material behind it "
             "(springs + Lysmer-Kuhlemeyer dashpots to a fixed anchor)",
             [](BodySpec& b) -> std::string& { return b.absorbing_edge; });
    t.real("absorbing_thickness", "m", 0, 0, false, 100, false,
           "rectangle: removed thickness H_r behind absorbing_edge (> 0 when it is set)",
           [](BodySpec& b) -> double& { return b.absorbing_thickness; });
    return t;
  }();
  return t;
}

const Table<Load>& load_table() {
  static Table<Load> t = [] {
    Table<Load> t;
    t.text("nodes", "", "node set, <body>.<set>: left, right, top, bottom, all (center for disks)",
           [](Load& l) -> std::string& { return l.nodes; });
    t.choice("type", "velocity", {"velocity", "force"},
             "prescribed velocity of each node, or a force shared equally by the set",
             [](Load& l) -> std::string& { return l.type; });
    t.vec2("value", "m/s or N/m", {0, 0},
           "velocity [m/s], or total force per unit thickness [N/m], times the time function",
           [](Load& l) -> std::array<double, 2>& { return l.value; });
    t.choice("time_function", "constant", {"constant", "ramp", "ricker", "halfsine"},
             "ramp: linear 0..1 over duration from t0; ricker: wavelet centred at t0 with "
             "period duration; halfsine: sin(pi (t-t0)/duration) on [t0, t0+duration]",
             [](Load& l) -> std::string& { return l.time_function; });
    t.real("t0", "s", 0, 0, false, inf, true, "start (ramp, halfsine) or centre (ricker)",
           [](Load& l) -> double& { return l.t0; });
    t.real("duration", "s", 0, 0, false, inf, true, "ramp time or pulse width",
           [](Load& l) -> double& { return l.duration; });
    t.flags2("components", {true, true}, "which of x and y the load sets",
             [](Load& l) -> std::array<bool, 2>& { return l.components; });
    return t;
  }();
  return t;
}

} // namespace detail

std::vector<ParamInfo> parameters() {
  using namespace detail;
  std::vector<ParamInfo> out;
  for (auto& f : scene_table().fields)
    out.push_back(f.info);
  for (auto& f : material_table().fields) {
    auto i = f.info;
    i.key = "materials.NAME." + i.key;
    i.kinds = "gouge, bodies";
    if (i.key == "materials.NAME.youngs_modulus")
      i.help += " (gouge: grain, formation_upper, formation_lower)";
    out.push_back(i);
  }
  for (auto& f : body_table().fields) {
    auto i = f.info;
    i.key = "body[]." + i.key;
    i.kinds = "bodies";
    if (i.key == "body[].name" || i.key == "body[].material") i.def = "required";
    out.push_back(i);
  }
  for (auto& f : load_table().fields) {
    auto i = f.info;
    i.key = "load[]." + i.key;
    i.kinds = "bodies";
    if (i.key == "load[].nodes") i.def = "required";
    out.push_back(i);
  }
  return out;
}

} // namespace gouge::scene
