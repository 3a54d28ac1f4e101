// The block's numerical Green's function by one impulse run per receiver
// component (green.hpp has the method and what it neglects).
#include "gouge/solver/green.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace gouge::solver {

LinearBlock linear_block(const Model& M, Role role, const std::vector<int32_t>& face) {
  if (role != Role::upper_block && role != Role::lower_block)
    throw std::invalid_argument("linear_block: the role must be the upper or the lower block");
  LinearBlock B;
  B.role = role;
  B.dt = M.dt;
  B.cm = M.prm.shear_damping;
  B.local.assign(M.nn, -1);
  auto master = [&](int32_t i) { return M.slave_of[i] >= 0 ? M.slave_of[i] : i; };
  for (std::size_t e = 0; e < M.ne; ++e) {
    if (M.role[e] != role) continue;
    for (int q = 0; q < 3; ++q) {
      const int32_t m = master(M.tri[3 * e + q]);
      if (B.local[m] < 0) {
        B.local[m] = int32_t(B.node.size());
        B.node.push_back(m);
      }
    }
  }
  if (B.node.empty())
    throw std::invalid_argument(std::string("linear_block: the mesh has no ") +
                                (role == Role::upper_block ? "upper" : "lower") +
                                " block elements");
  for (std::size_t i = 0; i < M.nn; ++i)
    if (M.slave_of[i] >= 0 && B.local[M.slave_of[i]] >= 0) B.local[i] = B.local[M.slave_of[i]];
  for (std::size_t e = 0; e < M.ne; ++e) {
    if (M.role[e] != role) continue;
    const double* d = M.ref[e].dinv;
    // dN1/dX = row 0 of Dm^-1, dN2/dX = row 1, dN0 = -(dN1 + dN2).
    const double g[6] = {-(d[0] + d[2]), -(d[1] + d[3]), d[0], d[1], d[2], d[3]};
    for (int q = 0; q < 3; ++q)
      B.etri.push_back(B.local[M.tri[3 * e + q]]);
    B.egrad.insert(B.egrad.end(), g, g + 6);
    B.earea.push_back(M.ref[e].area);
    B.emu.push_back(M.emu[e]);
    B.elam.push_back(M.elam[e]);
    B.eks.push_back(M.eks[e]);
  }
  const std::size_t n = B.node.size();
  B.mass.resize(n);
  B.held.assign(n, 0);
  B.kx.assign(n, 0);
  B.ky.assign(n, 0);
  B.cx.assign(n, 0);
  B.cy.assign(n, 0);
  B.anchor_dir.assign(n, -1);
  for (std::size_t l = 0; l < n; ++l) {
    const int32_t i = B.node[l];
    B.mass[l] = M.mass[i];
    const uint8_t f = M.fix[i];
    if (f & 1) B.held[l] |= 1;
    if (f & (2 | 4)) B.held[l] |= 2; // the load body's shared vy: held for the perturbation
  }
  for (const AbsorbingEdge& e : M.absorbing.edges)
    for (std::size_t q = 0; q < e.nodes.size(); ++q) {
      const int32_t l = B.local[e.nodes[q]];
      if (l < 0) continue;
      B.has_absorbing = true;
      B.kx[l] = e.kx[q];
      B.ky[l] = e.ky[q];
      B.cx[l] = e.cx[q];
      B.cy[l] = e.cy[q];
      B.anchor_dir[l] = e.anchor == Anchor::drive ? 0 : e.anchor == Anchor::load ? 1 : -1;
    }
  for (int32_t g : face) {
    if (g < 0 || std::size_t(g) >= M.nn || B.local[g] < 0)
      throw std::invalid_argument("linear_block: face node " + std::to_string(g) +
                                  " is not a node of the block");
    B.face.push_back(B.local[g]);
  }
  return B;
}

LinearState linear_state(const LinearBlock& B) {
  const std::size_t n = B.node.size();
  LinearState s;
  s.ux.assign(n, 0);
  s.uy.assign(n, 0);
  s.vx.assign(n, 0);
  s.vy.assign(n, 0);
  s.fx.assign(n, 0);
  s.fy.assign(n, 0);
  return s;
}

