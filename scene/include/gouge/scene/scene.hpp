// The resolved scene: every parameter of a run, in SI units, after parsing and
// validation. The declarations (name, unit, default, range, help) live in
// scene/src/schema.cpp and are the only place a parameter is defined, its
// default included: the members below carry no defaults of their own. Get a
// filled Scene from scene::load(path), scene::parse(text) or scene::defaults().
//
// Two kinds of scene share the format (docs/scene-format.md):
//   kind = "gouge"  the sheared-layer experiment of Gao et al. (2019);
//   kind = "bodies" a list of disks and rectangles with loads, for verification.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace gouge::scene {

struct Material {
  std::string name;
  double density{};        ///< rho [kg/m^3]
  double youngs_modulus{}; ///< E [Pa]
  double poisson_ratio{};  ///< nu [-], plane strain, 0 <= nu < 0.5
  double damping{};        ///< xi, fraction of critical [-]
};

/// Plane-strain elastic wave speeds of a material [m/s].
struct WaveSpeeds {
  double cp = 0; ///< P wave, sqrt((lambda + 2 mu) / rho)
  double cs = 0; ///< S wave, sqrt(mu / rho)
};

/// The wave speeds a run sees in `m`: Lame lambda = E nu / ((1 + nu)(1 - 2 nu)),
/// mu = E / (2 (1 + nu)), and rho = density * mass_scaling, because
/// run.mass_scaling multiplies every density (and so slows every wave by
/// sqrt(mass_scaling)). Pass mass_scaling = 1 for the physical speeds. A
/// non-positive rho (a material that did not pass validation) gives {0, 0}.
WaveSpeeds wave_speeds(const Material& m, double mass_scaling);

struct Roughness {
  std::string profile{}; ///< flat | sawtooth | sinusoid | self_affine
  double amplitude{};    ///< [m] half peak-to-peak (sawtooth, sinusoid) or rms (self_affine)
  double wavelength{};   ///< [m]
  double hurst{};        ///< [-]
  int64_t seed{};
};

struct Geometry {
  double layer_length{};    ///< L [m]
  double layer_thickness{}; ///< H [m]
  double block_thickness{}; ///< T [m], each block
  /// H_full [m]: the thickness each meshed block stands for; its outer edge
  /// gets the removed H_full - T as springs and dashpots (0 or T = off)
  double block_thickness_equivalent{};
  bool periodic{};
  Roughness roughness;
  double interface_size{}; ///< [m]; 0 = sensor spacing
  double farfield_size{};  ///< [m]
  double grading{};        ///< [-] size growth per distance
};

struct Grains {
  double d_small{}, d_large{}; ///< diameters [m]
  double number_ratio{};       ///< small per large [-]
  int triangles{};             ///< per disk
  std::string pattern{};       ///< fan | ring
  std::string mass_lumping{};  ///< standard | inertia
  int64_t seed{};
};

struct Contact {
  std::string law = "grain"; ///< contact law name (solver registry)
  double penalty_factor{};   ///< alpha, p = alpha E [-]
  double friction_grain{};   ///< grain-grain Coulomb mu [-]
  double friction_block{};   ///< grain-formation mu [-]
  double normal_damping{};   ///< fraction of critical [-]
  double tangential_ratio{}; ///< tangential / normal penalty [-]
  double buffer{};           ///< Verlet skin as a fraction of the smallest grain radius [-]
};

struct Drive {
  double velocity{};           ///< V0 [m/s]
  double ramp_time{};          ///< smooth start of the drive [s]; 0 = step
  double normal_stress{};      ///< N [Pa]
  double consolidation_time{}; ///< longest consolidation [s]
  double consolidation_ke{};   ///< settle when KE / (M V0^2 / 2) below this [-]
  double load_mass{};          ///< load-edge rigid mass [kg/m]; 0 = block mass
};

struct Sensors {
  int count{};
  double spacing{};                            ///< [m]
  double center{};                             ///< window centre x [m]; <0 = L/2
  std::vector<std::array<double, 2>> farfield; ///< (x, y) points [m]
};

struct Output {
  double sensor_interval{};   ///< [s]
  double frame_interval{};    ///< [s]
  double flush_interval{};    ///< wall seconds between HDF5 flushes
  long checkpoint_interval{}; ///< steps between checkpoints; 0 = at a signal and the end only
  bool face_record{};         ///< sensors.h5 /face: the block faces' forces and motion
};

