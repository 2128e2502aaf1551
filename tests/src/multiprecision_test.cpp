// The MPFR value type of the rounding step's last resort and the checker's
// floor: its conversions are exact where the design relies on it, and its
// precision follows the thread's scope.

#include "tiled_ecm/src/kernel/multiprecision.h"

#include <gtest/gtest.h>

#include <cmath>

namespace tecm {
namespace {

TEST(Multiprecision, A128BitIntegerConvertsExactly) {
  const Int128 big = (static_cast<Int128>(1) << 100) + 1;
  const Mp v(big);
  EXPECT_FALSE((v - Mp(static_cast<Int128>(1) << 100)).zero());
  EXPECT_TRUE((v - Mp(static_cast<Int128>(1) << 100) - Mp(1)).zero());
  const Mp neg(-big);
  EXPECT_TRUE((neg + v).zero());
  // A long double would have lost the 1.
  EXPECT_TRUE((Mp(static_cast<long double>(big)) - Mp(static_cast<Int128>(1) << 100)).zero());
}

TEST(Multiprecision, AFloat128ConvertsExactly) {
  const __float128 q = static_cast<__float128>(1) + static_cast<__float128>(std::ldexp(1.0, -100));
  const Mp d = Mp(q) - Mp(1);
  EXPECT_TRUE((d - Mp(std::ldexp(1.0, -100))).zero());
  EXPECT_EQ(Mp(q).nearest(), 1.0);
}

TEST(Multiprecision, ThePrecisionFollowsTheScopeAndIsRestored) {
  EXPECT_EQ(Mp::bits(), 256);
  const Mp third_256 = Mp(1) / Mp(3);
  {
    const MpPrecision scope(64);
    EXPECT_EQ(Mp::bits(), 64);
    const Mp third_64 = Mp(1) / Mp(3);
    {
      const MpPrecision deeper(1024);
      // A difference made at 1024 bits shows the 64-bit third's rounding.
      EXPECT_FALSE((third_64 - third_256).zero());
      EXPECT_LT(std::fabs(static_cast<long double>(third_64 - third_256)), 0x1p-64L);
    }
    EXPECT_EQ(Mp::bits(), 64);
  }
  EXPECT_EQ(Mp::bits(), 256);
  // Assignment takes the source's precision.
  Mp a;
  {
    const MpPrecision scope(32);
    a = Mp(1) / Mp(3);
  }
  EXPECT_FALSE((a - third_256).zero());
}

TEST(Multiprecision, ComparesAndRoundsToTheNearestDouble) {
  const Mp one(1), half_ulp(std::ldexp(1.0, -53));
  EXPECT_LT(one, one + half_ulp);
  EXPECT_EQ((one + half_ulp).nearest(), 1.0);  // a tie goes to even
  EXPECT_EQ((one + half_ulp + half_ulp * half_ulp).nearest(), std::nextafter(1.0, 2.0));
  EXPECT_EQ(fabs(Mp(-2)).compare(2.0), 0);
  EXPECT_EQ(sqrt(Mp(2)).nearest(), std::sqrt(2.0));
  EXPECT_TRUE(Mp(0).zero());
}

}  // namespace
}  // namespace tecm
