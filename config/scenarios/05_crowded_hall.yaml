# 5 crowded hall (config/maps/hall.yaml: free x 0–16, y 0–12, pillars at x 5 and
# 11, y 3.5 and 8.5): the robot crosses the hall 14 m east among 16 people: two
# pairs standing and talking off its line, two strolling in loops along the long
# walls, and ten social-force crowd agents (they avoid each other, the pillars and
# the walls, but not the robot): five crossing the hall north–south once, three
# walking along it towards the robot and one its way, one diagonally.
scenario:
  name: crowded_hall
  title: "5 crowded hall: 16 people"
  base: ../sim.yaml
  requires: []
map: ../maps/hall.yaml
duration_s: 60
start: {x: {uniform: [1.0, 1.5]}, y: {uniform: [5.7, 6.3]}, yaw_deg: 0}
goals: [{x: {uniform: [14.5, 15.0]}, y: {uniform: [5.7, 6.3]}}]
people:
  walkers:
    - {waypoints: [[3.8, 9.6]], offset: [{uniform: [-0.3, 0.3]}, {uniform: [-0.3, 0.3]}]}   # a pair talking
    - {waypoints: [[4.5, 9.9]], offset: [{uniform: [-0.3, 0.3]}, {uniform: [-0.3, 0.3]}]}
    - {waypoints: [[11.8, 2.3]], offset: [{uniform: [-0.3, 0.3]}, {uniform: [-0.3, 0.3]}]}  # another pair
    - {waypoints: [[12.5, 2.0]], offset: [{uniform: [-0.3, 0.3]}, {uniform: [-0.3, 0.3]}]}
    - {waypoints: [[2.0, 10.8], [14.0, 10.8]], speed: {uniform: [0.5, 0.9]}, loop: true, pause_s: {uniform: [0, 3]}, offset: [0, {uniform: [-0.3, 0.3]}]}
    - {waypoints: [[14.0, 1.2], [2.0, 1.2]], speed: {uniform: [0.5, 0.9]}, loop: true, pause_s: {uniform: [0, 3]}, offset: [0, {uniform: [-0.3, 0.3]}]}
  crowd:
    agents:
      # north <-> south once each (they stay at the far wall), spread along the hall and in time
      - {start: [{uniform: [2.5, 3.5]}, 11.3], goal: [{uniform: [2.5, 3.5]}, 0.7], speed: {uniform: [0.6, 1.0]}, start_delay_s: {uniform: [0, 6]}, then: stop}
      - {start: [{uniform: [6.5, 7.5]}, 0.7], goal: [{uniform: [6.5, 7.5]}, 11.3], speed: {uniform: [0.6, 1.0]}, start_delay_s: {uniform: [0, 6]}, then: stop}
      - {start: [{uniform: [8.5, 9.5]}, 11.3], goal: [{uniform: [8.5, 9.5]}, 0.7], speed: {uniform: [0.6, 1.0]}, start_delay_s: {uniform: [3, 9]}, then: stop}
      - {start: [{uniform: [12.5, 13.5]}, 0.7], goal: [{uniform: [12.5, 13.5]}, 11.3], speed: {uniform: [0.6, 1.0]}, start_delay_s: {uniform: [6, 12]}, then: stop}
      - {start: [{uniform: [14.0, 15.0]}, 11.3], goal: [{uniform: [14.0, 15.0]}, 0.7], speed: {uniform: [0.6, 1.0]}, start_delay_s: {uniform: [0, 12]}, then: stop}
      # along the hall: towards the robot beside its line, and its way
      - {start: [15.3, {uniform: [7.3, 7.8]}], goal: [0.7, {uniform: [7.3, 7.8]}], speed: {uniform: [0.6, 1.0]}, start_delay_s: {uniform: [0, 3]}, then: loop}
      - {start: [15.3, {uniform: [4.2, 4.7]}], goal: [0.7, {uniform: [4.2, 4.7]}], speed: {uniform: [0.6, 1.0]}, start_delay_s: {uniform: [3, 8]}, then: loop}
      - {start: [15.3, {uniform: [9.3, 9.8]}], goal: [0.7, {uniform: [2.6, 3.0]}], speed: {uniform: [0.6, 1.0]}, start_delay_s: {uniform: [8, 14]}, then: loop}
      - {start: [{uniform: [1.0, 2.0]}, {uniform: [8.8, 9.4]}], goal: [15.3, {uniform: [8.8, 9.4]}], speed: {uniform: [0.5, 0.7]}, start_delay_s: {uniform: [0, 2]}, then: stop}
      # diagonally, from the north-west corner to the south-east
      - {start: [{uniform: [0.8, 1.5]}, {uniform: [10.5, 11.2]}], goal: [{uniform: [14.5, 15.2]}, {uniform: [0.8, 1.5]}], speed: {uniform: [0.6, 1.0]}, start_delay_s: {uniform: [0, 4]}, then: stop}
