// The contact-law registry and the built-in laws (contact_law.hpp).
#include "gouge/solver/contact_law.hpp"

#include "gouge/solver/grain_contact.hpp"
#include "gouge/solver/laws/builtin.hpp"

#include <map>
#include <mutex>
#include <stdexcept>

namespace gouge::solver {
namespace {
struct Entry {
  ContactKernelFactory make;
  std::string help;
};
std::map<std::string, Entry>& registry() {
  static std::map<std::string, Entry> r;
  return r;
}
std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
// The built-in laws, registered on first use (a static registrar in a static
// library would be dropped by the linker).
void ensure_builtins() {
  static const bool done = [] {
    registry()["grain"] = {&make_grain_kernel,
                           "Munjiza potential (p = alpha min E) per triangle pair; pairs "
                           "clustered into grain contacts, each with one normal, a dashpot at a "
                           "fraction of critical and one Coulomb spring (the default)"};
    registry()["pair"] = {&make_contact_kernel<laws::Munjiza>,
                          "Munjiza potential (p = alpha min E) + normal damping + Coulomb spring "
                          "on every triangle pair (Munjiza's lineage)"};
    return true;
  }();
  (void)done;
}
} // namespace

void register_contact_law(const std::string& name, ContactKernelFactory f,
                          const std::string& help) {
  ensure_builtins();
  std::lock_guard<std::mutex> g(registry_mutex());
  registry()[name] = {f, help};
}

std::unique_ptr<ContactKernel> make_contact_law(const std::string& name) {
  ensure_builtins();
  std::lock_guard<std::mutex> g(registry_mutex());
  const auto it = registry().find(name);
  if (it == registry().end()) {
    std::string known;
    for (const auto& [n, e] : registry())
      known += "\n  " + n + ": " + e.help;
    throw std::invalid_argument("contact.law = '" + name +
                                "' is not a known contact law; known:" + known);
  }
  return it->second.make();
}

std::vector<std::string> contact_law_names() {
  ensure_builtins();
  std::lock_guard<std::mutex> g(registry_mutex());
  std::vector<std::string> v;
  for (const auto& [n, e] : registry())
    v.push_back(n);
  return v;
}

void pair_eval(const double cx[3], const double cy[3], const double cvx[3], const double cvy[3],
               const double tx[3], const double ty[3], const double tvx[3], const double tvy[3],
               const PairLaw& law, double ft_old, double dt, PairOut& o) {
  laws::Munjiza::Params P;
  P.n.p = law.p;
  P.d.cn = law.cn;
  P.t.kt = law.kt;
  P.t.mu = law.mu;
  double h = 0;
  laws::Munjiza::eval(cx, cy, cvx, cvy, tx, ty, tvx, tvy, P, &ft_old, &h, dt, o);
}

} // namespace gouge::solver
