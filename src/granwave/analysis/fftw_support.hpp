#pragma once
// Internal support for the FFTW3 users of analysis/ (spectra, dispersion): aligned buffers that
// free themselves and a lock around the planner, which FFTW does not make thread-safe. Plans are
// made with FFTW_ESTIMATE only (no measurement), so a given build gives the same plan, hence the
// same bits, on every run.
#include <fftw3.h>

#include <cstddef>
#include <memory>
#include <mutex>

namespace granwave::analysis::detail {

struct FftwFree {
  void operator()(void* p) const { fftw_free(p); }
};
using RealBuffer = std::unique_ptr<double[], FftwFree>;
using ComplexBuffer = std::unique_ptr<fftw_complex[], FftwFree>;

// Zero-initialised buffers of n elements (throws std::bad_alloc when FFTW cannot allocate).
RealBuffer real_buffer(std::size_t n);
ComplexBuffer complex_buffer(std::size_t n);

// Plan creation and destruction must hold this lock.
std::mutex& planner_mutex();

// Owns a plan; destroys it under the planner lock.
class Plan {
 public:
  explicit Plan(fftw_plan plan);  // throws std::runtime_error when plan is null
  ~Plan();
  Plan(const Plan&) = delete;
  Plan& operator=(const Plan&) = delete;
  void execute() const { fftw_execute(plan_); }

 private:
  fftw_plan plan_;
};

}  // namespace granwave::analysis::detail
