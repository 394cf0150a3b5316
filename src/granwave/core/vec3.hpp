#pragma once
// A 3-vector of doubles for the hot loop: plain, trivially copyable, no hidden allocation.
#include <cmath>

namespace granwave {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;

  constexpr double& operator[](int a) { return a == 0 ? x : (a == 1 ? y : z); }
  constexpr double operator[](int a) const { return a == 0 ? x : (a == 1 ? y : z); }

  constexpr Vec3& operator+=(const Vec3& o) { x += o.x; y += o.y; z += o.z; return *this; }
  constexpr Vec3& operator-=(const Vec3& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  constexpr Vec3& operator*=(double s) { x *= s; y *= s; z *= s; return *this; }
};

// (Each result built from its components, never through a modified copy of an argument: the
// force kernels run these in `omp simd` lanes, and the vectoriser refuses a loop whose
// temporaries have their address taken.)
constexpr Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
constexpr Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
constexpr Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
constexpr Vec3 operator*(double s, const Vec3& a) { return {a.x * s, a.y * s, a.z * s}; }
constexpr Vec3 operator*(const Vec3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
constexpr double norm2(const Vec3& a) { return dot(a, a); }
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
// Every component +0.0, bit for bit (not -0.0, not a tiny value whose square underflows): a
// spring that can be dropped and restarted at zero without changing a bit.
inline bool is_positive_zero(const Vec3& a) {
  return !std::signbit(a.x) && !std::signbit(a.y) && !std::signbit(a.z) && a.x == 0.0 && a.y == 0.0 && a.z == 0.0;
}

// a b + c with one rounding where the CPU has fused multiply-adds (an instruction, not a
// library call), two otherwise. The integrator's kicks and drifts are written with it (and
// not as a * b + c, which the compiler may or may not contract, pass by pass), so that a kick
// done in the force pass and one done in the opening pass give the same bits.
inline double multiply_add(double a, double b, double c) {
#ifdef __FMA__
  return std::fma(a, b, c);
#else
  return a * b + c;  // no FMA instruction to contract into
#endif
}
// v += a f, component by component, as multiply_add
inline void add_scaled(Vec3& v, double a, const Vec3& f) {
  v.x = multiply_add(a, f.x, v.x), v.y = multiply_add(a, f.y, v.y), v.z = multiply_add(a, f.z, v.z);
}
// |v|^2 with a fixed rounding (as multiply_add): the largest speed decides list rebuilds
inline double speed2(const Vec3& v) { return multiply_add(v.z, v.z, multiply_add(v.y, v.y, v.x * v.x)); }

}  // namespace granwave
