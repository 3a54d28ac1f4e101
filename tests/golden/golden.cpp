// The golden configurations, their evaluation, the JSON files and the
// comparison (golden.hpp; tests/golden/README.md describes the files).
#include "golden.hpp"

#include "gouge/mesh/build.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/contact.hpp"
#include "gouge/solver/cst.hpp"
#include "gouge/solver/solver.hpp"

#include <nlohmann/json.hpp>
#include <omp.h>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace gouge::golden {
namespace {

using Json = nlohmann::ordered_json;
using solver::PairLaw;
using solver::PairOut;

// ---- tolerances: the only place they are written ------------------------------
// Law kernels are short straight-line floating point: on one toolchain they
// repeat bitwise; 1e-12 leaves room for a different libm log/sqrt while still
// catching any change of a formula or a constant. Runs are chaotic in their
// last bits, so their figures get 1e-9; their bitwise check is the checksum.
constexpr double kLawRel = 1e-12, kLawFloor = 1e-12;
constexpr double kRunRel = 1e-9, kRunFloor = 1e-9;

// ---- materials and law constants of the law cases -----------------------------
constexpr double kE = 1e9, kNu = 0.25;
constexpr double kMu = kE / (2 * (1 + kNu));                    // 4e8 Pa
constexpr double kLam = kE * kNu / ((1 + kNu) * (1 - 2 * kNu)); // 4e8 Pa
constexpr double kKs = 50;                                      // Pa s
constexpr double kP = 100 * kE;                                 // penalty, alpha = 100
constexpr PairLaw kDampLaw{kP, 0, 2e5, 0};                      // damping only
constexpr PairLaw kFricLaw{kP, 0.5 * kP, 0, 0.4};               // friction only
constexpr double kDt = 1e-8;                                    // s, pair time step

// Natural magnitudes of the law cases (1 mm elements, stresses of order mu,
// contact forces of order p times 1 mm): the floor of each unit's tolerance.
Tolerance cst_tol() {
  return {kLawRel,
          kLawFloor,
          {{"N/m", kMu * 1e-3}, {"Pa", kMu}, {"-", 1}, {"J/m", kMu * 1e-6}, {"W/m", kKs}}};
}

Tolerance pair_tol() {
  return {kLawRel,
          kLawFloor,
          {{"N/m", kP * 1e-3},
           {"J/m", kP * 1e-6},
           {"m", 1e-3},
           {"m^2", 1e-6},
           {"m/s", 1},
           {"-", 1},
           {"flag", 1}}};
}

void add(Case& c, const std::string& name, const std::string& unit, double v) {
  c.values.push_back({name, unit, v});
}

void add_forces(Case& c, const double* f, int nodes, const char* const* labels) {
  for (int k = 0; k < nodes; ++k) {
    add(c, std::string("f") + labels[k] + "x", "N/m", f[2 * k]);
    add(c, std::string("f") + labels[k] + "y", "N/m", f[2 * k + 1]);
  }
}

// ---- CST -------------------------------------------------------------------------
// A generic reference triangle (no right angle, no symmetry), 1 mm across.
const double kX[3] = {0, 1e-3, 0.3e-3}, kY[3] = {0, 0.1e-3, 0.8e-3};

// Element under the homogeneous map x = F X + (0.2 mm, -0.1 mm), velocities
// v = L x + (0.3, -0.2) m/s.
Case cst_case(const std::string& name, const std::string& what, const double F[4],
              const double L[4], double ks) {
  solver::CstRef r;
  if (!solver::cst_reference(kX, kY, r)) throw std::logic_error("golden: bad CST reference");
  double x[3], y[3], vx[3], vy[3];
  for (int k = 0; k < 3; ++k) {
    x[k] = F[0] * kX[k] + F[1] * kY[k] + 0.2e-3;
    y[k] = F[2] * kX[k] + F[3] * kY[k] - 0.1e-3;
    vx[k] = L[0] * x[k] + L[1] * y[k] + 0.3;
    vy[k] = L[2] * x[k] + L[3] * y[k] - 0.2;
  }
  solver::CstOut o;
  solver::cst_eval(x, y, vx, vy, r, kMu, kLam, ks, o);
  Case c{name, what, cst_tol(), {}, {}};
  static const char* const lab[3] = {"0", "1", "2"};
  add_forces(c, o.f, 3, lab);
  add(c, "sxx", "Pa", o.s[0]);
  add(c, "syy", "Pa", o.s[1]);
  add(c, "sxy", "Pa", o.s[2]);
  add(c, "J", "-", o.J);
  add(c, "energy", "J/m", solver::cst_energy(x, y, r, kMu, kLam));
  add(c, "visc_power", "W/m", o.visc_power);
  return c;
}

Set cst_set() {
  Set s{"cst", "neo-Hookean CST: cst_eval forces, stress, J, viscous power; cst_energy", {}};
  const double I[4] = {1, 0, 0, 1}, Z[4] = {0, 0, 0, 0};
  s.cases.push_back(cst_case("identity", "undeformed, translated", I, Z, kKs));
  const double U[4] = {1.01, 0, 0, 1};
  s.cases.push_back(cst_case("uniaxial", "1 % stretch along x", U, Z, kKs));
  const double C[4] = {0.97, 0, 0, 0.98};
  s.cases.push_back(cst_case("biaxial_compression", "3 % and 2 % compression", C, Z, kKs));
  const double Sh[4] = {1, 0.02, 0, 1};
  s.cases.push_back(cst_case("shear", "simple shear 0.02", Sh, Z, kKs));
  for (double th : {0.7, M_PI / 2, 2.5}) {
    // rotated stretch: R(th) U, stress rotates by th, energy as in "uniaxial"
    const double c = std::cos(th), sn = std::sin(th);
    const double RU[4] = {c * U[0] - sn * U[2], c * U[1] - sn * U[3], sn * U[0] + c * U[2],
                          sn * U[1] + c * U[3]};
    char nm[64];
    std::snprintf(nm, sizeof nm, "uniaxial_rotated_%.4f", th);
    s.cases.push_back(cst_case(nm, "the uniaxial stretch, then a rigid rotation", RU, Z, kKs));
  }
  const double N[4] = {1, 0.2, 0, 1e-3};
  s.cases.push_back(cst_case("near_inverted", "J = 1e-3 with shear", N, Z, kKs));
  const double Inv[4] = {1, 0, 0, -0.01};
  s.cases.push_back(cst_case("inverted", "J < 0: zero outputs, caller stops", Inv, Z, kKs));
  const double Lv[4] = {120, 300, -80, -40};
  s.cases.push_back(
      cst_case("viscous", "1 % stretch with a velocity gradient, ks = 50 Pa s", U, Lv, kKs));
  s.cases.push_back(cst_case("viscous_off", "same velocities, ks = 0", U, Lv, 0));
  return s;
}

// ---- contact geometry --------------------------------------------------------------
// Target t: a 1 mm wide triangle hanging below y = 0 (centroid at y = -0.267
// mm), counter-clockwise like every mesh triangle.
const double kTx[3] = {0, 0.5e-3, 1e-3}, kTy[3] = {0, -0.8e-3, 0};

struct Tri2 {
  double cx[3], cy[3], tx[3], ty[3];
};

// Contactor (cx, cy) against the fixed target (kTx, kTy).
Tri2 against_target(const double cx[3], const double cy[3]) {
  Tri2 g;
  for (int k = 0; k < 3; ++k) {
    g.cx[k] = cx[k];
    g.cy[k] = cy[k];
    g.tx[k] = kTx[k];
    g.ty[k] = kTy[k];
  }
  return g;
}

// Contactor c standing on its edge, that edge at y = -d (edge to edge).
Tri2 edge_edge(double d) {
  const double cx[3] = {0.1e-3, 1.1e-3, 0.6e-3}, cy[3] = {-d, -d, 0.8e-3 - d};
  return against_target(cx, cy);
}

// Contactor c standing on a vertex at (0.45 mm, -d) (vertex to edge).
Tri2 vertex_edge(double d) {
  const double cx[3] = {0.45e-3, 0.95e-3, -0.05e-3}, cy[3] = {-d, 0.8e-3 - d, 0.8e-3 - d};
  return against_target(cx, cy);
}

// Rotation by th about (0.3 mm, 0.2 mm), then a shift of (2 mm, -1 mm).
void rotate_pt(double th, double& x, double& y) {
  const double c = std::cos(th), s = std::sin(th), ox = 0.3e-3, oy = 0.2e-3;
  const double dx = x - ox, dy = y - oy;
  x = ox + c * dx - s * dy + 2e-3;
  y = oy + s * dx + c * dy - 1e-3;
}

Tri2 rotated(Tri2 g, double th) {
  for (int k = 0; k < 3; ++k) {
    rotate_pt(th, g.cx[k], g.cy[k]);
    rotate_pt(th, g.tx[k], g.ty[k]);
  }
  return g;
}

// Rotates velocity vectors (no shift).
void rotate_vec(double th, double* vx, double* vy) {
  const double c = std::cos(th), s = std::sin(th);
  for (int k = 0; k < 3; ++k) {
    const double a = vx[k], b = vy[k];
    vx[k] = c * a - s * b;
    vy[k] = s * a + c * b;
  }
}

const char* const kPairLab[6] = {"c0", "c1", "c2", "t0", "t1", "t2"};

Case contact_case(const std::string& name, const std::string& what, const Tri2& g) {
  double f[12], px = 0, py = 0;
  const bool touch = solver::potential_force(g.cx, g.cy, g.tx, g.ty, kP, f, &px, &py);
  if (!touch)
    for (double& v : f)
      v = 0;
  Case c{name, what, pair_tol(), {}, {}};
  add_forces(c, f, 6, kPairLab);
  add(c, "touching", "-", touch ? 1 : 0);
  add(c, "px", "m", touch ? px : 0);
  add(c, "py", "m", touch ? py : 0);
  add(c, "energy", "J/m", solver::potential_energy(g.cx, g.cy, g.tx, g.ty, kP));
  add(c, "overlap_area", "m^2", solver::overlap_area(g.cx, g.cy, g.tx, g.ty));
  return c;
}

Set contact_set() {
  Set s{"contact",
        "Munjiza potential contact, p = 1e11 Pa: potential_force, contact point, "
        "potential_energy, overlap_area",
        {}};
  s.cases.push_back(
      contact_case("apart", "edge 10 um above the target: no force", edge_edge(-1e-5)));
  s.cases.push_back(contact_case("edge_shallow", "edge to edge, 10 um overlap", edge_edge(1e-5)));
  s.cases.push_back(contact_case("edge_medium", "edge to edge, 0.1 mm overlap", edge_edge(1e-4)));
  s.cases.push_back(contact_case("edge_deep", "edge to edge, 0.4 mm: past the target's centroid",
                                 edge_edge(4e-4)));
  s.cases.push_back(
      contact_case("vertex_shallow", "vertex to edge, 10 um overlap", vertex_edge(1e-5)));
  s.cases.push_back(
      contact_case("vertex_deep", "vertex to edge, 0.5 mm: past the centroid", vertex_edge(5e-4)));
  for (double th : {0.4, M_PI / 2, 2.2}) {
    char nm[64];
    std::snprintf(nm, sizeof nm, "edge_medium_rotated_%.4f", th);
    s.cases.push_back(contact_case(nm, "edge_medium turned and shifted: forces rotate",
                                   rotated(edge_edge(1e-4), th)));
    std::snprintf(nm, sizeof nm, "vertex_deep_rotated_%.4f", th);
    s.cases.push_back(contact_case(nm, "vertex_deep turned and shifted: forces rotate",
                                   rotated(vertex_edge(5e-4), th)));
  }
  return s;
}

// ---- pair law: damping and friction ------------------------------------------------
void add_pair(Case& c, const std::string& pre, const PairOut& o, bool with_forces) {
  if (with_forces)
    for (int k = 0; k < 6; ++k) {
      add(c, pre + "f" + kPairLab[k] + "x", "N/m", o.f[2 * k]);
      add(c, pre + "f" + kPairLab[k] + "y", "N/m", o.f[2 * k + 1]);
    }
  add(c, pre + "fn", "N/m", o.fn);
  add(c, pre + "fd", "N/m", o.fd);
  add(c, pre + "ft", "N/m", o.ft);
  add(c, pre + "nx", "-", o.nx);
  add(c, pre + "ny", "-", o.ny);
  add(c, pre + "vn", "m/s", o.vn);
  add(c, pre + "vt", "m/s", o.vt);
  add(c, pre + "touching", "flag", o.touching ? 1 : 0);
  add(c, pre + "sliding", "flag", o.sliding ? 1 : 0);
}

// c moves rigidly at (vx, vy), t at rest, in the geometry g (already rotated by th).
PairOut pair_rigid(const Tri2& g, double th, double vx, double vy, const PairLaw& law,
                   double ft_old) {
  double cvx[3] = {vx, vx, vx}, cvy[3] = {vy, vy, vy};
  const double z[3] = {0, 0, 0};
  rotate_vec(th, cvx, cvy);
  PairOut o;
  solver::pair_eval(g.cx, g.cy, cvx, cvy, g.tx, g.ty, z, z, law, ft_old, kDt, o);
  return o;
}

Case damping_case(const std::string& name, const std::string& what, const Tri2& g, double th,
                  double vx, double vy) {
  Case c{name, what, pair_tol(), {}, {}};
  add_pair(c, "", pair_rigid(g, th, vx, vy, kDampLaw, 0), true);
  return c;
}

Set damping_set() {
  Set s{"damping", "pair_eval normal damping, cn = 2e5 Pa s, no friction", {}};
  const Tri2 m = edge_edge(1e-4), v = vertex_edge(1e-5);
  s.cases.push_back(
      damping_case("approaching", "edge_medium, c at -1 m/s normal: pushes", m, 0, 0, -1));
  s.cases.push_back(
      damping_case("separating", "edge_medium, c at +1 m/s normal: pulls", m, 0, 0, 1));
  s.cases.push_back(damping_case("oblique", "edge_medium, c at (3, -1) m/s: damping is normal only",
                                 m, 0, 3, -1));
  s.cases.push_back(damping_case("vertex_approaching",
                                 "vertex_shallow at -1 m/s: damping above the potential force", v,
                                 0, 0, -1));
  s.cases.push_back(damping_case("vertex_separating_clamped",
                                 "vertex_shallow at +1 m/s: the pull would exceed the potential "
                                 "force, fn clamps to 0",
                                 v, 0, 0, 1));
  const double th = 2.2;
  s.cases.push_back(damping_case("approaching_rotated_2.2000", "approaching, turned by 2.2 rad",
                                 rotated(m, th), th, 0, -1));
  return s;
}

// A sequence of pair_eval calls on a fixed overlap with ft carried between them;
// c moves at (m u, vn) in the unturned frame, m from the sequence below and
// u = mu fn / (kt dt) the slip rate that fills the Coulomb cap in one step:
// stick, stick, stick, slip, slip, reversal (sticks again), stick, slip the
// other way, hold.
Case friction_case(const std::string& name, const std::string& what, const Tri2& g, double th,
                   const PairLaw& law, double vn) {
  const double fn0 = pair_rigid(g, th, 0, vn, law, 0).fn;
  const double u = law.mu * fn0 / (law.kt * kDt);
  const double seq[] = {0.3, 0.3, 0.3, 0.3, 0.5, -0.5, -1.0, -1.0, 0.0};
  Case c{name, what, pair_tol(), {}, {}};
  double ft = 0;
  int i = 0;
  for (double m : seq) {
    const PairOut o = pair_rigid(g, th, m * u, vn, law, ft);
    char pre[16];
    std::snprintf(pre, sizeof pre, "s%d.", i++);
    add_pair(c, pre, o, true);
    ft = o.ft;
  }
  return c;
}

Set friction_set() {
  Set s{"friction",
        "pair_eval Coulomb friction with history: kt = 5e10 Pa, mu = 0.4, dt = 1e-8 s, "
        "ft carried from step to step",
        {}};
  s.cases.push_back(friction_case("edge_medium", "edge_medium, tangential slip sequence",
                                  edge_edge(1e-4), 0, kFricLaw, 0));
  s.cases.push_back(friction_case("vertex_shallow", "vertex_shallow, same sequence",
                                  vertex_edge(1e-5), 0, kFricLaw, 0));
  const double th = 0.4;
  s.cases.push_back(friction_case("edge_medium_rotated_0.4000", "edge_medium turned by 0.4 rad",
                                  rotated(edge_edge(1e-4), th), th, kFricLaw, 0));
  // the solver's full law: the Coulomb cap follows the damped normal force
  const PairLaw both{kFricLaw.p, kFricLaw.kt, kDampLaw.cn, kFricLaw.mu};
  s.cases.push_back(friction_case("vertex_shallow_damped",
                                  "vertex_shallow approaching at 1 m/s with cn = 2e5 Pa s: the cap "
                                  "is mu (potential + damping force)",
                                  vertex_edge(1e-5), 0, both, -1));
  return s;
}

// ---- short runs ------------------------------------------------------------------------
struct Fnv {
  uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) {
    const unsigned char* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ull;
    }
  }
  template <class T> void vec(const std::vector<T>& v) { bytes(v.data(), v.size() * sizeof(T)); }
  template <class T> void one(T v) { bytes(&v, sizeof v); }
};

