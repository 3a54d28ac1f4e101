// Shared pieces of the verification tests: scene loading, node-set means and
// the one-line report every case prints (measured value, reference, error,
// tolerance), so that docs/verification.md can quote the output verbatim.
#pragma once

#include "gouge/mesh/build.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/solver.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace gouge::verif {

/// A scene from data/verification/, resolved.
inline scene::Scene load_scene(const std::string& name) {
  return scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/verification/" + name + ".toml");
}

/// Scene, its mesh and a solver on them, kept together: the solver holds
/// references to both, so they live on the heap and never move.
struct Case {
  scene::Scene scene;
  mesh::Built built;
  std::unique_ptr<solver::Solver> sv;
  Case(const scene::Scene& s, const solver::SolverParams& p = {})
      : scene(s), built(mesh::build_mesh(scene)) {
    scene.run.threads = 1;
    sv = std::make_unique<solver::Solver>(built.mesh, scene, p);
  }
  const std::vector<int32_t>& set(const std::string& n) const { return built.mesh.node_sets.at(n); }
};

/// Mass-weighted mean velocity of a node set [m/s].
inline void mean_velocity(const solver::Solver& s, const std::vector<int32_t>& nodes, double& vx,
                          double& vy) {
  double m = 0;
  vx = vy = 0;
  for (int32_t i : nodes) {
    m += s.model().mass[i];
    vx += s.model().mass[i] * s.state().vx[i];
    vy += s.model().mass[i] * s.state().vy[i];
  }
  vx /= m;
  vy /= m;
}

inline double set_mass(const solver::Solver& s, const std::vector<int32_t>& nodes) {
  double m = 0;
  for (int32_t i : nodes)
    m += s.model().mass[i];
  return m;
}

/// Prints "[case] what: measured M, reference R, error E (tolerance T)" and
/// returns err < tol, so that a test asserts `CHECK(report(...))` and each
/// tolerance is written once, where it is printed.
inline bool report(const std::string& tag, const std::string& what, double measured,
                   double reference, double err, double tol) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "[%s] %s: measured %.6g, reference %.6g, error %.3g %% (tolerance %.3g %%)",
                tag.c_str(), what.c_str(), measured, reference, 100 * err, 100 * tol);
  std::cout << buf << std::endl;
  return err < tol;
}

/// Prints "[case] what: measured M (reference R, deviation E %)": a figure with
/// no tolerance. reference = 0: the measured value alone.
inline void figure(const std::string& tag, const std::string& what, double measured,
                   double reference = 0) {
  char buf[512];
  if (reference == 0)
    std::snprintf(buf, sizeof buf, "[%s] %s: measured %.6g (a figure, no tolerance)", tag.c_str(),
                  what.c_str(), measured);
  else
    std::snprintf(
        buf, sizeof buf,
        "[%s] %s: measured %.6g (reference %.6g, deviation %.3g %%; a figure, no tolerance)",
        tag.c_str(), what.c_str(), measured, reference,
        100 * std::fabs(measured - reference) / std::fabs(reference));
  std::cout << buf << std::endl;
}

/// Time of the largest sample of v, refined by a parabola through it and its
/// neighbours [s] (the arrival pick of the wave cases).
inline double peak_time(const std::vector<double>& t, const std::vector<double>& v) {
  std::size_t k = 0;
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] > v[k]) k = i;
  if (k == 0 || k + 1 >= v.size()) return t[k];
  const double a = v[k - 1], b = v[k], c = v[k + 1];
  const double den = a - 2 * b + c;
  const double off = den != 0 ? 0.5 * (a - c) / den : 0;
  return t[k] + off * (t[k + 1] - t[k]);
}

/// The triangles that share mesh node `node` (e.g. a disk's centre).
inline std::vector<int32_t> elements_at(const mesh::Mesh& M, int32_t node) {
  std::vector<int32_t> els;
  for (std::size_t e = 0; e < M.num_triangles(); ++e)
    for (int k = 0; k < 3; ++k)
      if (M.tri[3 * e + k] == node) els.push_back(int32_t(e));
  return els;
}

/// Cauchy stress (xx, yy, xy) of element e at the solver's current positions,
/// without the viscous part [Pa].
inline void element_stress(const solver::Solver& sv, int32_t e, double s[3]) {
  double X[3], Y[3], V[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    X[k] = sv.state().x[sv.model().tri[3 * e + k]];
    Y[k] = sv.state().y[sv.model().tri[3 * e + k]];
  }
  solver::CstOut o;
  solver::cst_eval(X, Y, V, V, sv.model().ref[e], sv.model().emu[e], sv.model().elam[e], 0.0, o);
  for (int k = 0; k < 3; ++k)
    s[k] = o.s[k];
}

/// Least-squares slope of y against x.
inline double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = double(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

} // namespace gouge::verif
