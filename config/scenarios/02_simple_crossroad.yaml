# 2 simple crossroad (config/maps/crossroad.yaml: east–west corridor x 0–20,
# y −1.4–1.4, north–south corridor x 8.6–11.4, y −9–9): the robot drives 18 m east
# straight through the crossing while two people cross it from the north and the
# south: the first is timed to pass 1–4 s ahead of the robot, the second to pass
# just behind it (or, when the robot is slow, in front of it).
scenario:
  name: simple_crossroad
  title: "2 simple crossroad: two people crossing"
  base: ../sim.yaml
  requires: []
map: ../maps/crossroad.yaml
duration_s: 50
start: {x: {uniform: [1.0, 1.5]}, y: {uniform: [-0.3, 0.3]}, yaw_deg: 0}
goals: [{x: {uniform: [18.5, 19.0]}, y: 0.0}]
people:
  walkers:
    # north to south, on the west half of the crossing
    - {waypoints: [[9.6, 8.5], [9.6, -8.5]], speed: {uniform: [0.9, 1.2]}, start_delay_s: {uniform: [0.5, 1.5]}, offset: [{uniform: [-0.4, 0.4]}, 0]}
    # south to north, on the east half
    - {waypoints: [[10.4, -8.5], [10.4, 8.5]], speed: {uniform: [0.8, 1.1]}, start_delay_s: {uniform: [9, 12]}, offset: [{uniform: [-0.4, 0.4]}, 0]}
