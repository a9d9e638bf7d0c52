#include "carenav/hal/camera/ir_pairing.hpp"

#include <cmath>

namespace carenav::hal::camera {

void IrPairingConfig::validate(Validator& v) const {
  v.check(first_frame != IrIllumination::unknown, "first_frame", static_cast<int>(first_frame),
          "must be on_axis or off_axis");
  v.check(frame_rate_hz > 0.0 && frame_rate_hz <= 1000.0, "frame_rate_hz", frame_rate_hz, "must be in (0, 1000] Hz");
  v.check(max_pair_gap > 0, "max_pair_gap", max_pair_gap, "must be > 0 ns");
  v.check(brightness_margin >= 0.0 && brightness_margin < 1.0, "brightness_margin", brightness_margin,
          "must be in [0, 1)");
  v.check(flip_after >= 1, "flip_after", flip_after, "must be >= 1");
}

IrFramePairer::IrFramePairer(const IrPairingConfig& cfg, int max_width, int max_height, int pixel_bits)
    : cfg_(cfg), period_(hz_to_period(cfg.frame_rate_hz)) {
  held_.allocate(max_width, max_height, pixel_bits);
}

void IrFramePairer::reset() {
  have_held_ = false;
  started_ = false;
  slot_ = 0;
  flipped_ = false;
  contradiction_run_ = 0;
}

IrIllumination IrFramePairer::phase_of_slot(std::int64_t slot) const {
  const bool odd = ((slot % 2) != 0) != flipped_;
  return odd ? other_illumination(cfg_.first_frame) : cfg_.first_frame;
}

IrFramePairer::Result IrFramePairer::push(const IrFrame& frame, IrFramePair& out) {
  ++stats_.frames;
  if (frame.data.size() > held_.data.capacity() || frame.data.size() > out.on_axis.data.capacity() ||
      frame.data.size() > out.off_axis.data.capacity() ||
      (started_ && frame.host_stamp <= last_stamp_)) {
    ++stats_.rejected;
    return Result::rejected;
  }
  if (!started_) {
    started_ = true;
    slot_ = 0;
  } else {
    // Slots elapsed since the last frame, rounded: 1 normally, k after k − 1 lost frames.
    const double k = std::round(static_cast<double>(frame.host_stamp - last_stamp_) / static_cast<double>(period_));
    const std::int64_t step = k < 1.0 ? 1 : static_cast<std::int64_t>(k);
    stats_.lost_frames += static_cast<std::uint64_t>(step - 1);
    slot_ += step;
  }
  last_stamp_ = frame.host_stamp;
  const IrIllumination phase = phase_of_slot(slot_);

  if (have_held_ && held_.illumination != phase && frame.host_stamp - held_.host_stamp <= cfg_.max_pair_gap) {
    const bool frame_is_on = phase == IrIllumination::on_axis;
    const IrFrame& on = frame_is_on ? frame : held_;
    const IrFrame& off = frame_is_on ? held_ : frame;
    bool swap = false;
    if (cfg_.verify_brightness) {
      const double on_mean = static_cast<double>(on.mean_intensity);
      const double off_mean = static_cast<double>(off.mean_intensity);
      if (off_mean > on_mean * (1.0 + cfg_.brightness_margin)) {
        ++stats_.contradictions;
        if (++contradiction_run_ >= cfg_.flip_after) {
          flipped_ = !flipped_;
          ++stats_.phase_flips;
          contradiction_run_ = 0;
          swap = true;  // this pair was mislabelled too
        }
      } else {
        contradiction_run_ = 0;
      }
    }
    out.on_axis = swap ? off : on;
    out.off_axis = swap ? on : off;
    out.on_axis.illumination = IrIllumination::on_axis;
    out.off_axis.illumination = IrIllumination::off_axis;
    out.seq = pair_seq_++;
    have_held_ = false;
    ++stats_.pairs;
    return Result::paired;
  }
  if (have_held_) ++stats_.unpaired;
  held_ = frame;
  held_.illumination = phase;
  have_held_ = true;
  return Result::pending;
}

}  // namespace carenav::hal::camera
