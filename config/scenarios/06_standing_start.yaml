# 6 standing person starts walking (config/maps/hall.yaml): the robot crosses the
# hall 14 m east. A person stands 3 m north of its line and starts to walk south
# across it when the robot comes within trigger_distance; a second person stands
# south of the line further on and does the same northwards.
scenario:
  name: standing_start
  title: "6 a standing person starts walking across the robot's path as it approaches"
  base: ../sim.yaml
  requires: []
map: ../maps/hall.yaml
duration_s: 50
start: {x: {uniform: [1.0, 1.5]}, y: {uniform: [5.7, 6.3]}, yaw_deg: 0}
goals: [{x: {uniform: [14.5, 15.0]}, y: {uniform: [5.7, 6.3]}}]
people:
  walkers:
    - {waypoints: [[7.0, 9.0], [7.0, 1.0]], speed: {uniform: [1.0, 1.4]}, trigger_distance: {uniform: [4.8, 5.8]}, start_delay_s: {uniform: [0, 0.5]}, offset: [{uniform: [-1.0, 1.0]}, {uniform: [-0.5, 0.5]}]}
    - {waypoints: [[12.0, 2.5], [12.0, 11.0]], speed: {uniform: [1.0, 1.4]}, trigger_distance: {uniform: [4.8, 5.6]}, start_delay_s: {uniform: [0, 0.5]}, offset: [{uniform: [0.0, 0.8]}, {uniform: [-0.5, 0.3]}]}
