// Reference twin of project_vote (shaders/iface/project_vote.h), on the same packed inputs as the kernel.
#pragma once
#include <cstdint>
#include <span>

#include "iface/project_vote.h"

namespace dm::ref {

// Adds one batch of views to `counts` (N * PV_COUNTS): for every task, every point of its run against its view.
// Throws std::invalid_argument when a task or view overruns its data.
void projectVote(std::span<const iface::vec4> points, std::span<const std::uint32_t> trackOffsets,
                 std::span<const std::uint32_t> trackViews, std::span<const iface::ViewRecord> views,
                 std::span<const std::uint32_t> maskWords, std::span<const float> depths,
                 std::span<const iface::VoteTask> tasks, std::span<std::uint32_t> counts);

}  // namespace dm::ref
