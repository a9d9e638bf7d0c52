# 1 corridor (config/maps/corridor.yaml: free x 0–24, y −1.2–1.2): the robot drives
# 20 m east along a 2.4 m corridor. Oncoming people keep to the robot's left
# (y ≈ +0.7), a slow person ambles ahead of it on its right (y ≈ −0.55): the robot
# must let two oncoming people pass, then overtake the slow one through the
# oncoming lane. Nobody reacts to the robot.
scenario:
  name: corridor
  title: "1 corridor: people walking towards and along the robot"
  base: ../sim.yaml
  requires: []
map: ../maps/corridor.yaml
duration_s: 60
start: {x: {uniform: [1.0, 1.5]}, y: {uniform: [-0.3, 0.3]}, yaw_deg: 0}
goals: [{x: {uniform: [21.0, 21.5]}, y: 0.0}]
people:
  walkers:
    # towards the robot, on its left
    - {waypoints: [[22.0, 0.7], [0.5, 0.7]], speed: {uniform: [0.8, 1.3]}, start_delay_s: {uniform: [0, 3]}, offset: [0, {uniform: [-0.1, 0.1]}]}
    # ahead of it, same way, slowly, on its right: to be overtaken
    - {waypoints: [[10.0, -0.55], [21.5, -0.55]], speed: {uniform: [0.3, 0.45]}, start_delay_s: {uniform: [0, 2]}, offset: [{uniform: [0, 2]}, {uniform: [-0.1, 0.1]}]}
    # towards the robot, on its left, a few seconds after the first
    - {waypoints: [[23.5, 0.7], [0.5, 0.7]], speed: {uniform: [0.9, 1.3]}, start_delay_s: {uniform: [4, 8]}, offset: [0, {uniform: [-0.1, 0.1]}]}
