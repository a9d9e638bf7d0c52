# 4 zig-zag (config/maps/hall.yaml: free x 0–16, y 0–12, pillars at x 5 and 11,
# y 3.5 and 8.5): the robot crosses the hall 14 m east; a person ahead of it walks
# the same way zig-zagging 2 m from side to side across the robot's line, slowly
# enough that the robot must overtake.
scenario:
  name: zigzag
  title: "4 a person zig-zagging ahead"
  base: ../sim.yaml
  requires: []
map: ../maps/hall.yaml
duration_s: 50
start: {x: {uniform: [1.0, 1.5]}, y: {uniform: [5.7, 6.3]}, yaw_deg: 0}
goals: [{x: {uniform: [14.5, 15.0]}, y: {uniform: [5.7, 6.3]}}]
people:
  walkers:
    - {waypoints: [[3.5, 6.0], [5.0, 7.0], [6.5, 5.0], [8.0, 7.0], [9.5, 5.0], [11.0, 7.0], [12.5, 5.0], [14.0, 7.0], [14.6, 6.0]], speed: {uniform: [0.5, 0.8]}, start_delay_s: {uniform: [0, 2]}, offset: [{uniform: [0, 1.0]}, {uniform: [-0.3, 0.3]}]}
