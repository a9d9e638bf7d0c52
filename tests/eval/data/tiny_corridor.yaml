# Test scenario: a short stretch of the ward's main corridor, one person walking
# towards the robot. Small and short so the determinism test stays fast.
scenario:
  name: tiny_corridor
  title: "test: short corridor, one person walking towards the robot, off-centre"
  base: ../../../config/sim.yaml
  requires: []
map: ../../../config/maps/ward.yaml
duration_s: 20
start: {x: {uniform: [2.0, 2.4]}, y: {uniform: [9.7, 10.3]}, yaw_deg: {normal: [0, 5]}}
goals: [{x: 7.0, y: 10.0}]
people:
  walkers:
    - {waypoints: [[9.0, {uniform: [10.5, 10.8]}], [1.0, {uniform: [10.5, 10.8]}]], speed: {uniform: [0.6, 1.0]}, start_delay_s: {uniform: [0, 2]}}
