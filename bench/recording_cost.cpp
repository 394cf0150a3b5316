// What recording costs: the stepping time of a case's wave run as configured (a sample every
// wave.sample_interval) against the same run with one sample only (at the end), alternated in
// one process, so that the host's slow phases and each process's memory layout hit both alike.
//
//   build/granwave_recording_cost [CASE.toml] [ROUNDS] [THREADS]
//       (defaults: bench/cases/paper.toml, 9 rounds, 1 thread)
//
// The packing is relaxed once, as `granwave run` does without --packing; each round then runs
// both variants from it. Prints each round's stepping seconds and the overhead, then the
// median overhead (the median of the per-round ratios, minus one).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "granwave/core/error.hpp"
#include "granwave/core/progress.hpp"
#include "granwave/io/config.hpp"
#include "granwave/study/case_setup.hpp"
#include "granwave/study/relax_case.hpp"
#include "granwave/study/wave_experiment.hpp"

#ifdef GRANWAVE_HAVE_OPENMP
#include <omp.h>
#endif

using namespace granwave;

int main(int argc, char** argv) {
  try {
    const std::string path = argc > 1 ? argv[1] : "bench/cases/paper.toml";
    const int rounds = argc > 2 ? std::atoi(argv[2]) : 9;
    const int threads = argc > 3 ? std::atoi(argv[3]) : 1;
    if (rounds < 1 || threads < 1) throw Error("ROUNDS and THREADS must be positive integers");
#ifdef GRANWAVE_HAVE_OPENMP
    omp_set_num_threads(threads);
#endif
    const Config recorded = load_config(path);
    Config one_sample = recorded;
    one_sample.wave.sample_interval = wave_duration(recorded);
    Progress quiet(true);
    const Packing packing = relax_case(recorded, quiet).packing;
    WaveOptions options;
    options.contact_network = false;
    std::vector<double> ratios;
    std::size_t samples = 0;
    for (int r = 1; r <= rounds; ++r) {
      const WaveResult a = run_wave(packing, recorded, quiet, options);
      const WaveResult b = run_wave(packing, one_sample, quiet, options);
      samples = a.recording.samples();
      ratios.push_back(a.stepping_seconds / b.stepping_seconds);
      std::printf("round %d/%d: %zu samples %.3f s, %zu samples %.3f s, overhead %+.1f %%\n", r, rounds,
                  a.recording.samples(), a.stepping_seconds, b.recording.samples(), b.stepping_seconds,
                  100.0 * (ratios.back() - 1.0));
      std::fflush(stdout);
    }
    std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
    std::printf("%s, %d thread(s): recording %zu samples costs %.1f %% of the stepping time (median of %d rounds)\n",
                path.c_str(), threads, samples, 100.0 * (ratios[ratios.size() / 2] - 1.0), rounds);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "granwave_recording_cost: %s\n", e.what());
    return 1;
  }
}
