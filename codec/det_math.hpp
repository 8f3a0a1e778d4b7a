// SPDX-FileCopyrightText: 2026 recur3d authors
// SPDX-License-Identifier: MIT
// sin, cos and exp in plain IEEE-754 double arithmetic (range reduction, fixed polynomials, no
// library calls), so that decoded points are the same bits on every machine: libm's results may
// differ in the last bit between implementations. Accuracy about 1 ulp on the ranges used (|x| ≤
// 4π for sin/cos, |x| ≤ 700 for exp); -ffp-contract=off keeps compilers from fusing the steps.
#pragma once

#include <cmath>

namespace recur3d::codec {

namespace det_detail {

inline constexpr double kPio2Hi = 1.57079632673412561417e+00;  // first 33 bits of π/2
inline constexpr double kPio2Lo = 6.07710050650619224932e-11;  // π/2 − kPio2Hi

// sin and cos on [−π/4, π/4]: Taylor-like minimax polynomials in z = x² (fdlibm's coefficients).
inline double kernel_sin(double x) {
    const double z = x * x;
    const double p =
        -1.66666666666666324348e-01 +
        z * (8.33333333332248946124e-03 +
             z * (-1.98412698298579493134e-04 +
                  z * (2.75573137070700676789e-06 +
                       z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10))));
    return x + x * z * p;
}
inline double kernel_cos(double x) {
    const double z = x * x;
    const double p =
        4.16666666666666019037e-02 +
        z * (-1.38888888888741095749e-03 +
             z * (2.48015872894767294178e-05 +
                  z * (-2.75573143513906633035e-07 +
                       z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11))));
    return 1.0 - 0.5 * z + z * z * p;
}

}  // namespace det_detail

/// x rounded to the nearest integer, ties to even, with x's sign: std::nearbyint in the default
/// rounding mode, without a library call (|x| + 2^52 rounds to an integer in the FPU's default
/// mode; |x| ≥ 2^52 is an integer already).
inline double round_even(double x) {
    constexpr double kTwo52 = 4503599627370496.0;
    const double a = std::abs(x);
    if (!(a < kTwo52)) return x;
    return std::copysign((a + kTwo52) - kTwo52, x);
}

/// sin x and cos x together.
inline void det_sincos(double x, double& s, double& c) {
    using namespace det_detail;
    const double n = std::nearbyint(x / (kPio2Hi + kPio2Lo));  // exact rounding, mode-free here
    const double r = (x - n * kPio2Hi) - n * kPio2Lo;
    const double ks = kernel_sin(r), kc = kernel_cos(r);
    switch (static_cast<long long>(n) & 3) {
        case 0:
            s = ks, c = kc;
            break;
        case 1:
            s = kc, c = -ks;
            break;
        case 2:
            s = -ks, c = -kc;
            break;
        default:
            s = -kc, c = ks;
            break;
    }
}

/// e^x.
inline double det_exp(double x) {
    constexpr double kLn2Hi = 6.93147180369123816490e-01;
    constexpr double kLn2Lo = 1.90821492927058770002e-10;
    const double n = std::nearbyint(x / (kLn2Hi + kLn2Lo));
    const double r = (x - n * kLn2Hi) - n * kLn2Lo;  // |r| ≤ ln2/2
    // Taylor series to r^13/13! (remainder below 1e-17 relative for |r| ≤ 0.35).
    double term = 1.0, sum = 1.0;
    for (int k = 1; k <= 13; ++k) {
        term = term * r / k;
        sum += term;
    }
    return std::ldexp(sum, static_cast<int>(n));  // exact scaling by 2^n
}

}  // namespace recur3d::codec
