// Scene numbers for the analysis and frame adapters (run.hpp).
#include "gouge/postproc/run.hpp"

#include "gouge/layout/layout.hpp"
#include "gouge/scene/scene.hpp"

#include <algorithm>

namespace gouge::postproc {

double RunInfo::grain_cs() const {
  scene::Material m;
  m.density = grain_rho;
  m.youngs_modulus = grain_E;
  m.poisson_ratio = grain_nu;
  return scene::wave_speeds(m, mass_scaling).cs;
}

double RunInfo::transit_time() const {
  const double c = grain_cs();
  return c > 0 ? d_mean / c : 0.0;
}

RunInfo run_info(const std::string& toml) {
  RunInfo r;
  scene::Scene s;
  try {
    s = toml.empty() ? scene::defaults() : scene::parse(toml, "scene attribute");
    if (toml.empty())
      r.warnings.push_back(
          "no scene attribute in the HDF5 files: using the default scene's numbers");
  } catch (const std::exception& e) {
    r.warnings.push_back(std::string("scene attribute does not parse (") + e.what() +
                         "): using defaults");
    s = scene::defaults();
  }
  r.V0 = s.drive.velocity;
  r.H = s.geometry.layer_thickness;
  r.L = s.geometry.layer_length;
  r.periodic = s.geometry.periodic;
  r.spacing = s.sensors.spacing;
  r.sensors = s.sensors.count;
  r.normal_stress = s.drive.normal_stress;
  r.ramp_time = s.drive.ramp_time;
  r.grain_E = s.grain.youngs_modulus;
  r.grain_nu = s.grain.poisson_ratio;
  r.grain_rho = s.grain.density;
  r.mass_scaling = s.run.mass_scaling;
  r.d_mean = 0.5 * (s.grains.d_small + s.grains.d_large);
  // The run scales every density, the blocks' too: their waves are slowed
  // like the grains'.
  const scene::WaveSpeeds block = scene::wave_speeds(s.upper, s.run.mass_scaling);
  r.block_cs = block.cs;
  r.block_cp = block.cp;
  for (const auto& q : s.sensors.farfield) {
    r.ff_x.push_back(q[0]);
    r.ff_y.push_back(q[1]);
  }
  return r;
}

std::vector<int8_t> block_side(const FrameMesh& m) {
  using layout::BodyRole;
  std::vector<int8_t> side(m.ne, 0);
  for (std::size_t e = 0; e < m.ne && e < m.body.size(); ++e) {
    const int32_t b = m.body[e];
    if (b < 0 || std::size_t(b) >= m.body_role.size()) continue;
    const int32_t r = m.body_role[std::size_t(b)];
    side[e] = r == int32_t(BodyRole::upper_block)   ? 1
              : r == int32_t(BodyRole::lower_block) ? -1
                                                    : 0;
  }
  return side;
}

ChainInput chain_input(const FrameMesh& m, const std::vector<int8_t>& block, const Frame& f) {
  ChainInput in;
  in.tri = m.tri;
  in.particle = m.particle;
  in.block = block;
  in.x = f.x;
  in.y = f.y;
  in.s_comp.resize(m.ne);
  for (std::size_t e = 0; e < m.ne; ++e)
    in.s_comp[e] = -f.sigma2[e];
  const std::size_t nc = f.num_contacts();
  in.contact_a.resize(nc);
  in.contact_b.resize(nc);
  for (std::size_t k = 0; k < nc; ++k) {
    in.contact_a[k] = f.contact_pair[2 * k];
    in.contact_b[k] = f.contact_pair[2 * k + 1];
  }
  in.contact_fn = f.contact_fn;
  return in;
}

} // namespace gouge::postproc
