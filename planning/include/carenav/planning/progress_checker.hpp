#pragma once
// Progress checker (DESIGN §4.2): a robot with an active goal that stays within
// stuck_distance of where it was for stuck_time is stuck. Reported, never acted on here.
#include <Eigen/Core>

#include "carenav/core/time.hpp"

namespace carenav::planning {

class ProgressChecker {
 public:
  ProgressChecker(double stuck_distance, TimeNs stuck_time) : distance2_(stuck_distance * stuck_distance), time_(stuck_time) {}

  /// Starts a new observation window at p. Real-time safe.
  void reset(const Eigen::Vector2d& p, TimeNs now) {
    ref_ = p;
    since_ = now;
  }
  /// True once the robot has stayed within stuck_distance of the reference for stuck_time;
  /// moving that far restarts the window. Real-time safe.
  bool update(const Eigen::Vector2d& p, TimeNs now) {
    if ((p - ref_).squaredNorm() >= distance2_) {
      reset(p, now);
      return false;
    }
    return now - since_ >= time_;
  }
  TimeNs since() const { return since_; }

 private:
  double distance2_;
  TimeNs time_;
  Eigen::Vector2d ref_ = Eigen::Vector2d::Zero();
  TimeNs since_ = 0;
};

}  // namespace carenav::planning