struct RunSpec {
  const char* set;
  const char* scene; // path under the source tree
  long steps;
  const char* what;
};

// Steps chosen so that each run passes the contact events it is there for
// (tiny: grains settling onto the blocks; collision: the disks meet and part;
// incline: the block starts sliding) and costs at most a few seconds.
const RunSpec kRuns[] = {
    {"run_tiny", "data/scenes/tiny.toml", 2000,
     "tiny.toml, 2000 steps of consolidation: grains falling free, blocks loading"},
    {"run_tiny_contact", "data/scenes/tiny.toml", 20000,
     "tiny.toml, 20000 steps: the first grain contacts, sticking"},
    {"run_collision", "data/verification/collision.toml", -1,
     "collision.toml to its end: two fan disks meet head-on and separate"},
    {"run_incline", "data/verification/incline.toml", 3000,
     "incline.toml, 3000 steps: a block settling and sliding on a fixed base with friction"},
};

Set run_set(const RunSpec& rs, int threads) {
  scene::Scene sc = scene::load(std::string(GOUGE_SOURCE_DIR) + "/" + rs.scene);
  const mesh::Built b = mesh::build_mesh(sc);
  solver::SolverParams prm(sc);
  prm.parallel_min = 0;
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  solver::Solver sv(b.mesh, sc, prm);
  solver::RunOptions ro;
  ro.progress = false;
  ro.max_steps = rs.steps;
  solver::RunSummary sum;
  try {
    sum = sv.run(ro);
  } catch (...) {
    omp_set_num_threads(before);
    throw;
  }
  omp_set_num_threads(before);

  Fnv h;
  h.vec(sv.state().x);
  h.vec(sv.state().y);
  h.vec(sv.state().vx);
  h.vec(sv.state().vy);
  h.vec(sv.state().contacts.a);
  h.vec(sv.state().contacts.b);
  h.vec(sv.state().contacts.hist);
  h.one(sv.t());
  h.one(sv.nstep());
  h.one(sv.state().load_v);
  h.one(sv.state().book.boundary);
  h.one(sv.state().book.damping);
  h.one(sv.state().book.friction);
  char hex[32];
  std::snprintf(hex, sizeof hex, "%016" PRIx64, h.h);

  // no fixed scales: each unit's floor is the largest recorded value of that unit
  Case c;
  c.name = "final";
  c.what = rs.what;
  c.tol.rel = kRunRel;
  c.tol.floor = kRunFloor;
  c.checksum = hex;
  const solver::Energies E = sv.energies();
  long touching = 0, sliding = 0;
  double sfn = 0, sft = 0;
  for (std::size_t k = 0; k < sv.state().contacts.a.size(); ++k) {
    if (!sv.state().contacts.touch[k]) continue;
    ++touching;
    sliding += sv.state().contacts.slide[k];
    sfn += sv.state().contacts.fn[k];
    sft += std::fabs(sv.state().contacts.ft[k]);
  }
  double vmax = 0;
  for (std::size_t i = 0; i < sv.model().nn; ++i)
    vmax = std::max(vmax, std::hypot(sv.state().vx[i], sv.state().vy[i]));
  add(c, "steps", "count", double(sum.steps));
  add(c, "t", "s", sv.t());
  add(c, "dt", "s", sv.dt());
  add(c, "kinetic", "J/m", E.kinetic);
  add(c, "elastic", "J/m", E.elastic);
  add(c, "contact", "J/m", E.contact);
  add(c, "damping", "J/m", E.damping);
  add(c, "friction", "J/m", E.friction);
  add(c, "boundary_work", "J/m", E.boundary_work);
  add(c, "residual", "J/m", E.residual());
  add(c, "pairs", "count", double(sv.state().contacts.a.size()));
  add(c, "touching", "count", double(touching));
  add(c, "sliding", "count", double(sliding));
  // mobilised friction of the touching pairs, sum |ft| / sum fn
  add(c, "friction_ratio", "-", sfn > 0 ? sft / sfn : 0);
  add(c, "vmax", "m/s", vmax);
  add(c, "rebuilds", "count", double(sv.state().rebuilds));
  Set s{rs.set, std::string(rs.scene) + ": final state of a short run", {c}};
  return s;
}

