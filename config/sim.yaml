# carenav — the main job's default: the simulated hospital ward (config/maps/ward.yaml).
# The robot starts at the west end of the main corridor (2.4 m wide, y 8.8–11.2)
# and drives 34 m to the day room at the east end among seven people: one walking
# the corridor towards it, one ahead of it, one zig-zagging, one crossing at the
# cross corridor, one leaving a patient room, and two in the day room (one stands,
# then starts walking suddenly).
# Units are SI (m, s, rad/s) unless a key says otherwise (_deg, _hz).
mode: sim
seed: 1
duration_s: 120            # simulated seconds before the run counts as a timeout
map: maps/ward.yaml
start: {x: 2.0, y: 10.0, yaw_deg: 0}
goals:
  - {x: 36.0, y: 10.0}
patrol: false              # true: visit the goals in a loop until duration_s ends
stop_on_collision: true
footprint_padding: 0.10   # m the planner keeps beyond the footprint (the laser sees legs, not bodies)

robot:
  wheels: {wheel_radius: 0.08, track_width: 0.40}
  max_wheel_speed: 15.0    # rad/s
  max_wheel_accel: 20.0    # rad/s²
  encoder_noise: 0.005     # relative wheel-speed noise (slip)
  footprint: {radius: 0.30}

laser:                     # a 270° scanner like the Hokuyo UTM-30LX
  beams: 1081
  fov_deg: 270
  range_min: 0.05
  range_max: 30.0
  rate_hz: 40
  noise_sigma: 0.01
  dropout_probability: 0.002
  mount: {x: 0.20, y: 0.0, yaw_deg: 0}

localisation:              # stand-in for Monte Carlo localisation: true pose + noise
  rate_hz: 10
  sigma_xy: 0.03
  sigma_yaw: 0.02

people:
  walkers:                 # waypoints in map metres; people do not react to the robot
    - {waypoints: [[29.0, 10.6], [3.0, 10.6]], speed: 1.0, loop: true, pause_s: 2}      # towards the robot
    - {waypoints: [[6.0, 9.4], [29.0, 9.4]], speed: 0.5, start_delay_s: 1}               # ahead, same way
    - {waypoints: [[14.6, 19.0], [15.8, 17.0], [14.6, 15.0], [15.8, 13.0], [14.8, 12.0]], speed: 0.7, loop: true}  # zig-zags in the cross corridor
    - {waypoints: [[15.2, 18.5], [15.2, 1.5]], speed: 1.0, loop: true, start_delay_s: 20}   # cross corridor
    - {waypoints: [[6.9, 14.0], [5.7, 11.3], [5.7, 10.4], [12.0, 10.4]], speed: 0.7, start_delay_s: 14}  # leaves a room
    - {waypoints: [[30.8, 12.6], [35.2, 12.6], [37.0, 11.6]], speed: 0.6, loop: true}     # day room
    - {waypoints: [[33.5, 8.6], [31.0, 12.5]], speed: 1.2, start_delay_s: 30}           # stands, then starts suddenly

estimation:
  odometry: {alpha_trans: 0.005, alpha_rot: 0.01}
  costmap: {size_x: 8.0, size_y: 8.0, resolution: 0.05, inflation_radius: 0.6}
  people_tracker:          # the laser people tracker (perception.mode: pipeline)
    # The standing mode (README, Configuration: phd.stop_rate; default off): people who stand still get a
    # velocity uncertainty of their own, not the walking filter's ~0.4 m/s, so the planner freezes less.
    # A person then takes about six components, so the cap is doubled (85 people before it bites).
    phd: {stop_rate: 0.2, start_rate: 0.5, max_components: 512}
  # the other keys' defaults:
  #   mode: phd_legs_clusters   # legs give births, clusters update a GM-PHD | phd_legs | nn_kalman (baselines)
  #   detection_range: 10.0     # m; person_radius: 0.25 (each track's disc for the planner)
  #   legs: {jump_distance: 0.10, leg_width_min: 0.04, leg_width_max: 0.20, legs_gap_max: 0.50, max_range: 10.0}
  #   clusters: {static_margin: 0.15, tolerance: 0.30, min_points: 3, max_width: 1.0, max_range: 15.0}
  #   static_grid: {size: 20.0, resolution: 0.10}   # without a map only: structure learnt from the scans
  #   phd: {p_detect: 0.90, clutter_intensity: 0.02, birth_weight: 0.10, extract_threshold: 0.5, max_components: 256}
  #   nn: {gate: 9.21, min_hits: 3, max_misses: 5, max_tracks: 128}
  #   # every key: README, Configuration; beams and mount come from `laser`

