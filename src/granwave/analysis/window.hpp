#pragma once
// Taper windows for the Fourier analyses (spectra.hpp, dispersion.hpp).
#include <cstddef>
#include <vector>

namespace granwave::analysis {

// The symmetric Hann window over n samples, w_i = (1 - cos(2 pi i / (n - 1))) / 2, i = 0 .. n-1:
// zero at the first and the last sample, 1 in the middle ("over the recorded span"). n = 1 gives
// {1}, n = 0 an empty vector. Coherent gain sum(w) = (n - 1)/2, power sum(w^2) = 3(n - 1)/8.
std::vector<double> hann_window(std::size_t n);

}  // namespace granwave::analysis