// ---- JSON ----------------------------------------------------------------------------------
// Numbers are written by hand with %.17g so that every double reads back to
// the same bits, and the files diff line by line.
std::string num(double v) {
  if (!std::isfinite(v)) throw std::runtime_error("golden: non-finite value cannot be recorded");
  if (v == 0) return "0"; // -0 too: JSON readers drop the sign of an integer zero
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string quote(const std::string& s) {
  return Json(s).dump();
}

double get_num(const Json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number())
    throw std::runtime_error(where + ": \"" + key + "\" is missing or not a number");
  return j[key].get<double>();
}

std::string get_str(const Json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_string())
    throw std::runtime_error(where + ": \"" + key + "\" is missing or not a string");
  return j[key].get<std::string>();
}

} // namespace

std::vector<std::string> set_names() {
  std::vector<std::string> n = {"cst", "contact", "damping", "friction"};
  for (const RunSpec& r : kRuns)
    n.push_back(r.set);
  return n;
}

Set evaluate(const std::string& name, int threads) {
  if (name == "cst") return cst_set();
  if (name == "contact") return contact_set();
  if (name == "damping") return damping_set();
  if (name == "friction") return friction_set();
  for (const RunSpec& r : kRuns)
    if (name == r.set) return run_set(r, threads);
  throw std::invalid_argument("golden: unknown set \"" + name + "\"");
}

