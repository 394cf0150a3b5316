#pragma once
// The force-pass kernels (engine-internal), one file each; force_pass.cpp chooses among them.
//   generic_pass        kernel_generic.cpp: any contact law, templated on its four parts
//                       (contact/contact_law.hpp), scalar, one compiled loop per combination
//   linear_spring_pass  kernel_linear_spring.cpp: the reference law alone (linear spring, no
//                       damping, tangential or rolling part), vectorised (AVX-512 where the
//                       build targets it, a portable simd loop otherwise); also fuses the kicks
#include "granwave/engine/force_pass.hpp"

namespace granwave::force_detail {

template <bool Sampling>
void generic_pass(System& system, double dt, double half_kick, ForceSample* sample);

template <bool Sampling, bool KickTwice>
void linear_spring_pass(System& system, double half_kick, ForceSample* sample);

}  // namespace granwave::force_detail
