# Test scenario: a person crossing the corridor ahead of the robot, from either
# side (choice), pausing a whole number of seconds (uniform_int).
scenario:
  name: tiny_crossing
  title: "test: one person crossing ahead"
  base: ../../../config/sim.yaml
map: ../../../config/maps/ward.yaml
duration_s: 20
start: {x: 2.2, y: 10.0, yaw_deg: 0}
goals: [{x: {uniform: [6.5, 7.0]}, y: 10.0}]
people:
  walkers:
    - choice:
        - {waypoints: [[5.0, 9.0], [5.0, 11.0]], speed: 0.7, pause_s: {uniform_int: [0, 2]}, loop: true}
        - {waypoints: [[5.0, 11.0], [5.0, 9.0]], speed: 0.7, pause_s: {uniform_int: [0, 2]}, loop: true}