void write_set(const std::string& dir, const Set& s, const Provenance& p) {
  const std::string path = dir + "/" + s.name + ".json";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  std::ofstream f(path);
  if (!f) throw std::runtime_error("golden: cannot write " + path);
  f << "{\n";
  f << "  \"format\": \"gouge-golden-1\",\n";
  f << "  \"set\": " << quote(s.name) << ",\n";
  f << "  \"what\": " << quote(s.what) << ",\n";
  f << "  \"commit\": " << quote(p.commit) << ",\n";
  f << "  \"dirty\": " << (p.dirty ? "true" : "false") << ",\n";
  f << "  \"cases\": [\n";
  for (std::size_t i = 0; i < s.cases.size(); ++i) {
    const Case& c = s.cases[i];
    f << "    {\n";
    f << "      \"name\": " << quote(c.name) << ",\n";
    f << "      \"what\": " << quote(c.what) << ",\n";
    f << "      \"tolerance\": {\"rel\": " << num(c.tol.rel) << ", \"floor\": " << num(c.tol.floor);
    if (!c.tol.scale.empty()) {
      f << ", \"scale\": {";
      bool first = true;
      for (const auto& [unit, v] : c.tol.scale) {
        f << (first ? "" : ", ") << quote(unit) << ": " << num(v);
        first = false;
      }
      f << "}";
    }
    f << "},\n";
    if (!c.checksum.empty()) f << "      \"checksum\": " << quote(c.checksum) << ",\n";
    f << "      \"values\": [\n";
    for (std::size_t k = 0; k < c.values.size(); ++k) {
      const Value& v = c.values[k];
      f << "        [" << quote(v.name) << ", " << quote(v.unit) << ", " << num(v.v) << "]"
        << (k + 1 < c.values.size() ? "," : "") << "\n";
    }
    f << "      ]\n";
    f << "    }" << (i + 1 < s.cases.size() ? "," : "") << "\n";
  }
  f << "  ]\n}\n";
  if (!f) throw std::runtime_error("golden: error while writing " + path);
}

