#pragma once
// A crowd of simulated people that avoid each other and the walls with the social
// force model of Helbing & Molnár (1995), in the form of the `socialforce` package
// that CrowdNav's social-force humans use (Kreiss): each agent relaxes toward its
// preferred velocity, and is pushed by the elliptical potential of every other
// agent (and of the robot when it sees it) and by an exponential wall potential.
// The model's pedestrians are points; here they have bodies, so every distance in
// a potential is between body surfaces (the ellipse's semi-minor axis less both
// radii, the wall distance less the agent's radius): bodies then do not overlap at
// walking speed. Integrated with a fixed internal step (semi-implicit Euler), so the
// motion does not depend on the caller's step size. Plain deterministic algorithm.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "carenav/core/grid.hpp"
#include "carenav/core/time.hpp"
#include "carenav/core/validation.hpp"
#include "carenav/hal/sim/person.hpp"

namespace carenav::hal::sim {

/// What an agent does on reaching its goal.
enum class CrowdGoalAction {
  Stop,    ///< stays at the goal (still pushed by others, it returns to it)
  Return,  ///< walks back to its start and stays there
  Loop,    ///< walks back and forth between start and goal for good
};

struct CrowdAgentConfig {
  Eigen::Vector2d start = Eigen::Vector2d::Zero();  ///< m, map
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();   ///< m, map
  double speed = 1.0;          ///< m/s, preferred speed v0
  double radius = 0.3;         ///< m, body disc: contact with the robot, and the surface the potentials act on
  double start_delay_s = 0.0;  ///< s standing at the start before walking (others still avoid it)
  CrowdGoalAction then = CrowdGoalAction::Stop;

  void validate(Validator& v) const;
};

/// Parameters and defaults of Helbing & Molnár (1995) / the socialforce package.
struct CrowdConfig {
  std::vector<CrowdAgentConfig> agents;
  double relaxation_time_s = 0.5;   ///< s, τ: time to relax to the preferred velocity
  double repulsion_strength = 2.1;  ///< m²/s², V0 of the agent–agent potential V0·exp(−b/σ)
  double repulsion_range = 0.3;     ///< m, σ
  /// s, Δt of the elliptical potential: the ellipse around agent b reaches to where
  /// b will be after this time (socialforce: 0.4 s; Helbing & Molnár 1995: 2 s). With
  /// 0.4 s two agents of 0.3 m meeting head-on pass about 0.85 m apart, centre to
  /// centre; with 2 s about 1.05 m, and they turn away earlier.
  double repulsion_step_s = 0.4;
  double wall_strength = 10.0;      ///< m²/s², U0 of the wall potential U0·exp(−d/R)
  double wall_range = 0.2;          ///< m, R
  double max_speed_factor = 1.3;    ///< speed cap as a multiple of the preferred speed
  double field_of_view_deg = 200.0; ///< deg, 2φ: forces from outside this cone around the walking direction are weakened
  double out_of_view_factor = 0.5;  ///< c, weight of those forces
  double goal_tolerance = 0.3;      ///< m, arrival radius (turning point for return / loop)
  double time_step_s = 0.01;        ///< s, fixed internal step
  bool sees_robot = false;          ///< true: the robot repels agents like one more agent

  void validate(Validator& v) const;
};

class SocialForceCrowd {
 public:
  /// Computes the map's wall distance field (only when there are agents). Expects a
  /// validated config. Time starts at 0 with every agent at its start. Not
  /// real-time safe.
  SocialForceCrowd(const CrowdConfig& cfg, const OccupancyGrid& map);

  /// Runs the internal steps up to `t` (ns; earlier times are ignored). When
  /// sees_robot, the robot (centre and velocity in the map, a disc of robot_radius)
  /// repels the agents in every one of those steps. Real-time safe.
  void advance_to(TimeNs t, const Eigen::Vector2d& robot_p, const Eigen::Vector2d& robot_v, double robot_radius);

  /// Agent i at `t` (ns, not before model_time()): the last internal state moved on
  /// by its velocity over the remainder (< one step). Real-time safe.
  MotionSample at(std::size_t i, TimeNs t) const;

  std::size_t size() const { return agents_.size(); }
  /// ns, time of the last internal step.
  TimeNs model_time() const { return t_; }
  TimeNs time_step() const { return h_ns_; }

  /// The wall potential's force per unit mass (m/s²) on a body of `radius` centred
  /// at `p`, and the distance (m) from `p` to the nearest occupied cell's boundary
  /// (+inf without walls). For tests and reports. Real-time safe.
  Eigen::Vector2d wall_force(const Eigen::Vector2d& p, double radius) const;
  double wall_distance(const Eigen::Vector2d& p) const;
  /// Force per unit mass (m/s²) on an agent at p_a from one at p_b moving with v_b,
  /// `radii` the sum of both bodies' radii (m). Real-time safe.
  Eigen::Vector2d repulsion(const Eigen::Vector2d& p_a, const Eigen::Vector2d& p_b, const Eigen::Vector2d& v_b,
                            double radii) const;

 private:
  struct Agent {
    Eigen::Vector2d p = Eigen::Vector2d::Zero(), v = Eigen::Vector2d::Zero();
    Eigen::Vector2d heading = Eigen::Vector2d::UnitX();
    Eigen::Vector2d target = Eigen::Vector2d::Zero();
    double distance = 0.0;    ///< m walked
    bool to_goal = true;      ///< heading for the goal (else for the start)
    bool last_leg = false;    ///< the current target is the final one (slows down there)
  };
  void step_once(const Eigen::Vector2d& robot_p, const Eigen::Vector2d& robot_v, double robot_radius);
  /// Bilinear lookup of the wall field: distance (m) and its gradient (unit). False off the grid or without walls.
  bool wall_lookup(const Eigen::Vector2d& p, double& d, Eigen::Vector2d& grad) const;

  CrowdConfig cfg_;
  std::vector<Agent> agents_;
  std::vector<Eigen::Vector2d> accel_;  ///< scratch, one per agent
  TimeNs h_ns_ = 0;
  double h_ = 0.0;
  TimeNs t_ = 0;
  double cos_half_fov_ = 0.0;

  GridGeometry geometry_;
  std::vector<float> wall_d_;    ///< m, cell centre to the nearest occupied cell's boundary
  std::vector<float> wall_gx_, wall_gy_;  ///< gradient of wall_d_ (unit-less)
  bool has_walls_ = false;
};

}  // namespace carenav::hal::sim
