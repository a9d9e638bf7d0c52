#pragma once
// Exact Euclidean distance transform of a binary grid (Felzenszwalb & Huttenlocher's
// lower envelope of parabolas, separable in x and y). Used once at map time.
#include <cstdint>
#include <span>

namespace carenav::planning {

/// out[i] = distance, in cells, from cell i's centre to the centre of the nearest cell with
/// blocked[i] != 0 (0 for blocked cells), or +inf when no cell is blocked. Row-major
/// width × height; both spans must hold width·height entries (std::invalid_argument
/// otherwise). Not real-time safe: allocates O(width + height) scratch.
void euclidean_distance_transform(std::span<const std::uint8_t> blocked, int width, int height,
                                  std::span<float> out);

}  // namespace carenav::planning
