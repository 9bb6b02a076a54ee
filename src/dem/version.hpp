#pragma once
// Version of the checkpoint format (and of anything that changes a run's trajectory); a checkpoint
// of another version is refused.

#include <cstdint>

namespace screwflow::dem {
inline constexpr std::uint32_t kCheckpointVersion = 5;
}  // namespace screwflow::dem