struct Run {
  double duration{};     ///< shear-stage simulated time [s]
  double dt_safety{};    ///< fraction of the stable time step [-]
  double mass_scaling{}; ///< density multiplier [-]
  int threads{};         ///< 0 = all cores
};

/// Numerical controls of the solver ([solver] table; solver/README.md).
struct SolverSettings {
  double consolidation_min_fraction{};  ///< [-] of consolidation_time before the KE test may end it
  double consolidation_damping{};       ///< [1/s] mass damping in consolidation; < 0 = 50 /
                                        ///< consolidation_time
  double consolidation_local_damping{}; ///< [-] Cundall local damping in consolidation
  double shear_damping{};               ///< [1/s] mass damping in shear
  double energy_growth_factor{};        ///< [-] blow-up threshold on stored energy
  int check_interval{};                 ///< [steps] NaN / Inf scan period
  int64_t parallel_min{};               ///< [elements] smaller scenes run on one thread
  bool contact_dt_min_altitude{}; ///< time-step bound: contact stiffness from the smallest altitude
  int64_t flush_samples{};        ///< [samples] deterministic HDF5 flush period; 0 = off
  double guard_dissipation{};     ///< [-] C_d of the dissipation guard; 0 = off
  double guard_residual{};        ///< [-] C of the energy-residual guard; 0 = off
  double guard_penetration{};     ///< [-] penetration limit, fraction of an altitude; 0 = off
};

// ---- kind = "bodies" ------------------------------------------------------

struct BodySpec {
  std::string name;
  std::string shape; ///< disk | rectangle
  std::string material;
  std::array<double, 2> center{};   ///< disk centre [m]
  double radius{};                  ///< disk [m]
  int triangles{};                  ///< disk
  std::string pattern{};            ///< disk: fan | ring
  std::string mass_lumping{};       ///< standard | inertia
  double rotation{};                ///< disk pattern rotation [rad]
  std::array<double, 2> origin{};   ///< rectangle lower-left [m]
  std::array<double, 2> size{};     ///< rectangle width, height [m]
  std::array<int, 2> cells{};       ///< rectangle structured cells (nx, ny)
  std::array<double, 2> velocity{}; ///< initial [m/s]
  double angular_velocity{};        ///< initial, about the centroid [rad/s]
  bool fixed{};                     ///< all nodes held (rigid, kinematic)
  std::string absorbing_edge{};     ///< rectangle: none | left | right | bottom | top
  double absorbing_thickness{};     ///< rectangle: removed thickness H_r behind that edge [m]
};

/// A prescribed velocity or force on a named node set.
struct Load {
  std::string nodes;                ///< node set name, e.g. "plate.left"
  std::string type;                 ///< velocity | force
  std::array<double, 2> value{};    ///< [m/s] or [N/m] (total over the set)
  std::string time_function{};      ///< constant | ramp | ricker | halfsine
  double t0{};                      ///< [s] start / centre
  double duration{};                ///< [s] ramp time, pulse width
  std::array<bool, 2> components{}; ///< which of x, y are prescribed
};

struct Scene {
  std::string source; ///< file it was read from
  std::string kind = "gouge";
  std::string name;
  std::string description;
  std::array<double, 2> gravity{}; ///< [m/s^2]

  Geometry geometry;
  Grains grains;
  Material grain, upper, lower; ///< kind = gouge
  Contact contact;
  Drive drive;
  Sensors sensors;
  Output output;
  Run run;
  SolverSettings solver;

  std::map<std::string, Material> materials; ///< kind = bodies
  std::vector<BodySpec> bodies;
  std::vector<Load> loads;

  /// The resolved scene as TOML text (every key, with its value), for echo
  /// into output files.
  std::string resolved_toml;

  const Material& material(const std::string& name) const;
};

/// Reads, validates and resolves a scene file. Throws SceneError.
Scene load(const std::string& path);
/// Same, from TOML text; `origin` names the source in messages.
Scene parse(const std::string& text, const std::string& origin = "<scene>");
/// A gouge scene with every default, as an empty file would give.
Scene defaults();

/// Bad input: the message says what is wrong, where (file:line, key) and what
/// is allowed. Commands map it to exit code 2.
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

} // namespace gouge::scene
