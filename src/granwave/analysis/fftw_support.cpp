#include "granwave/analysis/fftw_support.hpp"

#include <cstring>
#include <new>
#include <stdexcept>

namespace granwave::analysis::detail {

RealBuffer real_buffer(std::size_t n) {
  auto* p = fftw_alloc_real(n > 0 ? n : 1);
  if (!p) throw std::bad_alloc();
  std::memset(p, 0, sizeof(double) * (n > 0 ? n : 1));
  return RealBuffer(p);
}

ComplexBuffer complex_buffer(std::size_t n) {
  auto* p = fftw_alloc_complex(n > 0 ? n : 1);
  if (!p) throw std::bad_alloc();
  std::memset(p, 0, sizeof(fftw_complex) * (n > 0 ? n : 1));
  return ComplexBuffer(p);
}

std::mutex& planner_mutex() {
  static std::mutex mutex;
  return mutex;
}

Plan::Plan(fftw_plan plan) : plan_(plan) {
  if (!plan_) throw std::runtime_error("FFTW could not make a plan for this transform size");
}

Plan::~Plan() {
  std::lock_guard lock(planner_mutex());
  fftw_destroy_plan(plan_);
}

}  // namespace granwave::analysis::detail
