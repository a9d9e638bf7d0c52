# 9 circle crossing, the CrowdNav "invisible robot" test (config/maps/square.yaml:
# free x −6–6, y −6–6): the robot and five people stand on a circle of radius 4 m
# around (0, 0); everyone heads for the opposite point. The people are social-force
# crowd agents: they avoid each other but do not see the robot (sees_robot: false).
# Positions are jittered ±0.3 m (start and goal independently).
scenario:
  name: circle_crossing
  title: "9 circle crossing: the robot and 5 people on a 4 m circle, people ignore the robot"
  base: ../sim.yaml
  requires: []
map: ../maps/square.yaml
duration_s: 30
start: {x: -4.0, y: {uniform: [-0.2, 0.2]}, yaw_deg: 0}
goals: [{x: 4.0, y: {uniform: [-0.2, 0.2]}}]
people:
  crowd:
    sees_robot: false
    agents:   # at 0°, 72°, 144°, 216°, 288° (the robot is at 180°)
      - {start: [{uniform: [3.7, 4.3]}, {uniform: [-0.3, 0.3]}], goal: [{uniform: [-4.3, -3.7]}, {uniform: [-0.3, 0.3]}], speed: {uniform: [0.8, 1.2]}, radius: 0.3, start_delay_s: {uniform: [0, 2.5]}}
      - {start: [{uniform: [0.94, 1.54]}, {uniform: [3.5, 4.1]}], goal: [{uniform: [-1.54, -0.94]}, {uniform: [-4.1, -3.5]}], speed: {uniform: [0.8, 1.2]}, radius: 0.3, start_delay_s: {uniform: [0, 2.5]}}
      - {start: [{uniform: [-3.54, -2.94]}, {uniform: [2.05, 2.65]}], goal: [{uniform: [2.94, 3.54]}, {uniform: [-2.65, -2.05]}], speed: {uniform: [0.8, 1.2]}, radius: 0.3, start_delay_s: {uniform: [0, 2.5]}}
      - {start: [{uniform: [-3.54, -2.94]}, {uniform: [-2.65, -2.05]}], goal: [{uniform: [2.94, 3.54]}, {uniform: [2.05, 2.65]}], speed: {uniform: [0.8, 1.2]}, radius: 0.3, start_delay_s: {uniform: [0, 2.5]}}
      - {start: [{uniform: [0.94, 1.54]}, {uniform: [-4.1, -3.5]}], goal: [{uniform: [-1.54, -0.94]}, {uniform: [3.5, 4.1]}], speed: {uniform: [0.8, 1.2]}, radius: 0.3, start_delay_s: {uniform: [0, 2.5]}}
