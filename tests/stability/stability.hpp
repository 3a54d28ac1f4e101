// Shared pieces of the stability suite: a stepping loop that records the
// energy error (kinetic energy time-centred) and catches the solver's errors.
#pragma once

#include "solver/helpers.hpp"

#include "gouge/solver/solver.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace gouge::stab {

struct Outcome {
  bool error = false; ///< the solver stopped with SolverError
  std::string msg;    ///< its message
  long steps = 0;     ///< steps done
  double de_max = 0;  ///< max |E - E_ref| / E_ref at the samples, E = K + U + C, K centred
  double de_end = 0;  ///< the same at the last sample (signed)
  double e_ref = 0;   ///< the reference: initial energy + boundary work
};

/// Steps sv `n` times; every `every` steps it takes one more step to centre the
/// kinetic energy on the potentials' time t: K(t) = 1/2 sum m v(t - dt/2) .
/// v(t + dt/2), the product form, which for a linear system makes K + U the
/// exact invariant of the leapfrog scheme (the mean of the two half-step
/// kinetic energies is not, and swings by several times E near the stability
/// limit). It compares K + U + C with the initial energy plus the boundary
/// work minus the dissipated energy. Catches SolverError.
inline Outcome drive(solver::Solver& sv, long n, long every) {
  Outcome o;
  o.e_ref = sv.energies().initial;
  try {
    long prev_i = -10;
    double u_prev = 0, ref_prev = 0;
    std::vector<double> vx_prev, vy_prev;
    for (long i = 1; i <= n; ++i) {
      sv.step();
      ++o.steps;
      const bool need = every == 1 || i % every == 0 || (i + 1) % every == 0 || i >= n - 1;
      if (!need) continue;
      const auto E = sv.energies();
      if (prev_i == i - 1) {
        double kc = 0;
        for (std::size_t q = 0; q < sv.model().nn; ++q)
          kc += 0.5 * sv.model().mass[q] *
                (vx_prev[q] * sv.state().vx[q] + vy_prev[q] * sv.state().vy[q]);
        const double tot = kc + u_prev;
        const double d = (tot - ref_prev) / std::max(std::fabs(ref_prev), 1e-300);
        if (!std::isfinite(d)) {
          o.de_max = o.de_end = INFINITY;
        } else {
          o.de_max = std::max(o.de_max, std::fabs(d));
          o.de_end = d;
        }
      }
      prev_i = i;
      vx_prev = sv.state().vx;
      vy_prev = sv.state().vy;
      u_prev = E.elastic + E.contact;
      ref_prev = E.initial + E.boundary_work - E.damping - E.friction;
    }
  } catch (const solver::SolverError& e) {
    o.error = true;
    o.msg = e.what();
  }
  return o;
}

} // namespace gouge::stab
