// Test access to a Vulkan device. gpu() returns the process's shared Context (validation layer on, pipeline
// cache in the build tree), or skips the running test out loud when there is no device; with
// DEFECTMAP_REQUIRE_GPU=1 (set by .ci/run) a missing device fails the test instead.
// While a test runs, every validation error is a test failure (FAIL_CHECK with the message).
#pragma once
#include <memory>

#include "core/backend.h"
#include "engine/context.h"

namespace dm::test {

engine::Context& gpu();
// The run backend on gpu()'s context, and the reference backend (both made once per process).
Backend& gpuBackend();
Backend& refBackend();
// A separate context with other options (same validation sink), e.g. a lowered binding range.
std::unique_ptr<engine::Context> makeContext(engine::ContextOptions options);
// Installs the harness's sink on ctx: a validation error fails the running test.
void installFailingSink(engine::Context& ctx);
// Destroys the shared context; returns the validation errors seen outside any test (at teardown).
unsigned shutdownGpu();

}  // namespace dm::test
