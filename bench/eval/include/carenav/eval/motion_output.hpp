#pragma once
// motion.json, motion.md and the PNG plots of `carenav-eval motion`.
#include <filesystem>
#include <string>
#include <vector>

#include "carenav/eval/motion.hpp"
#include "carenav/eval/motion_kstudy.hpp"

namespace carenav::eval {

/// Per file, per model, per horizon (at the fitted and at the default q), the
/// fitted q per file and pooled, and the K study. Deterministic (no timings).
std::string motion_json(const MotionResult& r, const std::vector<KStudyRow>& k);
/// Tables at the report horizons (0.4, 0.8, 1.6, 2.4, 3.2, 4.8 s or the nearest
/// sample time), the fitted q and the K study.
std::string motion_markdown(const MotionResult& r, const std::vector<KStudyRow>& k);
/// motion_<file>_ade.png and motion_<file>_calibration.png per file.
bool write_motion_plots(const MotionResult& r, const std::filesystem::path& out, std::string& error);

/// The horizons (k) the Markdown reports: nearest to each target, deduplicated.
std::vector<int> report_horizons(double dt, int k_max);

}  // namespace carenav::eval
