// Catch2 main: runs the session, then tears the shared Vulkan context down and fails the process when the
// teardown itself raised validation errors (leaked objects and the like).
#include <catch2/catch_session.hpp>
#include <cstdio>

#include "gpu.h"

int main(int argc, char** argv) {
  const int result = Catch::Session().run(argc, argv);
  const unsigned teardown = dm::test::shutdownGpu();
  if (teardown) {
    std::fprintf(stderr, "%u Vulkan validation error(s) while tearing down the context\n", teardown);
    return result ? result : 1;
  }
  return result;
}
