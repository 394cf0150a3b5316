#include "granwave/study/reference_study.hpp"

namespace granwave {

std::vector<Config> reference_cases() {
  const std::pair<const char*, double> cases[] = {
      {"monodisperse", 0.0}, {"poly-half-delta", 0.5}, {"poly-delta", 1.0}, {"poly-2delta", 2.0}};
  std::vector<Config> out;
  for (const auto& [name, da] : cases) {
    Config c;  // defaults are the reference values
    c.name = name;
    c.packing.polydispersity = da;
    c.wave.duration = 1.5e-3;
    out.push_back(c);
  }
  return out;
}

}  // namespace granwave
