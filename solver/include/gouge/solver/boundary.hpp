// The truncated-block boundary: a viscous-spring (Kelvin-Voigt) edge that
// stands for the part of an elastic block that is not meshed.
//
// A block of thickness h_b meshed out of a full thickness H_full gets, on its
// outer edge, per node i of tributary length L_i, springs and dashpots in
// parallel against an anchor:
//   shear (along the edge)  k_t = G L_i / H_r,          c_t = rho c_s L_i,
//   normal (across it)      k_n = (lambda + 2 mu) L_i / H_r,  c_n = rho c_p L_i,
// with H_r = H_full - h_b the removed thickness and rho, c the run's (mass-
// scaled) density and wave speeds. The springs carry the removed layer's
// static compliance (H_r / G in shear, exact for a load uniform along the
// edge); the dashpots are Lysmer & Kuhlemeyer's (J. Eng. Mech. Div. ASCE 95,
// 1969) absorbing boundary, exact for plane waves at normal incidence. The
// two in parallel reflect a plane wave at normal incidence with
//   R(omega) = -1 / (1 + 2 i omega H_r / c),  |R| = 1 / sqrt(1 + (2 omega H_r / c)^2)
// (traction -(k + i omega c_d) u on the edge against the incident impedance
// rho c), so the edge absorbs above f ~ 1.6 c / H_r (|R| <= 5 %) and is the
// removed block's compliance below it. In series the dashpot would creep
// under the static stress at tau / (rho c_s), faster than the drive.
//
// Limits (docs/verification.md, "Truncated blocks"): per-node (Winkler)
// springs are exact only for the mode uniform along the edge; a removed layer
// loaded at wavenumber k is about G k coth(k H_r) stiff, not G / H_r. The
// boundary does not return the removed block's own echoes (those after
// 2 H_r / c).
//
// Anchors: the springs and dashpots act on the displacement and velocity
// relative to an anchor, so that a drive at V0 is not a drag rho c_s V0:
//   drive: the gouge scene's drive edge; moves at the drive velocity in x
//          (with its ramp), fixed in y;
//   load:  the gouge scene's load edge; fixed in x, tied in y to the rigid
//          load body that carries N L;
//   ground: fixed (bodies scenes).
//
// Time stepping: the springs are explicit (force at t, like the elements) and
// add k / m to the node's squared frequency in the time-step bound; the
// dashpots are centred, c (v(t - dt/2) + v(t + dt/2)) / 2, solved per node
// (and, at the load edge, together with the load body), so they are stable
// for any c and their dissipation is exact in the leapfrog energy identity.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gouge::mesh {
struct Mesh;
}
namespace gouge::scene {
struct Scene;
}

namespace gouge::solver {

struct Model;
struct State;
struct EnergyAccumulators;

/// What an absorbing edge's anchor follows.
enum class Anchor : uint8_t { ground = 0, drive = 1, load = 2 };

/// One truncated edge: its nodes (masters, ascending) and their constants.
struct AbsorbingEdge {
  std::string name; ///< node set it came from, for messages
  Anchor anchor = Anchor::ground;
  bool normal_is_y = true;        ///< edge along x (top/bottom) or along y (left/right)
  double removed = 0;             ///< H_r [m]
  double length = 0;              ///< sum of the tributary lengths [m]
  double G = 0, M = 0;            ///< shear and P-wave (lambda + 2 mu) moduli [Pa]
  double rho = 0, cs = 0, cp = 0; ///< run density [kg/m^3] and wave speeds [m/s]
  std::vector<int32_t> nodes;     ///< masters of the edge's nodes, ascending
  std::vector<double> len;        ///< tributary length L_i [m]
  std::vector<double> kx, ky;     ///< springs [N/m per m]
  std::vector<double> cx, cy;     ///< dashpots [N s/m per m]
};

/// The Model side: every truncated edge of a scene (empty: none).
struct AbsorbingBoundary {
  std::vector<AbsorbingEdge> edges;
  double omega2 = 0; ///< max k / m over the edge nodes [1/s^2] (time-step bound)
  bool on() const { return !edges.empty(); }
};

/// The State side: the anchors' displacements and the radiated energy.
struct AbsorbingState {
  double drive_x = 0;  ///< drive anchor's x displacement from t = 0 [m]
  double load_y = 0;   ///< load anchor's (the load body's) y displacement from t = 0 [m]
  double radiated = 0; ///< energy the dashpots have taken out since the book began [J/m]
};

/// Builds the truncated edges of scene `s` on mesh `m` into `M.absorbing`,
/// marks their nodes with fix bit 8 and fills `M.absorbing.omega2`. Needs
/// M's masses, periodic slaves and (gouge) drive/load node lists. Throws
/// std::invalid_argument naming the key when the scene asks for something
/// the mesh cannot give (a node already held, an empty set).
void build_absorbing(const mesh::Mesh& m, const scene::Scene& s, Model& M);

/// Advances every edge node's velocity (and the gouge load body's) from
/// t - dt/2 to t + dt/2 with the centred dashpots, and the anchors from t to
/// t + dt; adds the anchors' and the load's work, the damping and the
/// radiated energy to the book. Returns the largest speed it set (the Verlet
/// skin's bound). `cm`, `al`: the mass-proportional and local damping now.
double advance_absorbing(const Model& M, State& S, EnergyAccumulators& B, double cm, double al);

/// Energy stored in the edges' springs at the current state [J/m].
double absorbing_energy(const Model& M, const State& S);

/// Plane-wave reflection coefficient |R| of a Kelvin-Voigt edge at normal
/// incidence: 1 / sqrt(1 + (2 omega H_r / c)^2).
double absorbing_reflection(double omega, double removed, double c);

} // namespace gouge::solver
