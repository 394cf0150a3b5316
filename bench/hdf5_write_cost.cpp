// What writing results.h5 costs against the stepping of the same run, measured in one process:
// the case is relaxed once; each of ROUNDS rounds runs the wave (as `granwave run` does, contact
// network included) and writes its results with deflate levels 0 (fletcher32 only, as format
// version 1 files), 1, 2, 3 and 6, with and without the derived datasets; the medians over the
// rounds of the write times and of the per-round write / stepping ratios are printed.
//
//   build/granwave_hdf5_write_cost [CASE.toml] [THREADS] [ROUNDS]
//       (defaults: configs/monodisperse.toml, 2 threads, 3 rounds)
//
// Prints, per variant: the file size, the write time and write time / stepping time; last the
// line for granwave's default ([output] deflate_level = 1, derived = "none"),
// which the issue requires to stay at or below 10 % of the stepping time.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

#include "granwave/core/error.hpp"
#include "granwave/core/progress.hpp"
#include "granwave/io/config.hpp"
#include "granwave/io/hdf5_util.hpp"
#include "granwave/io/results_file.hpp"
#include "granwave/study/relax_case.hpp"
#include "granwave/study/wave_experiment.hpp"

#ifdef GRANWAVE_HAVE_OPENMP
#include <omp.h>
#endif

using namespace granwave;

int main(int argc, char** argv) {
  try {
    const std::string path = argc > 1 ? argv[1] : "configs/monodisperse.toml";
    const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
    const int rounds = argc > 3 ? std::atoi(argv[3]) : 3;
    if (rounds < 1 || threads < 1) throw Error("THREADS and ROUNDS must be positive integers");
#ifdef GRANWAVE_HAVE_OPENMP
    omp_set_num_threads(threads);
#endif
    Config config = load_config(path);
    Progress quiet(true);
    const Packing packing = relax_case(config, quiet).packing;
    const std::filesystem::path out =
        std::filesystem::temp_directory_path() / ("granwave-write-cost-" + std::to_string(::getpid()) + ".h5");
    struct Variant {
      int level;
      std::string derived;
      std::vector<double> seconds, ratio;
      double size = 0;
    };
    std::vector<Variant> variants;
    for (const std::string derived : {"all", "none"})
      for (int level : {0, 1, 2, 3, 6}) variants.push_back({level, derived, {}, {}, 0});
    // Each round steps the case again and then writes every variant once: the host's load, which
    // on a shared machine changes the stepping time many times over, hits a round's both alike.
    std::size_t samples = 0;
    int layers = 0;
    std::vector<double> steppings;
    for (int r = 0; r < rounds; ++r) {
      const WaveResult result = run_wave(packing, config, quiet, WaveOptions{});
      samples = result.recording.samples(), layers = result.recording.layers;
      steppings.push_back(result.stepping_seconds);
      for (auto& v : variants) {
        config.output.deflate_level = v.level;
        config.output.derived = v.derived;
        const auto t0 = std::chrono::steady_clock::now();
        write_results(out, config, result, "packing.h5");
        const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        v.seconds.push_back(dt);
        v.ratio.push_back(dt / result.stepping_seconds);
        v.size = static_cast<double>(std::filesystem::file_size(out)) / 1e6;
      }
      std::printf("round %d/%d: stepping %.3f s\n", r + 1, rounds, result.stepping_seconds);
      std::fflush(stdout);
    }
    std::filesystem::remove(out);
    auto median = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      return v[v.size() / 2];
    };
    std::printf("%s, %d thread(s): %zu samples x %d layers, stepping median %.3f s over %d rounds\n", path.c_str(), threads,
                samples, layers, median(steppings), rounds);
    std::printf("%-7s %-8s %10s %9s %11s\n", "deflate", "derived", "size [MB]", "write [s]", "/ stepping");
    double base = 0;
    for (const auto& v : variants) {
      std::printf("%-7d %-8s %10.2f %9.3f %9.1f %%\n", v.level, v.derived.c_str(), v.size, median(v.seconds), 100.0 * median(v.ratio));
      if (v.level == 0 && v.derived == "all") base = median(v.ratio);
      if (v.level == Config{}.output.deflate_level && v.derived == "none")
        std::printf("default (deflate %d, derived none): %.2f MB, write %.1f %% of the stepping time, %+.1f %% against "
                    "version 1's content uncompressed (deflate 0, derived all)\n",
                    v.level, v.size, 100.0 * median(v.ratio), 100.0 * (median(v.ratio) - base));
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "granwave_hdf5_write_cost: %s\n", e.what());
    return 2;
  }
}
