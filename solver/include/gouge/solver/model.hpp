// The Model: a scene and its mesh resolved once, before the first step.
//
// Everything the step needs that does not change in time lives here, as
// enums, numbers and flat index arrays; no scene string is read after set-up
// (the body roles, load kinds and time functions are decided here). The
// numbering is the mesh's: node i, element e and body b are global ids, and
// every reduction, output and checkpoint walks them in that order (see
// State for the contacts' order).
#pragma once

#include "gouge/mesh/mesh.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/boundary.hpp"
#include "gouge/solver/cst.hpp"
#include "gouge/solver/guards.hpp"
#include "gouge/solver/laws/element_neo_hookean.hpp"
#include "gouge/solver/timestep.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace gouge::solver {

/// The solver's numerical controls. They are declared once, in the scene
/// schema's [solver] table (scene/src/schema.cpp, docs/scene-format.md); this
/// struct only carries them, plus knobs for tests.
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
  GuardParams guards;     ///< the run guards' settings (solver.guard_*, guards.hpp)
  /// Undriven scenes (kind "bodies" without loads and gravity: nothing does
  /// work, so the stored energy can only fall) use min(energy_growth_factor,
  /// this) for the energy-growth blow-up check. Not a scene key.
  double undriven_growth_factor = 1.5;
  /// A pair of triangles overlapping at t = 0 by more than this fraction of the
  /// smaller one's area is refused (std::invalid_argument). Not a scene key.
  double max_initial_overlap = 1e-3;
};

/// The element law: one for now (laws/element_neo_hookean.hpp), named so
/// that the outputs and a second law have a place to go.
using ElementLaw = laws::NeoHookeanKelvinVoigt;

/// What an element belongs to, decided once from the mesh's bodies.
enum class Role : uint8_t {
  grain = 0,       ///< a gouge particle
  upper_block = 1, ///< the upper formation block (load edge)
  lower_block = 2, ///< the lower formation block (drive edge)
  other = 3,       ///< a body of a verification scene
};

/// Role of a mesh body under a scene kind (the only place block names are read).
Role body_role(const mesh::Body& b, bool gouge_kind);

/// Time functions of a load (scene key loads.time_function).
enum class TimeFn : uint8_t { constant, ramp, ricker, halfsine };

/// A resolved load of a "bodies" scene.
struct LoadSpec {
  bool velocity = true;             ///< true: prescribed velocity; false: force
  TimeFn fn = TimeFn::constant;     ///< scaling g(t) of `value`
  double t0 = 0, duration = 0;      ///< [s]
  std::array<double, 2> value{};    ///< [m/s] or [N/m] total over the set
  std::array<bool, 2> components{}; ///< which of x, y it acts on
  std::vector<int32_t> nodes;       ///< velocity: masters of the set; force: its non-slaves
};

/// g(t) of a time function (constant | ramp | ricker | halfsine).
double time_value(TimeFn fn, double t0, double duration, double t);

/// The [contact] table, resolved.
struct ContactSettings {
  std::string law;         ///< contact law name (registry, contact_law.hpp)
  double penalty_factor;   ///< alpha [-], p = alpha min(E_a, E_b)
  double tangential_ratio; ///< k_t / p [-]
  double normal_damping;   ///< fraction of critical [-]
  double friction_grain;   ///< grain-grain Coulomb mu [-]
  double friction_block;   ///< grain-formation Coulomb mu [-]
};

struct Model {
  // ---- identity --------------------------------------------------------
  bool gouge_kind = true; ///< scene kind "gouge" (else "bodies")
  std::string scene_toml; ///< the resolved scene, echoed into the outputs
  SolverParams prm;
  ContactSettings contact;

