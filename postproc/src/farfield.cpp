// The far-field prediction by the representation theorem (farfield.hpp).
#include "gouge/postproc/farfield.hpp"
#include "gouge/layout/h5.hpp"
#include "gouge/layout/layout.hpp"
#include "gouge/postproc/common.hpp"
#include "gouge/postproc/io.hpp"

#include <hdf5.h>
#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>

namespace gouge::postproc {
namespace {
namespace LS = layout::sensors;
using layout::H5Quiet;

bool has(hid_t f, const std::string& name) {
  std::size_t pos = 0;
  while (true) {
    pos = name.find('/', pos + 1);
    if (H5Lexists(f, name.substr(0, pos).c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

// A dataset of rank 1 or 2 as doubles or int32 (HDF5 converts); false if absent.
template <class T>
bool read(hid_t f, const std::string& name, std::vector<T>& out, std::size_t& rows,
          std::size_t& cols) {
  out.clear();
  rows = cols = 0;
  if (!has(f, name)) return false;
  const hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  if (d < 0) return false;
  const hid_t sp = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(sp);
  hsize_t dims[2] = {0, 1};
  bool ok = (rank == 1 || rank == 2) && H5Sget_simple_extent_dims(sp, dims, nullptr) >= 0;
  if (rank == 1) dims[1] = 1;
  if (ok) {
    out.resize(std::size_t(dims[0] * dims[1]));
    const hid_t mt = std::is_same<T, double>::value ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT32;
    ok = out.empty() || H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) >= 0;
    rows = std::size_t(dims[0]);
    cols = std::size_t(dims[1]);
  }
  H5Sclose(sp);
  H5Dclose(d);
  return ok;
}

hid_t open_file(const std::string& path, const char* what) {
  if (!std::filesystem::exists(path))
    throw InputError(std::string(what) + " '" + path + "' does not exist");
  H5Quiet quiet;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw InputError(std::string(what) + " '" + path + "' is not an HDF5 file");
  return f;
}

struct FileCloser {
  hid_t f;
  ~FileCloser() { H5Fclose(f); }
};

// Frequency-domain accumulation of causal convolutions of length-nt inputs
// with length-m kernels: y[k] = sum_j x[j] g[k - j + 1], k < nt.
class ConvAcc {
public:
  ConvAcc(std::size_t nt, std::size_t m) : nt_(nt) {
    n_ = 1;
    while (n_ < nt + m)
      n_ *= 2;
    fft_.SetFlag(Eigen::FFT<double>::HalfSpectrum);
    acc_.assign(n_ / 2 + 1, 0.0);
  }
  // Spectrum of an input series (zero padded).
  std::vector<std::complex<double>> spectrum_x(const std::vector<double>& x) {
    buf_.assign(n_, 0.0);
    std::copy(x.begin(), x.begin() + long(std::min(x.size(), nt_)), buf_.begin());
    std::vector<std::complex<double>> X;
    fft_.fwd(X, buf_);
    return X;
  }
  // Spectrum of a kernel shifted by one: g'[m] = g[m + 1].
  std::vector<std::complex<double>> spectrum_g(const double* g, std::size_t m, std::size_t stride) {
    buf_.assign(n_, 0.0);
    for (std::size_t i = 1; i < m && i - 1 < n_; ++i)
      buf_[i - 1] = g[i * stride];
    std::vector<std::complex<double>> G;
    fft_.fwd(G, buf_);
    return G;
  }
  void add(const std::vector<std::complex<double>>& X, const std::vector<std::complex<double>>& G) {
    for (std::size_t i = 0; i < acc_.size(); ++i)
      acc_[i] += X[i] * G[i];
  }
  void result_add(std::vector<double>& y) {
    std::vector<double> out;
    fft_.inv(out, acc_, n_);
    if (y.size() < nt_) y.resize(nt_, 0.0);
    for (std::size_t k = 0; k < nt_; ++k)
      y[k] += out[k];
  }

private:
  std::size_t nt_, n_;
  Eigen::FFT<double> fft_;
  std::vector<std::complex<double>> acc_;
  std::vector<double> buf_;
};

// The run samples at the first step at or after each multiple of the
// sensor interval, so its intervals are n or n + 1 steps, while a kernel is
// sampled every steps_per_sample steps. An interval quantity (an impulse, a
// displacement increment) is moved onto the kernels' uniform grid by overlap
// in time, and a predicted velocity read back at the record's times by
// linear interpolation; on a record whose intervals are whole multiples of
// the kernel's this is the identity.
struct Uniform {
  std::size_t nu = 0;
  double h = 0, t0 = 0;
};
Uniform uniform_grid(const FarfieldInput& in, const GreenFile& g) {
  Uniform u;
  u.h = g.interval;
  u.t0 = in.time.front();
  u.nu = std::size_t(std::ceil((in.time.back() - u.t0) / u.h - 1e-9)) + 2;
  return u;
}
std::vector<double> to_uniform(const std::vector<double>& x, const FarfieldInput& in,
                               const Uniform& u) {
  std::vector<double> y(u.nu, 0.0);
  for (std::size_t j = 1; j < in.nt; ++j) {
    if (x[j] == 0) continue;
    const double a = in.time[j - 1] - u.t0, b = in.time[j] - u.t0, w = b - a;
    if (!(w > 0)) continue;
    // bin m covers [(m - 1) h, m h)
    std::size_t m = std::size_t(std::floor(a / u.h + 1e-9)) + 1;
    for (; m < u.nu; ++m) {
      const double lo = std::max(a, double(m - 1) * u.h), hi = std::min(b, double(m) * u.h);
      if (hi > lo) y[m] += x[j] * (hi - lo) / w;
      if (double(m) * u.h >= b) break;
    }
  }
  return y;
}
void from_uniform(const std::vector<double>& yu, const FarfieldInput& in, const Uniform& u,
                  std::vector<double>& y) {
  y.assign(in.nt, 0.0);
  for (std::size_t k = 0; k < in.nt; ++k) {
    const double s = (in.time[k] - u.t0) / u.h;
    const std::size_t m = std::min(u.nu - 2, std::size_t(std::max(0.0, std::floor(s))));
    const double f = s - double(m);
    y[k] = (1 - f) * yu[m] + f * yu[m + 1];
  }
}

const GreenReceiver& check_receiver(const GreenFile& g, std::size_t r, const FarfieldInput& in) {
  const GreenReceiver& R = g.receivers[r];
  const FaceRecord& F = in.face[R.block == 1 ? 0 : 1];
  if (F.node != R.face_node)
    throw InputError("green.h5: receiver " + std::to_string(r) +
                     "'s face nodes differ from sensors.h5's /face record: the Green's function "
                     "belongs to another mesh (rerun gouge green)");
  return R;
}

// The anchor's contribution (truncated edge) or the kinematic edge's rigid
// velocity, added into v[c] for receiver R.
// (v: on the uniform grid u; the kinematic edge's rigid velocity goes into
// vr, on the record's grid.)
void add_anchor(const FarfieldInput& in, const GreenFile& g, const GreenReceiver& R, bool clamped,
                const Uniform& u, std::size_t start, std::vector<double>* v,
                std::vector<double>* vr) {
  const std::size_t nt = in.nt;
  const std::vector<double>& a = R.block == 1 ? in.drive_x : in.load_y;
  if (R.anchored) {
    std::vector<double> xk(nt, 0.0), xc(nt, 0.0);
    for (std::size_t j = start + 1; j < nt; ++j) {
      xk[j] = (0.5 * (a[j] + a[j - 1]) - a[start]) * (in.time[j] - in.time[j - 1]);
      xc[j] = a[j] - a[j - 1];
    }
    const std::vector<double> uk = to_uniform(xk, in, u), uc = to_uniform(xc, in, u);
    for (int c = 0; c < 2; ++c) {
      ConvAcc acc(u.nu, g.nsamples);
      const auto& gk = clamped ? R.clamped_gk[c] : R.free_gk[c];
      const auto& gc = clamped ? R.clamped_gc[c] : R.free_gc[c];
      acc.add(acc.spectrum_x(uk), acc.spectrum_g(gk.data(), g.nsamples, 1));
      acc.add(acc.spectrum_x(uc), acc.spectrum_g(gc.data(), g.nsamples, 1));
      acc.result_add(v[c]);
    }
  } else {
    const int c = R.block == 1 ? 0 : 1;
    for (std::size_t k = 1; k < nt; ++k)
      vr[c][k] += (a[k] - a[k - 1]) / (in.time[k] - in.time[k - 1]);
  }
}

void detrend(std::vector<double>& s) {
  const std::size_t n = s.size();
  if (n < 2) return;
  double mt = 0.5 * double(n - 1), ms = 0;
  for (double v : s)
    ms += v;
  ms /= double(n);
  double num = 0, den = 0;
  for (std::size_t i = 0; i < n; ++i) {
    num += (double(i) - mt) * (s[i] - ms);
    den += (double(i) - mt) * (double(i) - mt);
  }
  const double b = den > 0 ? num / den : 0;
  for (std::size_t i = 0; i < n; ++i)
    s[i] -= ms + b * (double(i) - mt);
}

layout::Dataset meta(const char* path, const char* units, const char* what) {
  return layout::Dataset{path, units, what, ""};
}

} // namespace

FarfieldInput read_farfield_input(const std::string& path) {
  const hid_t f = open_file(path, "sensor file");
  FileCloser fc{f};
  H5Quiet quiet;
  FarfieldInput in;
  std::size_t r = 0, c = 0;
  auto need = [&](const layout::Dataset& d, std::vector<double>& v, std::size_t rows,
                  std::size_t cols) {
    std::size_t rr = 0, cc = 0;
    if (!read(f, d.path, v, rr, cc))
      throw InputError("'" + path + "' has no " + d.path +
                       ": the far-field prediction needs the run's face record (a run with "
                       "output.face_record = false, or from before it was written: rerun gouge "
                       "run with output.face_record = true)");
    if (rr < rows || (cols && cc != cols))
      throw InputError("'" + path + "': " + d.path + " has shape (" + std::to_string(rr) + ", " +
                       std::to_string(cc) + "), expected (" + std::to_string(rows) + ", " +
                       std::to_string(cols) + ")");
    v.resize(rows * (cols ? cols : 1));
  };
  if (!read(f, LS::time.path, in.time, r, c) || r == 0)
    throw InputError("'" + path + "' has no /time");
  in.nt = r;
  // A killed run: every series cut to the shortest.
  for (const layout::Dataset* d : {&LS::farfield_vx, &LS::farfield_vy, &LS::face_upper_fx,
                                   &LS::face_lower_fx, &LS::anchor_drive_x, &LS::anchor_load_y}) {
    std::vector<double> tmp;
    std::size_t rr = 0, cc = 0;
    if (read(f, d->path, tmp, rr, cc)) in.nt = std::min(in.nt, rr);
  }
  in.time.resize(in.nt);
  std::vector<double> tmp;
  if (!read(f, LS::farfield_vx.path, tmp, r, c))
    throw InputError("'" + path + "' has no far-field sensors (/farfield/vx)");
  in.nff = c;
  need(LS::farfield_vx, in.ff_vx, in.nt, in.nff);
  need(LS::farfield_vy, in.ff_vy, in.nt, in.nff);
  const layout::Dataset* nodes[2] = {&LS::face_upper_node, &LS::face_lower_node};
  const layout::Dataset* ds[2][4] = {
      {&LS::face_upper_fx, &LS::face_upper_fy, &LS::face_upper_ux, &LS::face_upper_uy},
      {&LS::face_lower_fx, &LS::face_lower_fy, &LS::face_lower_ux, &LS::face_lower_uy}};
  for (int b = 0; b < 2; ++b) {
    FaceRecord& F = in.face[b];
    if (!read(f, nodes[b]->path, F.node, r, c) || F.node.empty())
      throw InputError("'" + path + "' has no " + nodes[b]->path +
                       ": the far-field prediction needs the run's face record (a run with "
                       "output.face_record = false, or from before it was written: rerun gouge "
                       "run with output.face_record = true)");
    const std::size_t nf = F.node.size();
    need(*ds[b][0], F.fx, in.nt, nf);
    need(*ds[b][1], F.fy, in.nt, nf);
    need(*ds[b][2], F.ux, in.nt, nf);
    need(*ds[b][3], F.uy, in.nt, nf);
  }
  need(LS::anchor_drive_x, in.drive_x, in.nt, 0);
  need(LS::anchor_load_y, in.load_y, in.nt, 0);
  in.shear_start_time = -1;
  {
    const hid_t a = H5Aexists(f, layout::attr::shear_start_time) > 0
                        ? H5Aopen(f, layout::attr::shear_start_time, H5P_DEFAULT)
                        : -1;
    if (a >= 0) {
      double v = -1;
      if (H5Aread(a, H5T_NATIVE_DOUBLE, &v) >= 0) in.shear_start_time = v;
      H5Aclose(a);
    }
  }
  return in;
}

void write_green(const std::string& path, const GreenFile& g) {
  const std::string tmp = path + ".partial";
  {
    H5Out o(tmp);
    o.attr_i32(layout::attr::layout_version, layout::kVersion);
    const std::vector<double> m = {g.interval, g.dt, double(g.steps_per_sample),
                                   double(g.nsamples)};
    o.f64("/meta",
          meta("/meta", "s, s, 1, 1",
               "sample interval, time step, steps per sample, samples of each kernel"),
          m);
    for (std::size_t r = 0; r < g.receivers.size(); ++r) {
      const GreenReceiver& R = g.receivers[r];
      const std::string p = "/receiver_" + std::to_string(r) + "/";
      const std::size_t nf = R.face_node.size();
      o.i32(p + "info",
            meta("info", "index",
                 "receiver node id, block (1 upper, 2 lower), anchored (1: "
                 "truncated edge with a moving anchor, 0: kinematic edge)"),
            {R.node, R.block, R.anchored});
      o.i32(p + "face_node", meta("face_node", "index", "mesh node id of each face node"),
            R.face_node);
      o.f64(p + "face_x0", meta("face_x0", "m", "reference x of each face node"), R.face_x0);
      const char* cn[2] = {"x", "y"};
      for (int c = 0; c < 2; ++c) {
        o.f64(p + "free_" + cn[c],
              meta("free", "m/s per N s/m",
                   "free face: velocity (x, y interleaved) of each face node after a unit "
                   "impulse at the receiver in this component, spread over one sample interval"),
              R.free_face[c], 2 * nf);
        o.f64(p + "clamped_" + cn[c],
              meta("clamped", "N/m per N s/m",
                   "clamped face: internal force (x, y interleaved) on each held face node after "
                   "the same impulse"),
              R.clamped_face[c], 2 * nf);
        std::vector<double> an;
        for (std::size_t k = 0; k < g.nsamples; ++k)
          an.insert(an.end(),
                    {R.free_gk[c][k], R.free_gc[c][k], R.clamped_gk[c][k], R.clamped_gc[c][k]});
        o.f64(p + "anchor_" + cn[c],
              meta("anchor", "N/m per N s/m, N s/m per N s/m",
                   "sum of k v and of c v over the moving-anchor edge nodes: free face, then "
                   "clamped face"),
              an, 4);
      }
    }
    o.close();
  }
  std::filesystem::rename(tmp, path);
}

GreenFile read_green(const std::string& path) {
  const hid_t f = open_file(path, "Green's function file");
  FileCloser fc{f};
  H5Quiet quiet;
  GreenFile g;
  std::vector<double> m;
  std::size_t r = 0, c = 0;
  if (!read(f, "/meta", m, r, c) || m.size() != 4)
    throw InputError("'" + path + "' has no /meta: not a green.h5 of gouge green");
  g.interval = m[0];
  g.dt = m[1];
  g.steps_per_sample = long(m[2]);
  g.nsamples = std::size_t(m[3]);
  for (std::size_t q = 0;; ++q) {
    const std::string p = "/receiver_" + std::to_string(q) + "/";
    std::vector<int32_t> info;
    if (!read(f, p + "info", info, r, c)) break;
    if (info.size() != 3) throw InputError("'" + path + "': " + p + "info is not 3 values");
    GreenReceiver R;
    R.node = info[0];
    R.block = info[1];
    R.anchored = info[2];
    if (!read(f, p + "face_node", R.face_node, r, c))
      throw InputError("'" + path + "' has no " + p + "face_node");
    const std::size_t nf = R.face_node.size();
    if (!read(f, p + "face_x0", R.face_x0, r, c) || R.face_x0.size() != nf)
      throw InputError("'" + path + "' has no " + p + "face_x0 of " + std::to_string(nf) +
                       " values");
    const char* cn[2] = {"x", "y"};
    for (int k = 0; k < 2; ++k) {
      if (!read(f, p + "free_" + cn[k], R.free_face[k], r, c) || r != g.nsamples || c != 2 * nf ||
          !read(f, p + "clamped_" + cn[k], R.clamped_face[k], r, c) || r != g.nsamples ||
          c != 2 * nf)
        throw InputError("'" + path + "': " + p + " kernels missing or not (" +
                         std::to_string(g.nsamples) + ", " + std::to_string(2 * nf) + ")");
      std::vector<double> an;
      if (!read(f, p + "anchor_" + cn[k], an, r, c) || r != g.nsamples || c != 4)
        throw InputError("'" + path + "': " + p + "anchor_" + cn[k] + " missing or misshapen");
      for (std::size_t s = 0; s < g.nsamples; ++s) {
        R.free_gk[k].push_back(an[4 * s]);
        R.free_gc[k].push_back(an[4 * s + 1]);
        R.clamped_gk[k].push_back(an[4 * s + 2]);
        R.clamped_gc[k].push_back(an[4 * s + 3]);
      }
    }
    g.receivers.push_back(std::move(R));
  }
  if (g.receivers.empty()) throw InputError("'" + path + "' holds no receiver");
  return g;
}

void convolve_add(const std::vector<double>& x, const std::vector<double>& g,
                  std::vector<double>& y) {
  ConvAcc acc(x.size(), g.size());
  acc.add(acc.spectrum_x(x), acc.spectrum_g(g.data(), g.size(), 1));
  acc.result_add(y);
}

FaceMotion recorded_motion(const FarfieldInput& in, bool tangential,
                           const std::vector<uint8_t>* mask_upper,
                           const std::vector<uint8_t>* mask_lower) {
  FaceMotion m;
  for (int b = 0; b < 2; ++b) {
    const FaceRecord& F = in.face[b];
    const std::vector<uint8_t>* mask = b ? mask_lower : mask_upper;
    const std::size_t nf = F.node.size();
    m.du[b].assign(in.nt * nf * 2, 0.0);
    for (std::size_t k = 1; k < in.nt; ++k)
      for (std::size_t a = 0; a < nf; ++a) {
        if (mask && !mask->empty() && !(*mask)[a]) continue;
        m.du[b][(k * nf + a) * 2] = F.ux[k * nf + a] - F.ux[(k - 1) * nf + a];
        if (!tangential) m.du[b][(k * nf + a) * 2 + 1] = F.uy[k * nf + a] - F.uy[(k - 1) * nf + a];
      }
  }
  return m;
}

FaceMotion dipole_motion(const FarfieldInput& in, const DipoleField& D,
                         const std::vector<int32_t>& fu, const std::vector<int32_t>& fl) {
  FaceMotion m;
  const std::size_t nu = in.face[0].node.size(), nl = in.face[1].node.size();
  m.du[0].assign(in.nt * nu * 2, 0.0);
  m.du[1].assign(in.nt * nl * 2, 0.0);
  const std::size_t ns = D.ns, nt = std::min(in.nt, D.nt);
  for (std::size_t k = 1; k < nt; ++k) {
    const double dt = in.time[k] - in.time[k - 1];
    for (std::size_t n = 0; n < ns && n < fu.size(); ++n) {
      const double a = D.D[(k - 1) * ns + n], b = D.D[k * ns + n];
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
      const double du = 0.5 * (a + b) * dt;
      if (fu[n] >= 0) m.du[0][(k * nu + std::size_t(fu[n])) * 2] += du;
      const int32_t p = D.pair[k * ns + n];
      if (p >= 0 && std::size_t(p) < fl.size() && fl[std::size_t(p)] >= 0)
        m.du[1][(k * nl + std::size_t(fl[std::size_t(p)])) * 2] -= du;
    }
  }
  return m;
}

std::vector<int32_t> sensor_faces(const std::vector<double>& face_x,
                                  const std::vector<double>& sensor_x0, double period, double tol) {
  std::vector<int32_t> out;
  for (double xs : sensor_x0) {
    int32_t best = -1;
    double bd = tol;
    for (std::size_t a = 0; a < face_x.size(); ++a) {
      double d = face_x[a] - xs;
      if (period > 0) d -= period * std::round(d / period);
      if (std::fabs(d) <= bd) {
        bd = std::fabs(d);
        best = int32_t(a);
      }
    }
    out.push_back(best);
  }
  return out;
}

namespace {
// A zero prediction of the run's shape, once green.h5 is known to hold its
// receivers.
Prediction empty_prediction(const FarfieldInput& in, const GreenFile& g) {
  if (g.receivers.size() != in.nff)
    throw InputError("green.h5 holds " + std::to_string(g.receivers.size()) +
                     " receivers, sensors.h5 " + std::to_string(in.nff) + " far-field points");
  Prediction P;
  P.vx.assign(in.nt * in.nff, 0.0);
  P.vy.assign(in.nt * in.nff, 0.0);
  return P;
}

// Receiver r's column of P: the convolution on the uniform grid v, moved
// back onto the sample grid, plus the terms vr already on it.
void store_receiver(const FarfieldInput& in, const Uniform& u, std::size_t r,
                    const std::vector<double> (&v)[2], const std::vector<double> (&vr)[2],
                    Prediction& P) {
  std::vector<double> y[2];
  from_uniform(v[0], in, u, y[0]);
  from_uniform(v[1], in, u, y[1]);
  for (std::size_t k = 0; k < in.nt; ++k) {
    P.vx[k * in.nff + r] = y[0][k] + vr[0][k];
    P.vy[k * in.nff + r] = y[1][k] + vr[1][k];
  }
}
} // namespace

Prediction predict_from_forces(const FarfieldInput& in, const GreenFile& g, std::size_t start) {
  Prediction P = empty_prediction(in, g);
  const std::size_t nt = in.nt, nff = in.nff;
  const Uniform u = uniform_grid(in, g);
  for (std::size_t r = 0; r < nff; ++r) {
    const GreenReceiver& R = check_receiver(g, r, in);
    const FaceRecord& F = in.face[R.block == 1 ? 0 : 1];
    const std::size_t nf = F.node.size();
    std::vector<double> v[2] = {std::vector<double>(u.nu, 0.0), std::vector<double>(u.nu, 0.0)};
    std::vector<double> vr[2] = {std::vector<double>(nt, 0.0), std::vector<double>(nt, 0.0)};
    ConvAcc acc[2] = {ConvAcc(u.nu, g.nsamples), ConvAcc(u.nu, g.nsamples)};
    std::vector<double> J(nt);
    for (std::size_t a = 0; a < nf; ++a)
      for (int d = 0; d < 2; ++d) {
        const std::vector<double>& f = d ? F.fy : F.fx;
        std::fill(J.begin(), J.end(), 0.0);
        const double f0 = start > 0 ? f[start * nf + a] : 0.0;
        for (std::size_t k = start + 1; k < nt; ++k)
          J[k] = (f[k * nf + a] - f0) * (in.time[k] - in.time[k - 1]);
        const auto X = acc[0].spectrum_x(to_uniform(J, in, u));
        for (int c = 0; c < 2; ++c)
          acc[c].add(X, acc[c].spectrum_g(R.free_face[c].data() + 2 * a + d, g.nsamples, 2 * nf));
      }
    for (int c = 0; c < 2; ++c)
      acc[c].result_add(v[c]);
    add_anchor(in, g, R, false, u, start, v, vr);
    store_receiver(in, u, r, v, vr, P);
  }
  return P;
}

Prediction predict_from_motion(const FarfieldInput& in, const GreenFile& g, const FaceMotion& m,
                               bool anchors, std::size_t start) {
  Prediction P = empty_prediction(in, g);
  const std::size_t nt = in.nt, nff = in.nff;
  const Uniform u = uniform_grid(in, g);
  for (std::size_t r = 0; r < nff; ++r) {
    const GreenReceiver& R = check_receiver(g, r, in);
    const int b = R.block == 1 ? 0 : 1;
    const std::size_t nf = in.face[b].node.size();
    const std::vector<double>& du = m.du[b];
    // A kinematic edge moves the block rigidly: the face's motion relative
    // to it is what the clamped kernel takes (the rigid part is added back).
    const std::vector<double>& a = b == 0 ? in.drive_x : in.load_y;
    const bool rigid = anchors && !R.anchored;
    std::vector<double> v[2] = {std::vector<double>(u.nu, 0.0), std::vector<double>(u.nu, 0.0)};
    std::vector<double> vr[2] = {std::vector<double>(nt, 0.0), std::vector<double>(nt, 0.0)};
    ConvAcc acc[2] = {ConvAcc(u.nu, g.nsamples), ConvAcc(u.nu, g.nsamples)};
    std::vector<double> X(nt);
    for (std::size_t q = 0; q < nf && !du.empty(); ++q)
      for (int d = 0; d < 2; ++d) {
        std::fill(X.begin(), X.end(), 0.0);
        bool any = false;
        for (std::size_t k = start + 1; k < nt; ++k) {
          X[k] = du[(k * nf + q) * 2 + d];
          if (rigid && d == b) X[k] -= a[k] - a[k - 1];
          any = any || X[k] != 0;
        }
        if (!any) continue;
        const auto S = acc[0].spectrum_x(to_uniform(X, in, u));
        for (int c = 0; c < 2; ++c)
          acc[c].add(S,
                     acc[c].spectrum_g(R.clamped_face[c].data() + 2 * q + d, g.nsamples, 2 * nf));
      }
    for (int c = 0; c < 2; ++c)
      acc[c].result_add(v[c]);
    if (anchors) add_anchor(in, g, R, true, u, start, v, vr);
    store_receiver(in, u, r, v, vr, P);
  }
  return P;
}

Agreement agreement(const FarfieldInput& in, const Prediction& p, std::size_t r0, std::size_t r1,
                    int max_lag, bool dt) {
  Agreement A;
  r1 = std::min(r1, in.nt);
  if (r1 <= r0 + 2) {
    A.xcorr = A.xcorr_max = A.energy_error = A.energy_fraction = A.energy_ratio = std::nan("");
    return A;
  }
  const std::size_t n = r1 - r0, nff = in.nff;
  double ss = 0, pp = 0, sp = 0, ee = 0;
  std::vector<std::vector<double>> S, Q;
  for (std::size_t r = 0; r < nff; ++r)
    for (int c = 0; c < 2; ++c) {
      std::vector<double> s(n), q(n);
      const std::vector<double>& sv = c ? in.ff_vy : in.ff_vx;
      const std::vector<double>& pv = c ? p.vy : p.vx;
      for (std::size_t k = 0; k < n; ++k) {
        s[k] = sv[(r0 + k) * nff + r];
        q[k] = pv[(r0 + k) * nff + r];
      }
      if (dt) {
        detrend(s);
        detrend(q);
      }
      for (std::size_t k = 0; k < n; ++k) {
        ss += s[k] * s[k];
        pp += q[k] * q[k];
        sp += s[k] * q[k];
        ee += (q[k] - s[k]) * (q[k] - s[k]);
      }
      S.push_back(std::move(s));
      Q.push_back(std::move(q));
    }
  const double norm = std::sqrt(ss * pp);
  A.xcorr = norm > 0 ? sp / norm : std::nan("");
  A.energy_error = ss > 0 ? ee / ss : std::nan("");
  A.energy_fraction = 1 - A.energy_error;
  A.energy_ratio = ss > 0 ? pp / ss : std::nan("");
  A.sim_energy = ss;
  A.xcorr_max = A.xcorr;
  A.lag = 0;
  for (int l = -max_lag; l <= max_lag && norm > 0; ++l) {
    double c = 0;
    for (std::size_t i = 0; i < S.size(); ++i)
      for (std::size_t k = 0; k < n; ++k) {
        const long j = long(k) + l;
        if (j >= 0 && j < long(n)) c += S[i][k] * Q[i][std::size_t(j)];
      }
    if (c / norm > A.xcorr_max) {
      A.xcorr_max = c / norm;
      A.lag = l;
    }
  }
  return A;
}

FarfieldReport farfield_report(const FarfieldInput& in, const GreenFile& g, const DipoleField& D,
                               std::size_t i0, const std::vector<DipoleEvent>& events,
                               const std::vector<double>& top_x0, const std::vector<double>& bot_x0,
                               double period, double spacing, std::size_t pad_rows, int max_lag) {
  FarfieldReport R;
  const std::size_t nt = in.nt;
  // From the shear start: consolidation damps every node, so the
  // linearised block is the shear stage's; the block is taken at rest under
  // the loads of that row (the consolidation criterion), and the inputs are
  // their changes from it.
  R.exact_p = predict_from_forces(in, g, i0);
  const Prediction motion = predict_from_motion(in, g, recorded_motion(in, false), true, i0);
  R.exact = agreement(in, R.exact_p, i0, nt, 0, true);
  R.motion = agreement(in, motion, i0, nt, 0, true);
  // Kernel tails: the energy left in the last 10 % of each kernel.
  for (const GreenReceiver& G : g.receivers)
    for (int c = 0; c < 2; ++c)
      for (const auto* k : {&G.free_face[c], &G.clamped_face[c]}) {
        const std::size_t cols = k->size() / std::max<std::size_t>(1, g.nsamples);
        double tot = 0, tail = 0;
        for (std::size_t m = 0; m < g.nsamples; ++m)
          for (std::size_t q = 0; q < cols; ++q) {
            const double v = (*k)[m * cols + q];
            tot += v * v;
            if (m >= g.nsamples - g.nsamples / 10) tail += v * v;
          }
        if (tot > 0) R.kernel_tail = std::max(R.kernel_tail, tail / tot);
      }
  // Sensor positions on the faces: the sensors are face nodes (geometry), so
  // each sits within round-off of one.
  std::vector<int32_t> su, sl;
  for (const GreenReceiver& G : g.receivers) {
    std::vector<double> fx(G.face_x0);
    const FaceRecord& F = in.face[G.block == 1 ? 0 : 1];
    for (std::size_t a = 0; a < fx.size(); ++a)
      fx[a] += F.ux[a];
    if (G.block == 1 && su.empty()) su = sensor_faces(fx, top_x0, period, 0.25 * spacing);
    if (G.block == 2 && sl.empty()) sl = sensor_faces(fx, bot_x0, period, 0.25 * spacing);
  }
  // The dipole field on the full grid (NaN before the shear stage).
  DipoleField Df;
  Df.nt = nt;
  Df.ns = D.ns;
  Df.spacing = D.spacing;
  Df.D.assign(nt * D.ns, std::nan(""));
  Df.pair.assign(nt * D.ns, -1);
  for (std::size_t k = 0; k < D.nt && i0 + k < nt; ++k)
    for (std::size_t n = 0; n < D.ns; ++n) {
      Df.D[(i0 + k) * D.ns + n] = D.D[k * D.ns + n];
      Df.pair[(i0 + k) * D.ns + n] = D.pair[k * D.ns + n];
    }
  R.dipole_p = predict_from_motion(in, g, dipole_motion(in, Df, su, sl), false, i0);
  // Tangential motion: all face nodes; then only those under the sensor window.
  const Prediction tang = predict_from_motion(in, g, recorded_motion(in, true), false, i0);
  std::vector<uint8_t> mu(in.face[0].node.size(), 0), ml(in.face[1].node.size(), 0);
  auto window_mask = [&](std::vector<uint8_t>& m, const std::vector<int32_t>& s, int block) {
    // the face nodes between the first and the last sensor (reference x)
    for (const GreenReceiver& G : g.receivers) {
      if (G.block != block || s.empty()) continue;
      double lo = HUGE_VAL, hi = -HUGE_VAL;
      for (int32_t a : s)
        if (a >= 0) {
          lo = std::min(lo, G.face_x0[std::size_t(a)]);
          hi = std::max(hi, G.face_x0[std::size_t(a)]);
        }
      for (std::size_t a = 0; a < m.size(); ++a)
        m[a] = G.face_x0[a] >= lo - 0.5 * spacing && G.face_x0[a] <= hi + 0.5 * spacing;
      return;
    }
  };
  window_mask(mu, su, 1);
  window_mask(ml, sl, 2);
  const Prediction win = predict_from_motion(in, g, recorded_motion(in, true, &mu, &ml), false, i0);
  R.tangential_all = agreement(in, tang, i0, nt, 0, true);
  R.window_all = agreement(in, win, i0, nt, 0, true);
  R.dipole_all = agreement(in, R.dipole_p, i0, nt, max_lag, true);
  for (std::size_t e = 0; e < events.size(); ++e) {
    const DipoleEvent& ev = events[e];
    const std::size_t a = i0 + (ev.t0 > pad_rows ? ev.t0 - pad_rows : 0);
    const std::size_t b = std::min(nt, i0 + ev.t1 + 2 * pad_rows + 1);
    FarfieldEventRow row;
    row.id = e;
    row.t_start = in.time[a];
    row.t_end = in.time[b - 1];
    row.exact = agreement(in, R.exact_p, a, b, max_lag, true);
    row.motion = agreement(in, motion, a, b, max_lag, true);
    row.tangential = agreement(in, tang, a, b, max_lag, true);
    row.window = agreement(in, win, a, b, max_lag, true);
    row.dipole = agreement(in, R.dipole_p, a, b, max_lag, true);
    R.events.push_back(row);
  }
  return R;
}

} // namespace gouge::postproc
