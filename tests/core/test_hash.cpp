// The matrix cache names its files by this hash (and checks entries and model files with it): it must not change across
// platforms or releases (published FNV-1a test vectors).
#include <gtest/gtest.h>

#include <string>

#include "core/hash.hpp"

namespace invjac {
namespace {

TEST(Fnv1a64, MatchesTheReferenceVectors) {
  EXPECT_EQ(fnv1a64(std::string()), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64(std::string("a")), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a64(std::string("foobar")), 0x85944171f73967e8ull);
}

}  // namespace
}  // namespace invjac