Set read_set(const std::string& dir, const std::string& name) {
  const std::string path = dir + "/" + name + ".json";
  std::ifstream f(path);
  if (!f)
    throw std::runtime_error(path +
                             ": golden file missing (regenerate with tests/golden/regen.sh)");
  Json j;
  try {
    j = Json::parse(f);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || j.value("format", "") != "gouge-golden-1")
    throw std::runtime_error(path + ": not a golden file (\"format\" must be \"gouge-golden-1\")");
  Set s;
  s.name = get_str(j, "set", path);
  if (s.name != name)
    throw std::runtime_error(path + ": holds set \"" + s.name + "\", expected \"" + name + "\"");
  s.what = get_str(j, "what", path);
  if (!j.contains("cases") || !j["cases"].is_array())
    throw std::runtime_error(path + ": \"cases\" is missing or not an array");
  for (const Json& jc : j["cases"]) {
    Case c;
    c.name = get_str(jc, "name", path + ": a case");
    const std::string where = path + ": case " + c.name;
    c.what = jc.value("what", "");
    if (!jc.contains("tolerance") || !jc["tolerance"].is_object())
      throw std::runtime_error(where + ": \"tolerance\" is missing");
    c.tol.rel = get_num(jc["tolerance"], "rel", where + ": tolerance");
    c.tol.floor = get_num(jc["tolerance"], "floor", where + ": tolerance");
    if (!(c.tol.rel >= 0) || !(c.tol.floor >= 0))
      throw std::runtime_error(where + ": tolerance must be >= 0");
    if (jc["tolerance"].contains("scale")) {
      const Json& js = jc["tolerance"]["scale"];
      if (!js.is_object()) throw std::runtime_error(where + ": tolerance.scale must be an object");
      for (auto it = js.begin(); it != js.end(); ++it) {
        if (!it.value().is_number() || !(it.value().get<double>() > 0))
          throw std::runtime_error(where + ": tolerance.scale." + it.key() +
                                   " must be a positive number");
        c.tol.scale[it.key()] = it.value().get<double>();
      }
    }
    if (jc.contains("checksum")) c.checksum = get_str(jc, "checksum", where);
    if (!jc.contains("values") || !jc["values"].is_array())
      throw std::runtime_error(where + ": \"values\" is missing or not an array");
    for (const Json& jv : jc["values"]) {
      if (!jv.is_array() || jv.size() != 3 || !jv[0].is_string() || !jv[1].is_string() ||
          !jv[2].is_number())
        throw std::runtime_error(where + ": each value must be [name, unit, number], got " +
                                 jv.dump());
      c.values.push_back({jv[0].get<std::string>(), jv[1].get<std::string>(), jv[2].get<double>()});
    }
    s.cases.push_back(c);
  }
  return s;
}

