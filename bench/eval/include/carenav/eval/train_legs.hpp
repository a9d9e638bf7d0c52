#pragma once
// `carenav-eval train-legs`: trains the leg detector's single-segment leg
// classifier (estimation/people leg_forest.hpp, features leg_features.hpp), an
// OpenCV random forest, and saves it for legs.classifier.model.
//   positives  leg segments of simulated scans: ETH/UCY trajectories replayed by
//              hal/sim in a room with furniture, with the body varied per run
//              (leg radius 4.5–7.5 cm, hip width, stride, swing), range noise
//              (σ 1–3 cm + 0.2 % of the range), mixed pixels at range jumps and
//              dropouts added to the clean ray cast; a segment is a leg when at
//              least 70 % of its points lie within 5 cm of a leg's surface;
//   negatives  static segments of a real recording from a stationary laser
//              (default demo_stationary_simple_environment): per beam the median
//              range over the recording, a point is static when within
//              5 cm + 1 % of the range of its beam's median (beams valid in at
//              least half the scans), a segment is static when at least 90 % of
//              its points are (people who walk through are thereby excluded);
//              plus the simulated walls and furniture (segments with no point
//              within 30 cm of a leg).
// Segments are cut and gated (min_points, max_width) exactly as the detector
// does at run time. Never trained on the evaluation recording.
// Deterministic: same options and seed => the same model file.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "carenav/estimation/people/leg_detector.hpp"

namespace carenav::eval {

struct TrainLegsOptions {
  std::filesystem::path out = "config/tracking/leg_forest.yml.gz";
  std::filesystem::path data_dir;   ///< shared data: pedestrians/ and laser/
  std::filesystem::path negatives;  ///< stationary recording; empty: <data_dir>/laser/demo_stationary_simple_environment
  std::uint64_t seed = 1;
  int trees = 40;
  int max_depth = 10;
  int min_samples = 5;              ///< per split
  double sim_seconds = 60.0;        ///< simulated per (trajectory file, body variant)
  int max_per_class = 6000;         ///< samples per class kept (seeded subsample)
  double holdout = 0.2;             ///< fraction held out for the reported accuracy
  estimation::people::LegDetectorConfig legs;  ///< segmentation and the classifier's gating
  /// Also take as legs the segments of the stationary recording whose every point
  /// lies in front of its beam's median by 0.3 m + 2 % (something that came and
  /// went: people passing), at most half the positives.
  bool real_positives = false;
  bool quiet = false;
};

struct TrainLegsReport {
  std::size_t positives_real = 0;  ///< moving segments of the stationary recording (real_positives)
  std::size_t positives = 0, negatives_real = 0, negatives_sim = 0;  ///< samples available
  std::size_t ambiguous = 0;       ///< simulated segments neither leg nor clear of legs (skipped)
  std::size_t real_segments = 0, real_static = 0;  ///< gated segments of the recording, static ones
  std::size_t train = 0, test = 0;
  double test_accuracy = 0.0, test_recall = 0.0, test_precision = 0.0;  ///< at probability 0.5, held out
  std::size_t nodes = 0, file_bytes = 0;
};

/// Gathers the samples, trains, checks on the held-out part, then trains on
/// everything and writes the model. Throws ConfigError for bad options or
/// missing data, std::runtime_error when the file cannot be written.
TrainLegsReport train_legs(const TrainLegsOptions& o);

/// The subcommand (arguments after `train-legs`). Exit status 0, 1 failure, 2 usage/config error.
int run_train_legs(const std::vector<std::string>& args, const std::filesystem::path& data_dir);
std::string train_legs_usage();

}  // namespace carenav::eval
