# 7 a person changes direction (config/maps/hall.yaml): the robot crosses the hall
# 14 m east. A person walks towards it parallel to its line and turns south across
# it in front of the robot; a second one walks north towards the line and turns
# back just before it.
scenario:
  name: direction_change
  title: "7 a person who changes direction"
  base: ../sim.yaml
  requires: []
map: ../maps/hall.yaml
duration_s: 50
start: {x: {uniform: [1.0, 1.5]}, y: {uniform: [5.7, 6.3]}, yaw_deg: 0}
goals: [{x: {uniform: [14.5, 15.0]}, y: {uniform: [5.7, 6.3]}}]
people:
  walkers:
    - {waypoints: [[15.3, 7.4], [10.0, 7.4], [10.0, 0.8]], speed: {uniform: [0.8, 1.2]}, start_delay_s: {uniform: [0, 2]}, offset: [{uniform: [-1.5, 0.2]}, {uniform: [-0.3, 0.3]}]}
    - {waypoints: [[3.8, 1.0], [3.8, 4.9], [1.8, 1.0]], speed: {uniform: [0.8, 1.2]}, start_delay_s: {uniform: [0, 1.5]}, offset: [{uniform: [-0.5, 0.3]}, {uniform: [-0.3, 0.2]}]}