  // ---- sizes and topology (global ids = mesh order) ----------------------
  std::size_t nn = 0, ne = 0;
  std::vector<int32_t> tri;            ///< 3 nodes per element, CCW
  std::vector<double> x0, y0;          ///< reference coordinates [m]
  std::vector<int32_t> body, particle; ///< per element (mesh::Mesh)
  std::vector<std::string> body_names; ///< per body, for messages
  std::vector<Role> body_roles;        ///< per body
  /// Per body: whether its masses keep the polar moment.
  std::vector<uint8_t> body_inertia_lumped;
  /// Contact parts: each particle (grain) is a part, and so is each body not
  /// split into particles; a grain contact joins two parts. Per element its
  /// part (dense, in order of first element); per part its body, its particle
  /// (-1 for a whole body) and its mass [kg/m] (infinite for a fixed body: what
  /// a contact's reduced mass sees).
  std::vector<int32_t> part;
  std::vector<int32_t> part_body, part_particle;
  std::vector<double> part_mass;
  std::vector<int32_t> nadj_start, nadj; ///< node -> 3e + local, ascending
  std::vector<int32_t> slave_of;         ///< periodic: a slave's master, else -1
  double period = 0;                     ///< periodic cell length [m], 0 = none

  // ---- elements --------------------------------------------------------
  std::vector<CstRef> ref;
  /// Lame constants, viscosity, density (with mass scaling), Young's
  /// modulus, damping fraction, smallest altitude, altitude over the
  /// boundary edge (0 inside) [SI].
  std::vector<double> emu, elam, eks, erho, eE, exi, eh, hbnd;
  std::vector<int32_t> group;  ///< contact group (same group never touches)
  std::vector<Role> role;      ///< per element
  std::vector<int32_t> celems; ///< contact-capable elements, ascending
  bool any_viscous = false;
  double e_scale = 0; ///< sum E A [J/m], the scale of the energy checks

  // ---- nodes -------------------------------------------------------------
  std::vector<double> mass; ///< lumped [kg/m] (0 on periodic slaves)
  /// Per node: mass over the standard rho A / 3 lumping (1 unless the body's
  /// mass_lumping is "inertia").
  std::vector<double> lump_scale;
  /// Per node: on a body's boundary (an edge of one triangle), by master id.
  std::vector<uint8_t> bnode;
  /// bit 1: vx prescribed, 2: vy, 4: vy is the load body, 8: on an absorbing
  /// edge (advanced by advance_absorbing, boundary.hpp)
  std::vector<uint8_t> fix;
  std::vector<int32_t> constrained; ///< nodes with any fix bit, ascending
  double skin = 0;                  ///< Verlet skin [m]
  double gx = 0, gy = 0;            ///< gravity [m/s^2]

  // ---- gouge scenes ----------------------------------------------------
  std::vector<int32_t> load_nodes, drive_nodes, sens_top, sens_bot, farfield;
  double load_mass_extra = 0; ///< rigid load-body mass [kg/m]
  double load_force = 0;      ///< N L [N/m]
  double drive_velocity = 0, ramp_time = 0, consolidation_time = 0, consolidation_ke = 0;
  double normal_stress = 0, layer_length = 0, layer_thickness = 0;

  /// Truncated-block (viscous-spring) edges; empty unless the scene asks
  /// (geometry.block_thickness_equivalent, body[].absorbing_edge).
  AbsorbingBoundary absorbing;

  // ---- bodies scenes -----------------------------------------------------
  std::vector<LoadSpec> loads;
  bool any_force_load = false;

  // ---- run control -------------------------------------------------------
  double duration = 0; ///< run.duration [s]
  double sensor_interval = 0, frame_interval = 0, flush_interval = 0;
  bool face_record = true; ///< write sensors.h5 /face (output.face_record)

  // ---- time step (static: computed once) -------------------------------------
  double dt = 0;         ///< [s] in use
  double dt_stable = 0;  ///< [s] estimate before the safety factor
  double dt_element = 0; ///< [s] elements alone (no contact, no damping)
  /// [s] dt_stable with every body lumped the standard way (= dt_stable
  /// unless some body keeps its polar moment), for gouge check's report.
  double dt_stable_standard = 0;
  /// The bound and its parts (timestep.hpp), for gouge check's report.
  TimeStepBound dt_bound;

  /// Resolves `s` on `m`. Throws std::runtime_error (std::invalid_argument
  /// for a scene that cannot run) naming what is wrong.
  Model(const mesh::Mesh& m, const scene::Scene& s, const SolverParams& p);
  Model() = default;
};

/// Material of a mesh body under a scene (gouge: grain/upper/lower; bodies: materials map).
const scene::Material& body_material(const scene::Scene& s, const mesh::Body& b);

} // namespace gouge::solver