Report compare(const Set& gold, const Set& now, bool verbose) {
  Report r;
  std::map<std::string, const Case*> fresh;
  for (const Case& c : now.cases)
    fresh[c.name] = &c;
  std::map<std::string, bool> seen;
  for (const Case& g : gold.cases) {
    seen[g.name] = true;
    auto it = fresh.find(g.name);
    if (it == fresh.end()) {
      std::printf("%s/%s: FAIL, case no longer produced\n", gold.name.c_str(), g.name.c_str());
      ++r.failed_cases;
      continue;
    }
    const Case& c = *it->second;
    std::map<std::string, double> scale = g.tol.scale;
    for (const Value& v : g.values)
      if (!g.tol.scale.count(v.unit)) scale[v.unit] = std::max(scale[v.unit], std::fabs(v.v));
    std::map<std::string, const Value*> nv;
    for (const Value& v : c.values)
      nv[v.name] = &v;
    const bool sum_ok = g.checksum == c.checksum;
    int bad = 0, moved = 0;
    std::ostringstream lines;
    // the file is the record of the tolerance; a change in the code is a
    // change on purpose and goes through a regeneration like any other
    if (c.tol.rel != g.tol.rel || c.tol.floor != g.tol.floor || c.tol.scale != g.tol.scale) {
      lines << "    tolerance in the code differs from the golden file's: regenerate on purpose\n";
      ++bad;
    }
    for (const Value& v : g.values) {
      auto jt = nv.find(v.name);
      if (jt == nv.end()) {
        lines << "    " << v.name << ": missing from the new evaluation\n";
        ++bad;
        continue;
      }
      ++r.compared_values;
      const double a = jt->second->v, ref = v.v;
      if (a == ref) continue; // bitwise equal, or a zero of either sign
      ++moved;
      const double err = std::fabs(a - ref),
                   allow = g.tol.rel * std::fabs(ref) + g.tol.floor * scale[v.unit];
      const bool ok = err <= allow;
      if (!ok) ++bad;
      char buf[400];
      std::snprintf(
          buf, sizeof buf,
          "    %-24s golden %-24s now %-24s |diff| %.3g %s, rel %.3g (allowed %.3g %s) %s\n",
          v.name.c_str(), num(ref).c_str(), num(a).c_str(), err, v.unit.c_str(),
          ref != 0 ? err / std::fabs(ref) : (a != 0 ? INFINITY : 0.0), allow, v.unit.c_str(),
          ok ? "within tolerance" : "OUT OF TOLERANCE");
      lines << buf;
    }
    for (const Value& v : c.values) {
      bool in = false;
      for (const Value& w : g.values)
        if (w.name == v.name) in = true;
      if (!in) {
        lines << "    " << v.name << ": new value, not in the golden file\n";
        ++bad;
      }
    }
    if (!sum_ok)
      lines << "    checksum golden " << g.checksum << " now " << c.checksum
            << ": the final state is not bitwise the same"
            << (moved ? "; the figures above moved" : "; no recorded figure moved") << "\n";
    const bool fail = bad > 0 || !sum_ok;
    if (fail) {
      ++r.failed_cases;
      r.failed_values += bad;
    }
    if (fail || verbose || moved)
      std::printf("%s/%s: %s (%zu values, %d moved, %d out of tolerance%s)\n%s", gold.name.c_str(),
                  g.name.c_str(), fail ? "FAIL" : "ok", g.values.size(), moved, bad,
                  g.checksum.empty() ? "" : (sum_ok ? ", checksum equal" : ", checksum differs"),
                  lines.str().c_str());
  }
  for (const Case& c : now.cases)
    if (!seen.count(c.name)) {
      std::printf("%s/%s: FAIL, new case not in the golden file (regenerate on purpose)\n",
                  gold.name.c_str(), c.name.c_str());
      ++r.failed_cases;
    }
  return r;
}

} // namespace gouge::golden
