# carenav — hardware-in-loop bench: the controller drives its wheels over a
# virtual CAN bus served by carenav-canbus, to drives emulated by a separate
# carenav-drive-emulator process (nodes 1 and 2), with the simulated ward for the
# laser and the robot's body (the body moves as the drives' feedback says).
#   carenav-canbus --socket /run/carenav/canbus.sock &
#   carenav-drive-emulator --bus virtual:/run/carenav/canbus.sock --nodes 1,2 --control /run/carenav/drives.ctl &
#   carenav --config config/hil.yaml --realtime
# (config/carenav-canbus.service and config/carenav-drive-emulator.service run the first two.)
# A shorter mission than sim.yaml and nobody about: this bench tests the drive
# path, not the planner.
mode: sim
seed: 1
duration_s: 60             # seconds before the run counts as a timeout
map: maps/ward.yaml
start: {x: 2.0, y: 10.0, yaw_deg: 0}
goals:
  - {x: 9.0, y: 10.0}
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
  walkers: []

estimation:
  people_tracker:          # the standing mode, as in sim.yaml (README, Configuration: phd.stop_rate)
    phd: {stop_rate: 0.2, start_rate: 0.5, max_components: 512}
  odometry: {alpha_trans: 0.005, alpha_rot: 0.01}
  costmap: {size_x: 8.0, size_y: 8.0, resolution: 0.05, inflation_radius: 0.6}

planner:
  global: {lookahead: 1.5, clearance_distance: 0.8, clearance_weight: 2.0, blocked_cycles_to_replan: 10}
  dwa: {nv: 15, nw: 21, horizon_s: 3.0, dt_s: 0.1, v_max: 0.8, w_max: 1.2, acc_v: 0.8, acc_w: 2.0}

drives:                    # CiA 402 wheel drives on CAN (DESIGN §3)
  backend: can             # can | direct (simulated wheels without a bus: planner tests only)
  bus: virtual:/run/carenav/canbus.sock   # the carenav-canbus hub
  left_node_id: 1
  right_node_id: 2
  operation_mode: 3        # 3 profile velocity, 9 cyclic synchronous velocity
  counts_per_rev: 4096     # motor encoder increments per revolution
  gear_motor_revs: 16      # gear ratio 16:1
  profile_acceleration: 20.0     # rad/s² at the wheel
  profile_deceleration: 20.0     # rad/s²
  quick_stop_deceleration: 40.0  # rad/s²
  sync_rate: 100           # Hz
  # Heartbeats: lost after 3 periods. 100 ms rather than sim.yaml's 50 ms: on a
  # bench PC the three processes run without real-time priority, and a 150 ms
  # scheduling stall of any of them must not read as a lost drive.
  drive_heartbeat_ms: 100        # the drives'
  controller_heartbeat_ms: 100   # ours; the drives quick-stop after 3 periods without it

runtime:
  planner_rate_hz: 10
  drive_rate_hz: 100
  lock_memory: false       # true on the robot (needs CAP_IPC_LOCK)
  threads:                 # SCHED_FIFO priority 1..99 (0 = normal scheduling) and CPU set;
    drive: {priority: 0, cpus: []}        # refused without CAP_SYS_NICE: one message, then normal scheduling
    planner: {priority: 0, cpus: []}
    estimation: {priority: 0, cpus: []}
    sim: {priority: 0, cpus: []}
