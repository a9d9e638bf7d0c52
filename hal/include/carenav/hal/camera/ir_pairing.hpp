#pragma once
// Pairs the IR camera's alternating frames into on-axis/off-axis pairs
// (DESIGN §4.6). Plain deterministic code: time arrives in the frames' host stamps.
//
// The illumination alternates every frame. The first frame's phase is
// configured; after that a frame's phase follows from its slot, counted from the
// stamps (a gap of k periods means k − 1 frames were lost, and the alternation
// runs on through them). Brightness checks the phase: the on-axis frame is the
// brighter one (bright pupils, light next to the lens); when `flip_after`
// consecutive pairs say the opposite, the phase is flipped (the strobe and the
// camera fell out of step). Each frame pairs with the neighbour of the other
// phase if they are at most max_pair_gap apart; a frame that finds no partner is
// counted as unpaired.
#include <cstdint>

#include "carenav/core/camera_samples.hpp"
#include "carenav/core/validation.hpp"

namespace carenav::hal::camera {

struct IrPairingConfig {
  IrIllumination first_frame = IrIllumination::on_axis;  ///< phase of the first frame after start
  double frame_rate_hz = 60.0;             ///< Hz, nominal; defines a slot for lost-frame counting
  TimeNs max_pair_gap = from_millis(25);   ///< ns, partners further apart are not paired
  bool verify_brightness = true;           ///< flip the phase when the brightness keeps contradicting it
  double brightness_margin = 0.02;         ///< off-axis must be brighter by this fraction to contradict
  int flip_after = 3;                      ///< consecutive contradicting pairs before flipping

  void validate(Validator& v) const;
};

struct IrPairingStats {
  std::uint64_t frames = 0;          ///< frames pushed
  std::uint64_t pairs = 0;           ///< pairs produced
  std::uint64_t unpaired = 0;        ///< frames dropped without a partner
  std::uint64_t lost_frames = 0;     ///< frames inferred missing from gaps in the stamps
  std::uint64_t rejected = 0;        ///< frames that do not fit the preallocated storage, or stamps going back
  std::uint64_t contradictions = 0;  ///< pairs whose brightness contradicted the phase
  std::uint64_t phase_flips = 0;
};

class IrFramePairer {
 public:
  enum class Result {
    pending,   ///< the frame is held, waiting for its partner
    paired,    ///< `out` holds a new pair
    rejected,  ///< the frame was not used (counted)
  };

  /// Preallocates storage for frames up to max_width x max_height at pixel_bits. Not real-time safe.
  IrFramePairer(const IrPairingConfig& cfg, int max_width, int max_height, int pixel_bits);

  /// Feeds the next frame in capture order; sets its illumination and, when it
  /// completes a pair, copies both into `out` (allocated with the same size).
  /// Real-time safe.
  Result push(const IrFrame& frame, IrFramePair& out);

  /// Forgets the held frame and the phase (next frame is "first" again). Real-time safe.
  void reset();

  /// Phase the next frame in slot `slot` would get. For tests and diagnostics.
  IrIllumination phase_of_slot(std::int64_t slot) const;
  const IrPairingStats& stats() const { return stats_; }
  const IrPairingConfig& config() const { return cfg_; }

 private:
  IrPairingConfig cfg_;
  TimeNs period_ = 0;
  IrFrame held_;
  bool have_held_ = false;
  bool started_ = false;
  std::int64_t slot_ = 0;      ///< slot of the last frame
  TimeNs last_stamp_ = 0;
  bool flipped_ = false;
  int contradiction_run_ = 0;
  std::uint64_t pair_seq_ = 0;
  IrPairingStats stats_;
};

}  // namespace carenav::hal::camera
