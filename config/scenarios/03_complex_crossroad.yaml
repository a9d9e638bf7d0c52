# 3 complex crossroad (config/maps/crossroad.yaml): the robot comes from the west
# and turns left (north) at the crossing. One person walks the robot's way ahead of
# it (east, then north), one comes down the north corridor towards it (on its
# right there), and one comes from the east along the far side of the east–west
# corridor, through the crossing, about when the robot turns.
scenario:
  name: complex_crossroad
  title: "3 complex crossroad: three people, one walking the robot's way"
  base: ../sim.yaml
  requires: []
map: ../maps/crossroad.yaml
duration_s: 50
start: {x: {uniform: [1.0, 1.5]}, y: {uniform: [-0.3, 0.3]}, yaw_deg: 0}
goals: [{x: {uniform: [9.6, 10.4]}, y: {uniform: [7.5, 8.0]}}]
people:
  walkers:
    # the robot's way, ahead of it: east along the corridor, then north
    - {waypoints: [[3.0, -0.3], [9.8, -0.3], [9.8, 8.4]], speed: {uniform: [0.45, 0.65]}, start_delay_s: {uniform: [0, 2]}, offset: [{uniform: [0, 0.8]}, {uniform: [-0.3, 0.3]}]}
    # down the north corridor, towards the robot, then on south
    - {waypoints: [[10.6, 8.6], [10.6, -8.6]], speed: {uniform: [0.8, 1.2]}, start_delay_s: {uniform: [4, 8]}, offset: [{uniform: [0, 0.4]}, 0]}
    # from the east through the crossing, towards the robot, on the south side
    - {waypoints: [[19.5, -0.75], [0.5, -0.75]], speed: {uniform: [0.9, 1.3]}, start_delay_s: {uniform: [0, 4]}, offset: [0, {uniform: [-0.3, 0.2]}]}
