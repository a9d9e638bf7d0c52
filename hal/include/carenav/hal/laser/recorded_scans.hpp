#pragma once
// Recorded scans in the /work/shared/data/laser format (shared data README §3):
// '#'-comment header with "key: value" geometry lines (num_ranges, angle_min,
// angle_increment, range_min, range_max, scan_time), a column header
// "t_s,stamp_s,r0..rN", then one scan per row with ranges in metres ("inf",
// "nan" and 0 kept as recorded). A gzip-compressed file (.csv.gz) is read the
// same way (zlib reads plain files transparently).
#include <cstddef>
#include <filesystem>
#include <span>
#include <vector>

#include "carenav/hal/laser/scip_codec.hpp"

namespace carenav::hal::laser {

struct RecordedScans {
  std::size_t beams = 0;
  double angle_min = 0.0;        ///< rad
  double angle_increment = 0.0;  ///< rad
  double range_min = 0.0;        ///< m
  double range_max = 0.0;        ///< m
  double scan_time = 0.1;        ///< s between scans
  std::vector<double> t_s;       ///< record time per scan
  std::vector<float> ranges;     ///< scans × beams, row-major

  std::size_t size() const { return t_s.size(); }
  std::span<const float> scan(std::size_t i) const { return {ranges.data() + i * beams, beams}; }
  /// SCIP geometry that reproduces the recording: ARES = 2π / increment (must be
  /// whole within 1e-3), AMIN 0, AMAX beams − 1, AFRT = −angle_min / increment,
  /// DMIN/DMAX from the range limits, SCAN = 60 / scan_time. Throws ConfigError.
  ScipGeometry geometry() const;
};

/// Loads a whole file. Throws ConfigError "<file>:<line>: ..." for a missing file,
/// a missing geometry key, a row with the wrong column count or a bad number.
/// Not real-time safe.
RecordedScans load_recorded_scans(const std::filesystem::path& file);

}  // namespace carenav::hal::laser
