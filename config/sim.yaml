# carenav — the main job's default: the simulated hospital ward (config/maps/ward.yaml).
# The robot starts at the west end of the main corridor and drives to the day room
# at the east end among seven people: two walking the corridor (towards the robot
# and ahead of it), one zig-zagging, one crossing at the cross corridor, one leaving
# a patient room, and two in the day room (one of them starts walking suddenly).
# Units are SI (m, s, rad/s) unless a key says otherwise (_deg, _hz).
mode: sim
seed: 1
duration_s: 120            # simulated seconds before the run counts as a timeout
map: maps/ward.yaml
start: {x: 2.0, y: 10.0, yaw_deg: 0}
goals:
  - {x: 37.0, y: 8.5}
patrol: false              # true: visit the goals in a loop until duration_s ends
stop_on_collision: true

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
  walkers:
    - {waypoints: [[28.0, 10.6], [3.0, 10.6]], speed: 1.1, loop: true, pause_s: 2}
    - {waypoints: [[6.0, 9.3], [29.0, 9.3]], speed: 0.6, start_delay_s: 1}
    - {waypoints: [[22.0, 9.2], [20.0, 10.8], [18.0, 9.2], [16.0, 10.8], [12.0, 9.5]], speed: 0.9}
    - {waypoints: [[15.2, 18.0], [15.2, 2.0]], speed: 1.0, loop: true, start_delay_s: 4}
    - {waypoints: [[8.0, 12.5], [8.0, 10.2], [20.0, 10.2]], speed: 0.8, start_delay_s: 6}
    - {waypoints: [[31.0, 7.0], [37.0, 12.0], [33.0, 12.5]], speed: 0.8, loop: true}
    - {waypoints: [[36.0, 9.5], [31.5, 10.0]], speed: 1.2, start_delay_s: 30}

estimation:
  costmap: {size_x: 8.0, size_y: 8.0, resolution: 0.05, inflation_radius: 0.6}

planner:
  global: {lookahead: 1.5, clearance_distance: 0.8, clearance_weight: 2.0}
  dwa: {nv: 15, nw: 21, horizon_s: 3.0, dt_s: 0.1, v_max: 0.8, w_max: 1.2, acc_v: 0.8, acc_w: 2.0}

runtime:
  planner_rate_hz: 10
  drive_rate_hz: 100
  lock_memory: false       # true on the robot (needs CAP_IPC_LOCK)
  threads:                 # SCHED_FIFO priority 1..99 (0 = normal scheduling) and CPU set;
    drive: {priority: 70, cpus: []}        # refused without CAP_SYS_NICE: one message, then normal scheduling
    planner: {priority: 60, cpus: []}
    estimation: {priority: 55, cpus: []}
    sim: {priority: 50, cpus: []}