void linear_step(const LinearBlock& B, LinearState& s, const double* fext,
                 const std::vector<uint8_t>& clamp, const double* vclamp) {
  const std::size_t n = B.node.size(), ne = B.earea.size();
  std::fill(s.fx.begin(), s.fx.end(), 0.0);
  std::fill(s.fy.begin(), s.fy.end(), 0.0);
  // Internal force -A sigma grad N_k, sigma = lambda tr(eps) I + 2 mu eps +
  // k_s sym(grad v) (viscous part at t - dt/2, as the solver's elements).
  for (std::size_t e = 0; e < ne; ++e) {
    const int32_t* t = &B.etri[3 * e];
    const double* g = &B.egrad[6 * e];
    double hxx = 0, hxy = 0, hyx = 0, hyy = 0, lxx = 0, lxy = 0, lyx = 0, lyy = 0;
    for (int q = 0; q < 3; ++q) {
      const int32_t i = t[q];
      hxx += s.ux[i] * g[2 * q];
      hxy += s.ux[i] * g[2 * q + 1];
      hyx += s.uy[i] * g[2 * q];
      hyy += s.uy[i] * g[2 * q + 1];
      lxx += s.vx[i] * g[2 * q];
      lxy += s.vx[i] * g[2 * q + 1];
      lyx += s.vy[i] * g[2 * q];
      lyy += s.vy[i] * g[2 * q + 1];
    }
    const double mu = B.emu[e], lam = B.elam[e], ks = B.eks[e];
    const double tr = hxx + hyy;
    const double sxx = lam * tr + 2 * mu * hxx + ks * lxx;
    const double syy = lam * tr + 2 * mu * hyy + ks * lyy;
    const double sxy = mu * (hxy + hyx) + 0.5 * ks * (lxy + lyx);
    const double A = B.earea[e];
    for (int q = 0; q < 3; ++q) {
      const int32_t i = t[q];
      s.fx[i] -= A * (sxx * g[2 * q] + sxy * g[2 * q + 1]);
      s.fy[i] -= A * (sxy * g[2 * q] + syy * g[2 * q + 1]);
    }
  }
  const double dt = B.dt, cm = B.cm;
  for (std::size_t i = 0; i < n; ++i) {
    const bool cl = !clamp.empty() && clamp[i];
    const double m = B.mass[i];
    for (int c = 0; c < 2; ++c) {
      double& v = c ? s.vy[i] : s.vx[i];
      double& u = c ? s.uy[i] : s.ux[i];
      double nv;
      if (cl) {
        nv = vclamp ? vclamp[2 * i + c] : 0.0;
      } else if (B.held[i] & (c ? 2 : 1)) {
        nv = 0;
      } else {
        const double k = c ? B.ky[i] : B.kx[i], cd = c ? B.cy[i] : B.cx[i];
        double F = (c ? s.fy[i] : s.fx[i]) - cm * m * v - k * u;
        if (fext) F += fext[2 * i + c];
        // centred dashpot, as the truncated edges in the run (boundary.hpp)
        nv = (m * v / dt + F - 0.5 * cd * v) / (m / dt + 0.5 * cd);
      }
      v = nv;
      u += dt * nv;
    }
  }
}

ImpulseResponse impulse_response(const LinearBlock& B, int32_t receiver, int comp, FaceCondition fc,
                                 long steps_per_sample, std::size_t nsamples,
                                 const std::function<void(double)>& progress) {
  const std::size_t n = B.node.size(), nf = B.face.size();
  if (receiver < 0 || std::size_t(receiver) >= n)
    throw std::invalid_argument("impulse_response: the receiver is not a node of the block");
  if (comp != 0 && comp != 1) throw std::invalid_argument("impulse_response: comp must be 0 or 1");
  if (steps_per_sample < 1) throw std::invalid_argument("impulse_response: steps_per_sample < 1");
  if (B.held[receiver] & (comp ? 2 : 1))
    throw std::invalid_argument("impulse_response: the receiver is held in that component");
  ImpulseResponse r;
  r.nsamples = nsamples;
  r.nface = nf;
  r.face.assign(nsamples * nf * 2, 0.0);
  r.gk.assign(nsamples, 0.0);
  r.gc.assign(nsamples, 0.0);
  LinearState s = linear_state(B);
  std::vector<uint8_t> clamp;
  if (fc == FaceCondition::clamped) {
    clamp.assign(n, 0);
    for (int32_t a : B.face)
      clamp[a] = 1;
  }
  std::vector<double> fext(2 * n, 0.0);
  const double amp = 1.0 / (double(steps_per_sample) * B.dt);
  const long total = long(nsamples) * steps_per_sample;
  for (long st = 0; st < total; ++st) {
    fext[2 * receiver + comp] = st < steps_per_sample ? amp : 0.0;
    if (st % steps_per_sample == 0) {
      const std::size_t m = std::size_t(st / steps_per_sample);
      if (fc == FaceCondition::free) {
        for (std::size_t a = 0; a < nf; ++a) {
          r.face[(m * nf + a) * 2] = s.vx[B.face[a]];
          r.face[(m * nf + a) * 2 + 1] = s.vy[B.face[a]];
        }
      }
      double gk = 0, gc = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (B.anchor_dir[i] < 0) continue;
        const double v = B.anchor_dir[i] ? s.vy[i] : s.vx[i];
        gk += (B.anchor_dir[i] ? B.ky[i] : B.kx[i]) * v;
        gc += (B.anchor_dir[i] ? B.cy[i] : B.cx[i]) * v;
      }
      r.gk[m] = gk;
      r.gc[m] = gc;
      if (progress && m % 64 == 0) progress(double(m) / double(nsamples));
    }
    linear_step(B, s, fext.data(), clamp, nullptr);
    if (fc == FaceCondition::clamped && (st + 1) % steps_per_sample == 0 &&
        std::size_t((st + 1) / steps_per_sample) < nsamples) {
      // The internal force on the held face nodes at the step before sample
      // m: a face velocity w over step l moves the face from l to l + 1, so
      // it reaches the receiver's velocity at step N through the force at
      // lag N - l - 1 (summation by parts of -K u_face; the viscous term
      // takes w at the next step's v(t - dt/2): the same lag).
      const std::size_t m = std::size_t((st + 1) / steps_per_sample);
      for (std::size_t a = 0; a < nf; ++a) {
        r.face[(m * nf + a) * 2] = s.fx[B.face[a]];
        r.face[(m * nf + a) * 2 + 1] = s.fy[B.face[a]];
      }
    }
  }
  if (progress) progress(1.0);
  return r;
}

} // namespace gouge::solver
