// A fixture that fails to set up, for the test `harness.a-broken-fixture-fails` (tests/CMakeLists.txt):
// with test_main.cpp its test must be reported failed, never skipped (ctest counts a skip as passed).
#include <gtest/gtest.h>

#include <stdexcept>

class BrokenFixture : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { throw std::runtime_error("this fixture cannot be set up"); }
};

TEST_F(BrokenFixture, NeverRuns) { SUCCEED(); }
