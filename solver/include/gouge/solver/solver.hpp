// The FDEM solver: deformable CST bodies, Munjiza potential contact with
// friction, kinematic boundary conditions, explicit leapfrog (Munjiza 2004).
//
// One Solver owns the whole state in plain arrays (checkpointable) and walks
// them in fixed-order, thread-count-independent loops: every reduction is a
// per-element / per-pair value gathered in index order, or a sum over fixed
// blocks, so runs are bitwise identical at any OpenMP thread count.
#pragma once

#include "gouge/mesh/mesh.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/contact.hpp"
#include "gouge/solver/cst.hpp"

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace gouge::solver {

/// The solver's numerical controls. They are declared once, in the scene
/// schema's [solver] table (scene/src/schema.cpp, docs/scene-format.md); this
/// struct only carries them, plus one knob for tests.
struct SolverParams {
  SolverParams();                               ///< the declared defaults
  explicit SolverParams(const scene::Scene& s); ///< the scene's [solver] table
  double consolidation_min_fraction; ///< [-] of drive.consolidation_time before KE may end it
  double energy_growth_factor;       ///< [-] mech. energy above factor x (E0 + |work|) is a blow-up
  int check_interval;                ///< [steps] NaN / Inf scan period
  /// Mass-proportional damping rate during consolidation [1/s]; < 0 picks
  /// 50 / drive.consolidation_time, so that even a free rattler's kinetic
  /// energy falls by e^-100 before the cap.
  double consolidation_damping;
  /// Cundall's local (non-viscous) damping during consolidation [-].
  double consolidation_local_damping;
  double shear_damping; ///< mass damping during shear [1/s]
  long parallel_min;    ///< scenes with fewer elements run on one thread
  /// Length in the contact frequency (2/h) sqrt(alpha E / rho): false = the
  /// element's altitude over its boundary edge(s), true = its smallest altitude.
  bool contact_dt_min_altitude;
  long flush_samples;     ///< HDF5 flush every this many sensor samples (0 = off)
  double dt_override = 0; ///< [s] > 0 replaces the estimate (tests only)
  /// Undriven scenes (kind "bodies" without loads and gravity: nothing does
  /// work, so the stored energy can only fall) use min(energy_growth_factor,
  /// this) for the energy-growth blow-up check. Not a scene key.
  double undriven_growth_factor = 1.5;
  /// A pair of triangles overlapping at t = 0 by more than this fraction of the
  /// smaller one's area is refused (std::invalid_argument). Not a scene key.
  double max_initial_overlap = 1e-3;
};

/// A failed run: the message names the element or node, the time and a cause.
struct SolverError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Energy book [J/m]. boundary_work is the work of all constraints and
/// external forces from t = 0; the dissipated terms are cumulative.
struct Energies {
  double kinetic = 0, elastic = 0, contact = 0, boundary_work = 0, damping = 0, friction = 0;
  double initial = 0; ///< mechanical energy at t = 0 (initial velocities)
  /// initial + work - (stored + dissipated); 0 for an exact balance.
  double residual() const {
    return initial + boundary_work - (kinetic + elastic + contact + damping + friction);
  }
};

struct RunOptions {
  std::string out_dir;        ///< where sensors.h5 / frames.h5 go; empty = no files
  long max_steps = -1;        ///< stop after this many steps (-1 = no limit)
  double until = -1;          ///< stop at this simulated time [s] (-1 = scene end)
  bool progress = true;       ///< progress bar on stderr
  bool stop_at_shear = false; ///< return as soon as consolidation has settled (benchmarks)
  /// Called after every sensor sample (tests, front-end hooks); may raise signals.
  std::function<void(const class Solver&)> on_sample;
};

struct Timings {
  double elements = 0, detection = 0, contact = 0, update = 0, io = 0;
};

struct RunSummary {
  long steps = 0;
  double t_end = 0, t_shear_start = -1, wall_s = 0;
  Energies energy;
  Timings time;
  double mean_pairs = 0, mean_touching = 0; ///< candidate / touching pairs per step
  long rebuilds = 0;
};

class Solver {
public:
  /// With the scene's [solver] settings.
  Solver(const mesh::Mesh& m, const scene::Scene& s);
  Solver(const mesh::Mesh& m, const scene::Scene& s, const SolverParams& p);

  // ---- one step and its parts -------------------------------------------
  void step();    ///< one leapfrog step: forces() then advance()
  void forces();  ///< contact + element forces at the current state into fx, fy
  void advance(); ///< velocities to t+dt/2, positions to t+dt, constraints
  RunSummary run(const RunOptions& o);
  Energies energies() const; ///< the book at the current state
  void set_stage(int stage); ///< 0 consolidation (V0 = 0), 1 shear

  // ---- time step ----------------------------------------------------------
  double dt = 0;         ///< [s] in use
  double dt_stable = 0;  ///< [s] estimate before the safety factor
  double dt_element = 0; ///< [s] elements alone (no contact, no damping)
  int32_t dt_critical_element = -1;

  // ---- state (plain arrays, SI) ------------------------------------------
  std::vector<double> x, y, vx, vy;   ///< nodes: position at t, velocity at t - dt/2
  std::vector<double> fx, fy;         ///< last total nodal force [N/m]
  std::vector<double> mass;           ///< lumped [kg/m] (0 on periodic slaves)
  std::vector<double> fext_x, fext_y; ///< external nodal force this step [N/m]
  double t = 0;
  long nstep = 0;
  int stage = 0;
  double load_v = 0;        ///< load-edge rigid velocity [m/s]
  double mass_damping = 0;  ///< mass-proportional damping rate now [1/s]
  double local_damping = 0; ///< local damping alpha now [-]
  double drive_v = 0;       ///< drive-edge velocity now [m/s]
  double shear_t0 = -1;     ///< time the shear stage began [s]

  // contact list: sorted by (a, b); ft is the friction history
  std::vector<int32_t> pa, pb;
  std::vector<double> pshift, pft, pfn, pnx, pny;
  std::vector<uint8_t> ptouch, pslide;
  std::vector<PairLaw> plaw;
  std::vector<double> pforce; ///< 12 per pair (c nodes then t nodes)
  long rebuilds = 0;

  // ---- model (static) -----------------------------------------------------
  const mesh::Mesh& mesh;
  const scene::Scene& scene;
  SolverParams prm;
  std::size_t nn = 0, ne = 0;
  std::vector<int32_t> tri;
  std::vector<CstRef> ref;
  std::vector<double> emu, elam, eks, erho, eE, exi, eh,
      hbnd;                         ///< hbnd: altitude over the boundary edge
  std::vector<int32_t> group;       ///< contact group (same group never touches)
  std::vector<uint8_t> side;        ///< 0 grain, 1 upper block, 2 lower block, 3 other
  std::vector<int32_t> celems;      ///< contact-capable elements, ascending
  std::vector<int32_t> slave_of;    ///< periodic: master node of a slave, else -1
  std::vector<uint8_t> fix;         ///< bit 1: vx prescribed, bit 2: vy prescribed
  std::vector<double> pvx, pvy;     ///< prescribed velocities
  std::vector<int32_t> constrained; ///< nodes with any fix bit, ascending
  std::vector<int32_t> load_nodes, drive_nodes, sens_top, sens_bot, farfield;
  double load_mass_extra = 0, load_force = 0, period = 0, skin = 0;
  bool gouge_kind = true, has_gravity = false;

  // energy accumulators
  double acc_boundary = 0, acc_boundary_abs = 0, acc_damp = 0, acc_fric = 0, e0 = 0, e_scale = 0;
  double e_contact0 = 0; ///< contact potential energy of initial overlaps (part of e0) [J/m]
  Timings timing;

  /// Bytes of the private arrays (for the memory figure).
  std::size_t private_bytes() const;

private:
  std::vector<int32_t> nadj_start, nadj; // node -> 3e+local
  std::vector<int32_t> cadj_start, cadj; // element -> 2k+side for the pair list
  std::vector<double> ef;                // 6 per element
  std::vector<double> pfd, pvn, pvt, pds,
      pw;                  // per pair: damping force, velocities, spring-energy change, weights
  std::vector<double> esv; // viscous stress per element (3)
  bool any_viscous = false;
  std::vector<double> scratch[10]; // per-block partial sums (fixed blocks)
  std::vector<int32_t> part_bad;
  void dissipation_work();
  std::vector<double> load_set_f; // per load (bodies): per-node force share
  BroadPhase bp;
  double disp_acc = 1e300;
  void build(const SolverParams& p);
  void rebuild_contacts();
  void apply_loads();
  [[noreturn]] void fail_element(int32_t e, const std::string& what) const;
  [[noreturn]] void fail_node(int32_t n, const std::string& what) const;
  std::string cause() const;
};

/// Material of a mesh body under a scene (gouge: grain/upper/lower; bodies: materials map).
const scene::Material& body_material(const scene::Scene& s, const mesh::Body& b);

/// Time function value (constant | ramp | ricker | halfsine) at t, for a load.
double time_function(const scene::Load& l, double t);

} // namespace gouge::solver
