// Verification case 2: Brazilian disk (data/verification/brazilian.toml).
// Reference: centre stresses sigma_xx = 2P/(pi D), sigma_yy = -6P/(pi D)
// (Timoshenko & Goodier, Theory of Elasticity, 1970, the disk under diametral
// compression). The centre stress of a mesh is the area-weighted mean of
// the element stresses of the triangles touching the centre node: for a ring
// mesh these are the 6 innermost triangles, for a fan all of its wedges.
#include "verif.hpp"

#include <catch2/catch.hpp>

using namespace gouge;

namespace {

struct CentreStress {
  double sxx = 0, syy = 0;
  std::size_t triangles = 0;
  double sxx_ref = 0, syy_ref = 0;
  double sxx_max = -1e300, syy_min = 1e300; ///< extremes over the centre triangles, final state
};

CentreStress run_disk(int triangles, const std::string& pattern) {
  scene::Scene s = verif::load_scene("brazilian");
  auto& d = s.bodies.at(0);
  d.triangles = triangles;
  d.pattern = pattern;
  solver::SolverParams p;
  p.consolidation_damping = 4e4; // mass-proportional damping [1/s] (see the scene header)
  verif::Case C(s, p);
  auto& sv = *C.sv;
  const auto& M = C.built.mesh;
  const int32_t c = C.set("disk.center").at(0);
  const std::vector<int32_t> els = verif::elements_at(M, c);
  CentreStress out;
  out.triangles = M.num_triangles();
  const double P = std::fabs(s.loads.at(0).value[1]), D = 2 * d.radius;
  out.sxx_ref = 2 * P / (M_PI * D);
  out.syy_ref = -6 * P / (M_PI * D);
  const double t_avg = s.run.duration - 1e-3;
  double wsum = 0;
  while (sv.t() < s.run.duration) {
    sv.step();
    if (sv.t() < t_avg) continue;
    double a = 0, sxx = 0, syy = 0;
    const bool last = sv.t() >= s.run.duration;
    for (int32_t e : els) {
      double st[3];
      verif::element_stress(sv, e, st);
      sxx += sv.model().ref[e].area * st[0];
      syy += sv.model().ref[e].area * st[1];
      a += sv.model().ref[e].area;
      if (last) {
        out.sxx_max = std::max(out.sxx_max, st[0]);
        out.syy_min = std::min(out.syy_min, st[1]);
      }
    }
    out.sxx += sxx / a;
    out.syy += syy / a;
    wsum += 1;
  }
  out.sxx /= wsum;
  out.syy /= wsum;
  return out;
}

} // namespace

TEST_CASE("Brazilian disk: ring-mesh centre stresses converge to 2P/(pi D) and -6P/(pi D)",
          "[verification][brazilian]") {
  const double tol = 0.05;
  std::vector<double> ex, ey, ln;
  for (int k : {4, 8, 12, 16}) {
    const CentreStress r = run_disk(6 * k * k, "ring");
    const double e_x = std::fabs(r.sxx - r.sxx_ref) / std::fabs(r.sxx_ref);
    const double e_y = std::fabs(r.syy - r.syy_ref) / std::fabs(r.syy_ref);
    const std::string tag = "brazilian ring " + std::to_string(r.triangles);
    verif::report(tag, "centre sigma_xx [Pa]", r.sxx, r.sxx_ref, e_x, tol);
    verif::report(tag, "centre sigma_yy [Pa]", r.syy, r.syy_ref, e_y, tol);
    ex.push_back(e_x);
    ey.push_back(e_y);
    ln.push_back(std::log(double(r.triangles)));
    if (r.triangles >= 300) {
      CHECK(e_x < tol);
      CHECK(e_y < tol);
    }
  }
  std::vector<double> lex, ley;
  for (std::size_t i = 0; i < ex.size(); ++i) {
    lex.push_back(std::log(ex[i]));
    ley.push_back(std::log(ey[i]));
  }
  std::cout << "[brazilian] fitted slope of log error vs log triangles: sigma_xx "
            << verif::slope(ln, lex) << ", sigma_yy " << verif::slope(ln, ley) << std::endl;
}

TEST_CASE("Brazilian disk: the 24-triangle fan's centre stress, a measured figure",
          "[verification][brazilian]") {
  // Not a tolerance: every wedge of a fan touches the centre, so its centre
  // stress is an average over the whole disk (docs/verification.md, "Brazilian disk"). This case
  // only prints the figure, and checks that the run produced a finite, loaded state.
  for (int n : {24, 96}) {
    const CentreStress r = run_disk(n, "fan");
    const std::string tag = "brazilian fan " + std::to_string(n);
    verif::figure(tag, "area-mean sigma_xx of the wedges [Pa]", r.sxx, r.sxx_ref);
    verif::figure(tag, "area-mean sigma_yy of the wedges [Pa]", r.syy, r.syy_ref);
    verif::figure(tag, "largest wedge sigma_xx [Pa]", r.sxx_max, r.sxx_ref);
    verif::figure(tag, "most compressive wedge sigma_yy [Pa]", r.syy_min, r.syy_ref);
    CHECK(std::isfinite(r.sxx));
    CHECK(r.syy < 0);
  }
}
