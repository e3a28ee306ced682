// sin and cos of joint angles without libm calls: the hot loops (FK, Jacobian, RNE, IK) would
// otherwise spend most of their time in trigonometry.
//
// Method: Cody-Waite reduction x = n pi/2 + r, |r| <= pi/4, with pi/2 split into three parts of
// which the first two have 33 significant bits (so n * part is exact for |n| < 2^20); then minimax
// polynomials for sin r and cos r on |r| <= pi/4; the quadrant of n picks +-sin r or +-cos r
// arithmetically (no branches), so that a fixed-size Eigen array of angles is evaluated in SIMD
// packets. The result is within an ulp or two of libm (tests/robots checks it against std::sin and
// std::cos). Arguments with |x| >= 1e5 (never a joint angle) go to libm.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace mmca::robots::detail {

inline constexpr double kTwoOverPi = 0.6366197723675814;
inline constexpr double kPio2Part1 = 1.5707963267341256;      // 33 bits of pi/2
inline constexpr double kPio2Part2 = 6.077100506303966e-11;   // the next 33 bits
inline constexpr double kPio2Part3 = 2.0222662487959506e-21;  // the rest
inline constexpr double kRoundMagic = 6755399441055744.0;     // 1.5 * 2^52: rounds to nearest
inline constexpr double kFastTrigLimit = 1e5;

/// s = sin(x), c = cos(x) elementwise, for arrays whose entries are all below kFastTrigLimit.
template <typename Array>
inline void sincos_kernel(const Array& x, Array& s, Array& c) {
  const Array n = (x * kTwoOverPi + kRoundMagic) - kRoundMagic;
  const Array r = ((x - n * kPio2Part1) - n * kPio2Part2) - n * kPio2Part3;
  const Array z = r * r;
  // Minimax polynomials on |r| <= pi/4 (the coefficients of fdlibm's __kernel_sin and
  // __kernel_cos, error below 2^-58): sin r = r + r^3 S(z), cos r = 1 - z/2 + z^2 C(z), z = r^2.
  const Array sr =
      r + r * z *
              (-1.66666666666666324348e-01 +
               z * (8.33333333332248946124e-03 +
                    z * (-1.98412698298579493134e-04 +
                         z * (2.75573137070700676789e-06 + z * (-2.50507602534068634195e-08 +
                                                                z * 1.58969099521155010221e-10)))));
  const Array cr =
      1.0 - 0.5 * z +
      z * z *
          (4.16666666666666019037e-02 +
           z * (-1.38888888888741095749e-03 +
                z * (2.48015872894767294178e-05 +
                     z * (-2.75573143513906633035e-07 +
                          z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
  // Quadrant q = n mod 4 in {0, 1, 2, 3}, as doubles: floor(n / 4) = round((n - 1.5) / 4).
  const Array floor4 = ((n - 1.5) * 0.25 + kRoundMagic) - kRoundMagic;
  const Array q = n - 4.0 * floor4;
  const Array half = ((q - 0.5) * 0.5 + kRoundMagic) - kRoundMagic;  // q >= 2
  const Array odd = q - 2.0 * half;                                  // q odd
  const Array flip_cos = odd + half - 2.0 * odd * half;              // q in {1, 2}
  // Blends with weights exactly 0 and 1, so the picked value passes unchanged.
  s = (1.0 - 2.0 * half) * (odd * cr + (1.0 - odd) * sr);
  c = (1.0 - 2.0 * flip_cos) * (odd * sr + (1.0 - odd) * cr);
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
