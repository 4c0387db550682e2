// Tests sim/guarded.h: what a thread body or main() throws comes back as its message, whatever
// was thrown; work that does not throw gives nothing and has run.
#include "sim/guarded.h"

#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

namespace boomsim {
namespace {

TEST(Guarded, AnExceptionBecomesItsMessage) {
  EXPECT_EQ(exception_from([] { throw std::runtime_error("the encoder went away"); }),
            "the encoder went away");
  EXPECT_EQ(exception_from([] { throw 42; }), "an exception that is not a std::exception");
  int ran = 0;
  EXPECT_FALSE(exception_from([&] { ++ran; }));
  EXPECT_EQ(ran, 1);
}

// On a thread of its own, as the render and figures threads use it: the process survives.
TEST(Guarded, KeepsAnExceptionInsideItsThread) {
  std::optional<std::string> error;
  std::thread t([&] { error = exception_from([] { throw std::bad_alloc(); }); });
  t.join();
  ASSERT_TRUE(error);
  EXPECT_NE(error->find("bad_alloc"), std::string::npos) << *error;
}

}  // namespace
}  // namespace boomsim
