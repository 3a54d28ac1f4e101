// Sample runs:
//   build/bench_contact_dt
// Description:
//   Measures how conservative the contact part of the dt estimate is: two
//   24-fan disks (E = 1 GPa, alpha = 100, no damping) are pressed together
//   and run at dt = f * dt_stable for increasing f; prints, for each f,
//   whether the run stayed bounded (energy within 2x of its value after the
//   first impact). Prints figures; never fails.
#include "gouge/solver/solver.hpp"

#include <cmath>
#include <cstdio>
// The in-memory fan disks of the solver tests (no files, no parser).
#include "../tests/solver/helpers.hpp"

using namespace gouge;

int main() {
  scene::Scene S = scene::defaults();
  S.kind = "bodies";
  S.bodies.clear();
  S.loads.clear();
  scene::Material m;
  m.name = "m";
  m.density = 2500;
  m.youngs_modulus = 1e9;
  m.poisson_ratio = 0.25;
  m.damping = 0;
  S.materials = {{"m", m}};
  S.contact.normal_damping = 0;
  S.contact.friction_grain = 0.3;
  const double r = 0.7e-3;
  mesh::Mesh M;
  test::add_fan(M, S, "a", 0, 0, r, 24, 0);
  test::add_fan(M, S, "b", 2 * r - 2e-6, 0.1e-3, r, 24, 0.1);
  S.bodies[0].velocity = {1.0, 0};
  S.bodies[1].velocity = {-1.0, 0};
  solver::Solver probe(M, S);
  std::printf("dt_stable = %.4g s, element-only 2/omega_e = %.4g s\n", probe.model().dt_stable,
              probe.model().dt_element);
  std::printf("%-8s %-10s %-12s %s\n", "f", "dt [s]", "E_end/E_0", "result");
  for (double f : {0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0}) {
    solver::SolverParams p;
    p.dt_override = f * probe.model().dt_stable;
    solver::Solver s(M, S, p);
    const double e0 = s.energies().kinetic;
    const double t_end = 40e-6;
    std::string res = "bounded";
    double ratio = 0;
    try {
      while (s.t() < t_end)
        s.step();
      const auto E = s.energies();
      ratio = (E.kinetic + E.elastic + E.contact) / e0;
      if (!(ratio < 2)) res = "grew";
    } catch (const solver::SolverError&) {
      res = "blew up";
    }
    std::printf("%-8.2f %-10.3g %-12.4g %s\n", f, p.dt_override, ratio, res.c_str());
  }
  return 0;
}
