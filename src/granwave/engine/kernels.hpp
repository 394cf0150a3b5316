#pragma once
// The force-pass kernels (engine-internal), one file each; force_pass.cpp chooses among them.
//   generic_pass        kernel_generic.cpp: any contact law, templated on its four parts
//                       (contact/contact_law.hpp), one compiled loop per combination,
//                       vectorised by the compiler across the particles of a block (`omp simd`)
//   normal_spring_pass  kernel_linear_spring.cpp: a normal spring alone (the reference law's
//                       linear spring, or Hertz; no damping, tangential or rolling part),
//                       vectorised by hand (AVX-512 where the build targets it, a portable simd
//                       loop otherwise); also fuses the kicks
//   hertz_mindlin_pass  kernel_hertz_mindlin.cpp: Hertz + Mindlin with friction (no damping,
//                       no rolling part), vectorised by hand; AVX-512 builds only
//                       (kHertzMindlinKernel), elsewhere that law runs on generic_pass
#include "granwave/engine/force_pass.hpp"

namespace granwave::force_detail {

template <bool Sampling>
void generic_pass(System& system, double dt, double half_kick, ForceSample* sample);

template <class Normal, bool Sampling, bool KickTwice>
void normal_spring_pass(System& system, const Normal& normal, double half_kick, ForceSample* sample);

#if defined(__AVX512F__) && defined(__AVX512VL__)
inline constexpr bool kHertzMindlinKernel = true;
#else
inline constexpr bool kHertzMindlinKernel = false;
#endif

// (defined only where kHertzMindlinKernel; the law reads velocities, so compute_forces does
// the kicks in a pass of their own)
template <bool Sampling>
void hertz_mindlin_pass(System& system, const HertzSpring& normal, const MindlinTangential& tangential, double dt,
                        ForceSample* sample);

}  // namespace granwave::force_detail
