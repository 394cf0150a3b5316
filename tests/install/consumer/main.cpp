// Reads a case with the installed library and prints its name and theory speed l sqrt((k_n + k_t)/m).
#include <cstdio>

#include "granwave/core/version.hpp"
#include "granwave/io/config.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const granwave::Config config = granwave::load_config(argv[1]);
  std::printf("%s %s %.17g\n", granwave::kVersion, config.name.c_str(), granwave::theory_speed_monodisperse(config));
  return 0;
}
