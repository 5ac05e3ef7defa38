// GuardedMain (logging.h): what escapes a main becomes exit code 1 and a line on stderr, never
// std::terminate; what the body returns is passed through.
#include <gtest/gtest.h>

#include <stdexcept>

#include "ftc/logging.h"

namespace ftc {
namespace {

TEST(GuardedMain, PassesTheBodysCodeAndTurnsWhatEscapesIntoExitCodeOne) {
  EXPECT_EQ(GuardedMain("t", [] { return 3; }), 3);
  testing::internal::CaptureStderr();
  EXPECT_EQ(GuardedMain("ftc-x", []() -> int { throw std::runtime_error("no memory"); }), 1);
  EXPECT_EQ(GuardedMain("ftc-x", []() -> int { throw 42; }), 1);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("ftc-x: unexpected error: no memory"), std::string::npos) << err;
  EXPECT_NE(err.find("ftc-x: unexpected error (not a std::exception)"), std::string::npos) << err;
}

}  // namespace
}  // namespace ftc
