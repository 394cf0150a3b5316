#pragma once
// From a coefficient of restitution e (0 < e <= 1) to the damping factor alpha of
// RestitutionViscous (eta = alpha sqrt(m* dF/ddelta)), for the normal law in use, such that a
// head-on collision of two free spheres separates with e times its approach speed.
//   linear: the damped oscillator, alpha = 2 zeta, zeta = -ln e / sqrt(pi^2 + ln^2 e) (exact);
//   hertz:  eta ~ delta^(1/4) makes e independent of the impact speed (Tsuji et al. 1992); the
//           dimensionless collision u'' = -u^(3/2) - alpha sqrt(3/2) u^(1/4) u', u(0) = 0,
//           u'(0) = 1, separates at u'(end) = -e(alpha): alpha is found by bisection on e
//           (to 1e-12 in e), the collision integrated with RK4 at 20,000 steps per unit time.
namespace granwave {

double restitution_alpha_linear(double restitution);
double restitution_alpha_hertz(double restitution);
// The restitution of the dimensionless Hertz collision with damping factor alpha.
double hertz_restitution(double alpha);

}  // namespace granwave
