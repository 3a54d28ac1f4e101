#include "synthetic.hpp"

#include "gouge/layout/layout.hpp"

#include <hdf5.h>

#include <stdexcept>

namespace synth {

Lattice lattice(int nx, int ny, double d, double background) {
  Lattice L{nx, ny, d, {}};
  auto& in = L.in;
  auto node = [&](double x, double y) {
    in.x.push_back(x);
    in.y.push_back(y);
    return int32_t(in.x.size() - 1);
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x0 = i * d, y0 = j * d;
      const int32_t a = node(x0, y0), b = node(x0 + d, y0), c = node(x0 + d, y0 + d),
                    e = node(x0, y0 + d), m = node(x0 + d / 2, y0 + d / 2);
      const int32_t t[4][3] = {{a, b, m}, {b, c, m}, {c, e, m}, {e, a, m}};
      for (auto& q : t) {
        in.tri.insert(in.tri.end(), q, q + 3);
        in.particle.push_back(j * nx + i);
        in.block.push_back(0);
        in.s_comp.push_back(background);
      }
    }
  const int nb = 4 * nx * ny;
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < nx; ++i) {
      const double y0 = side == 0 ? -d : ny * d;
      const int32_t a = node(i * d, y0), b = node((i + 1) * d, y0), c = node((i + 0.5) * d, y0 + d);
      in.tri.insert(in.tri.end(), {a, b, c});
      in.particle.push_back(-1);
      in.block.push_back(side == 0 ? -1 : 1);
      in.s_comp.push_back(0);
    }
  auto contact = [&](int a, int b) {
    in.contact_a.push_back(a);
    in.contact_b.push_back(b);
    in.contact_fn.push_back(1.0);
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (i + 1 < nx) contact(L.elem(i, j, 1), L.elem(i + 1, j, 3));
      if (j + 1 < ny) contact(L.elem(i, j, 2), L.elem(i, j + 1, 0));
    }
  for (int i = 0; i < nx; ++i) {
    contact(L.elem(i, 0, 0), nb + i);
    contact(nb + nx + i, L.elem(i, ny - 1, 2));
  }
  return L;
}

void lattice_frames(const Lattice& L, gouge::postproc::FrameMesh& m, gouge::postproc::Frame& f) {
  const auto& in = L.in;
  m.nn = in.x.size();
  m.ne = in.particle.size();
  m.tri = in.tri;
  m.particle = in.particle;
  m.body.clear();
  for (auto b : in.block)
    m.body.push_back(b == 0 ? 2 : b > 0 ? 1 : 0);
  using gouge::layout::BodyRole;
  m.body_role = {int32_t(BodyRole::lower_block), int32_t(BodyRole::upper_block),
                 int32_t(BodyRole::grain)};
  m.body_name = {"formation_lower", "formation_upper", "gouge"};
  m.x0 = in.x;
  m.y0 = in.y;
  f = {};
  f.time = 0.5;
  f.x = in.x;
  f.y = in.y;
  for (double x : in.x) {
    f.vx.push_back(1e-4 * x);
    f.vy.push_back(0);
  }
  for (double s : in.s_comp) {
    f.sxx.push_back(-s);
    f.syy.push_back(-s);
    f.sxy.push_back(0);
    f.sigma1.push_back(-s);
    f.sigma2.push_back(-s);
  }
  for (std::size_t k = 0; k < in.contact_a.size(); ++k) {
    f.contact_pair.push_back(in.contact_a[k]);
    f.contact_pair.push_back(in.contact_b[k]);
    f.contact_fn.push_back(in.contact_fn[k]);
    f.contact_ft.push_back(0);
    f.contact_nx.push_back(0);
    f.contact_ny.push_back(1);
    f.contact_sliding.push_back(0);
  }
}

void replace_dataset(const std::string& file, const std::string& name, std::size_t rows,
                     std::size_t cols) {
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (f < 0) throw std::runtime_error("cannot open " + file);
  H5Ldelete(f, name.c_str(), H5P_DEFAULT);
  hsize_t dims[2] = {rows, cols};
  hid_t sp = H5Screate_simple(cols ? 2 : 1, dims, nullptr);
  hid_t d = H5Dcreate2(f, name.c_str(), H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  std::vector<double> z(rows * (cols ? cols : 1), 0.0);
  H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, z.data());
  H5Dclose(d);
  H5Sclose(sp);
  H5Fclose(f);
}

} // namespace synth
