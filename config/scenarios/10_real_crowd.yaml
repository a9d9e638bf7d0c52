# 10 real crowd (config/maps/eth_open.yaml: free x 0–24, y 0–18): the people of the
# ETH (BIWI) recording, ${data}/pedestrians/biwi_eth.csv, replayed translated by
# (+8.5, +4.0) m so the scene fits the open area; they walk mostly east–west in a
# band at y 5–12. The robot crosses the band from south to north. Each episode
# replays a different 40 s window of the recording (time_start_s), so only the
# tracks inside it are loaded (window_s); up to 128 of them (max_people). Recorded people do not react to the robot.
scenario:
  name: real_crowd
  title: "10 real crowd: ETH pedestrians replayed, the robot crossing the scene"
  base: ../sim.yaml
  requires: [pedestrians/biwi_eth.csv]
map: ../maps/eth_open.yaml
duration_s: 45
start: {x: {uniform: [9.0, 15.0]}, y: 2.0, yaw_deg: 90}
goals: [{x: {uniform: [9.0, 15.0]}, y: 16.0}]
people:
  max_people: 128   # the busiest 45 s windows of biwi_eth hold more than the default 64 tracks
  replays:
    - {file: "${data}/pedestrians/biwi_eth.csv", translation: [8.5, 4.0], time_start_s: {uniform: [0, 720]}, time_offset_s: 0, window_s: 45}
