# 8 several sudden starts (config/maps/hall.yaml): the robot crosses the hall 14 m
# east past four people standing 1–2.2 m beside its line; each starts walking at
# full speed without warning: one along the robot's way beside its line (at a
# random time), three across it (two when the robot comes within a few metres,
# trigger_distance, one at a random time).
scenario:
  name: sudden_starts
  title: "8 several sudden starts"
  base: ../sim.yaml
  requires: []
map: ../maps/hall.yaml
duration_s: 50
start: {x: {uniform: [1.0, 1.5]}, y: {uniform: [5.7, 6.3]}, yaw_deg: 0}
goals: [{x: {uniform: [14.5, 15.0]}, y: {uniform: [5.7, 6.3]}}]
people:
  walkers:
    - {waypoints: [[5.0, 7.0], [15.0, 7.0]], speed: {uniform: [0.9, 1.2]}, start_delay_s: {uniform: [2, 4]}, offset: [{uniform: [-0.5, 0.5]}, {uniform: [0, 0.3]}]}
    - {waypoints: [[7.5, 4.0], [7.5, 10.0]], speed: {uniform: [1.0, 1.4]}, trigger_distance: {uniform: [3.5, 4.5]}, start_delay_s: {uniform: [0, 0.5]}, offset: [{uniform: [-0.5, 0.5]}, {uniform: [-0.3, 0]}]}
    - {waypoints: [[9.8, 8.2], [9.8, 1.5]], speed: {uniform: [1.0, 1.4]}, start_delay_s: {uniform: [6.5, 9.5]}, offset: [{uniform: [-0.4, 0.4]}, {uniform: [0, 0.3]}]}
    - {waypoints: [[13.0, 3.8], [13.0, 10.5]], speed: {uniform: [1.0, 1.4]}, trigger_distance: {uniform: [3.5, 4.5]}, start_delay_s: {uniform: [0, 0.5]}, offset: [{uniform: [-0.5, 0.5]}, {uniform: [-0.3, 0]}]}
