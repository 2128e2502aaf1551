// Numbers and counts as the summaries print them: lengths with the digits
// that matter on the grid, and plurals right.
#include <gtest/gtest.h>

#include "tiled_ecm/src/text.h"

namespace tecm {
namespace {

TEST(Text, LengthsPrintTheDigitsThatMatter) {
  // A halo of ceil(400 / step) steps on a grid of 2^-21 (worked by hand).
  EXPECT_EQ(format_length(400.00000047683716, 4.76837158203125e-07), "400");
  EXPECT_EQ(format_length(0.1234567, 0.001), "0.123");
  EXPECT_EQ(format_length(1234.5678, 0.5), "1234.6");
  EXPECT_EQ(format_length(4096, 7.62939453125e-06), "4096");
  EXPECT_EQ(format_length(0, 0.25), "0");
  // Without a grid, the shortest form that reads back.
  EXPECT_EQ(format_length(0.1, 0), "0.1");
}

TEST(Text, WordsWrapAtSpacesWithinTheWidth) {
  EXPECT_EQ(wrap_words("the quick brown fox jumps", 10), "the quick\nbrown fox\njumps");
  EXPECT_EQ(wrap_words("a  double  space", 40), "a double space");
  EXPECT_EQ(wrap_words("unbreakable-word x", 5), "unbreakable-word\nx");
  EXPECT_EQ(wrap_words("", 10), "");
}

TEST(Text, CountsTakeThePluralUnlessOne) {
  EXPECT_EQ(counted(0, "tile"), "0 tiles");
  EXPECT_EQ(counted(1, "tile"), "1 tile");
  EXPECT_EQ(counted(2, "window"), "2 windows");
  EXPECT_EQ(counted(1, "ECM vertex", "ECM vertices"), "1 ECM vertex");
  EXPECT_EQ(counted(3, "ECM vertex", "ECM vertices"), "3 ECM vertices");
}

}  // namespace
}  // namespace tecm
