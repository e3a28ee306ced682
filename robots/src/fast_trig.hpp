// sin and cos of joint angles without libm calls: the hot loops (FK, Jacobian, RNE, IK) would
// otherwise spend most of their time in trigonometry.
//
// Method: Cody-Waite reduction x = n pi/2 + r, |r| <= pi/4, with pi/2 split into three parts of
// which the first two have 33 significant bits (so n * part is exact for |n| < 2^20); then minimax
// polynomials for sin r and cos r on |r| <= pi/4; the quadrant of n picks +-sin r or +-cos r by
// bit operations (no branches), two angles per SSE2 register. The result is within an ulp or two of
// libm (tests/robots checks it against std::sin and std::cos). Arguments with |x| >= 1e5 (never a
// joint angle) go to libm.
#pragma once

#include <Eigen/Core>
#include <bit>
#include <cmath>

namespace mmca::robots::detail {

inline constexpr double kTwoOverPi = 0.6366197723675814;
inline constexpr double kPio2Part1 = 1.5707963267341256;      // 33 bits of pi/2
inline constexpr double kPio2Part2 = 6.077100506303966e-11;   // the next 33 bits
inline constexpr double kPio2Part3 = 2.0222662487959506e-21;  // the rest
inline constexpr double kRoundMagic = 6755399441055744.0;     // 1.5 * 2^52: rounds to nearest
inline constexpr double kFastTrigLimit = 1e5;

// Two doubles and two 64-bit integers in one SSE2 register (GCC/Clang vector extensions): the
// quadrant logic works on the bits, which Eigen's packet API does not expose.
using Pack = double __attribute__((vector_size(16)));
using PackBits = long long __attribute__((vector_size(16)));

inline void sincos_pack(Pack x, Pack& s, Pack& c) {
  // t = 1.5 * 2^52 + n: n = round(x 2/pi) sits in the low bits of t's mantissa.
  const Pack t = x * kTwoOverPi + kRoundMagic;
  const Pack n = t - kRoundMagic;
  const auto quadrant = std::bit_cast<PackBits>(t);
  const Pack r = ((x - n * kPio2Part1) - n * kPio2Part2) - n * kPio2Part3;
  const Pack z = r * r;
  // Minimax polynomials on |r| <= pi/4 (the coefficients of fdlibm's __kernel_sin and
  // __kernel_cos, error below 2^-58): sin r = r + r^3 S(z), cos r = 1 - z/2 + z^2 C(z), z = r^2.
  // Both polynomials in Estrin's form (pairs joined by z^2, z^4): a shorter dependency chain.
  const Pack z2 = z * z;
  const Pack z4 = z2 * z2;
  const Pack sin_poly = (-1.66666666666666324348e-01 + 8.33333333332248946124e-03 * z) +
                        z2 * (-1.98412698298579493134e-04 + 2.75573137070700676789e-06 * z) +
                        z4 * (-2.50507602534068634195e-08 + 1.58969099521155010221e-10 * z);
  const Pack cos_poly = (4.16666666666666019037e-02 + -1.38888888888741095749e-03 * z) +
                        z2 * (2.48015872894767294178e-05 + -2.75573143513906633035e-07 * z) +
                        z4 * (2.08757232129817482790e-09 + -1.13596475577881948265e-11 * z);
  const Pack sr = r + (r * z) * sin_poly;
  const Pack cr = (1.0 - 0.5 * z) + z2 * cos_poly;
  // Odd quadrants swap sin and cos; quadrants 2, 3 negate sin, quadrants 1, 2 negate cos.
  const PackBits odd = -(quadrant & 1);
  const auto sr_bits = std::bit_cast<PackBits>(sr);
  const auto cr_bits = std::bit_cast<PackBits>(cr);
  const PackBits sin_bits = ((cr_bits & odd) | (sr_bits & ~odd)) ^ ((quadrant & 2) << 62);
  const PackBits cos_bits = ((sr_bits & odd) | (cr_bits & ~odd)) ^ (((quadrant + 1) & 2) << 62);
  s = std::bit_cast<Pack>(sin_bits);
  c = std::bit_cast<Pack>(cos_bits);
}

/// s = sin(x), c = cos(x) elementwise, for arrays of an even number of entries that are all
/// below kFastTrigLimit.
template <typename Array>
inline void sincos_kernel(const Array& x, Array& s, Array& c) {
  static_assert(Array::SizeAtCompileTime % 2 == 0, "pairs of angles");
  constexpr int kPacks = Array::SizeAtCompileTime / 2;
  for (int k = 0; k < kPacks; ++k) {
    Pack xp;
    __builtin_memcpy(&xp, x.data() + 2 * k, sizeof xp);
    Pack sp, cp;
    sincos_pack(xp, sp, cp);
    __builtin_memcpy(s.data() + 2 * k, &sp, sizeof sp);
    __builtin_memcpy(c.data() + 2 * k, &cp, sizeof cp);
  }
}

/// sin and cos of every entry of a fixed-size array.
template <typename Array>
inline void fast_sincos(const Array& x, Array& s, Array& c) {
  if ((x.abs() < kFastTrigLimit).all()) {
    sincos_kernel(x, s, c);
  } else {
    s = x.sin();
    c = x.cos();
  }
}

/// One angle.
inline void fast_sincos(double x, double& s, double& c) {
  Eigen::Array2d xs(x, 0.0), ss, cs;
  fast_sincos(xs, ss, cs);
  s = ss(0);
  c = cs(0);
}

}  // namespace mmca::robots::detail