planner:
  global: {lookahead: 1.5, clearance_distance: 0.8, clearance_weight: 2.0, blocked_cycles_to_replan: 10}
  dwa: {nv: 15, nw: 21, horizon_s: 3.0, dt_s: 0.1, v_max: 0.8, w_max: 1.2, acc_v: 0.8, acc_w: 2.0}
  # dwa.rollout: auto      # ramp (targets over the whole range, approached at acc_v / acc_w) for pa / pa-beta,
                           # constant (window commands held: the classic DWA) for gdwa / gdwa-mo
  variant: gdwa            # gdwa | gdwa-mo (also avoids people predicted at constant velocity) | pa (collision probability,
                           # β marginalised) | pa-beta (fixed β); people from perception (tracker or oracle)
  # collision_probability:  # pa / pa-beta (README: planner.collision_probability), defaults:
  #   policy: trajectory    # trajectory: 1 − Π(1 − P_k) | step: discounted Σ γ^k P_k
  #   unexplored: true      # add the probability at the earliest contact beyond the horizon
  #   static_obstacles: true
  #   weight: 1.0
  #   step_discount: 0.9
  #   reject_above: 0.5     # riskier candidates are rejected; if all are, the safety rule (status min_risk):
  #   fallback_margin: 0.0  #   keeps the slowest candidate within this risk of the least risky one (0: the least risky)
  #   fallback_rule: least_risk  # or latest_contact: the longest expected contact-free time over the horizon
  #   early_exit: true      # stop on candidates certain to be rejected (same decisions; false: all in full)
  #   score_bound: true     # with early_exit, also on candidates certain to cost more than one evaluated (same choice)
  #   beta: 0.61            # 1/s, pa-beta only (thesis: 0.61 and 1.59)
  #   history_s: 1.0        # s: each person's β conditioned on their velocity this long before (0: the prior for all)
  #   q: 0.055              # m²/s³, people's acceleration noise (ETH/UCY fit with the history, carenav-eval motion)
  #   q_standing: 0.055     # m²/s³ for people at standing_speed (0.05 m/s) or slower; linear up to walking_speed (0.3)

perception:                # where the planner's people come from
  mode: pipeline           # pipeline: the estimation stack; people from the laser tracker (estimation.people_tracker)
                           # oracle: the simulator's people, noisy: sigma_xy 0.05 m, sigma_v 0.10 m/s, range 10 m, 10 Hz

drives:                    # CiA 402 wheel drives on CAN (DESIGN §3)
  backend: can             # can | direct (simulated wheels without a bus: planner tests only)
  bus: inprocess           # inprocess: virtual bus + emulated drives in this process;
                           # virtual:/run/carenav/canbus.sock (carenav-canbus) | socketcan:can0 (the robot)
  left_node_id: 1
  right_node_id: 2
  operation_mode: 3        # 3 profile velocity, 9 cyclic synchronous velocity
  counts_per_rev: 4096     # motor encoder increments per revolution
  gear_motor_revs: 16      # gear ratio 16:1
  profile_acceleration: 20.0     # rad/s² at the wheel
  profile_deceleration: 20.0     # rad/s²
  quick_stop_deceleration: 40.0  # rad/s²
  sync_rate: 100           # Hz
  drive_heartbeat_ms: 50   # the drives' heartbeat; lost after 3 periods
  controller_heartbeat_ms: 50    # ours; the drives quick-stop after 3 periods without it
  emulator: {motor_time_constant: 0.05, seed: 1}

runtime:
  planner_rate_hz: 10
  drive_rate_hz: 100
  lock_memory: false       # true on the robot (needs CAP_IPC_LOCK)
  threads:                 # SCHED_FIFO priority 1..99 (0 = normal scheduling) and CPU set;
    drive: {priority: 70, cpus: []}        # refused without CAP_SYS_NICE: one message, then normal scheduling
    planner: {priority: 60, cpus: []}
    estimation: {priority: 55, cpus: []}
    sim: {priority: 50, cpus: []}
