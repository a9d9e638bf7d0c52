# Tracker settings for ../shared/data/laser/general_tracking_moving_1 (768 beams,
# 0.35 deg, 7.5 Hz, moving base, no registered map), read by `carenav-eval tracking`
# for the data set folder of that name. Found by a coarse grid search on this very
# recording (so the figures are fitted, not held out); see README "Evaluating
# people tracking" for what they reach. Keys as in PeopleTrackerConfig; a section
# named after a tracker overrides the common keys for that tracker only.
# The free-space and cluster-centre keys (2026-12-22) were chosen on the first
# annotated half (scans 133-270) only, with the benchmark's scored sector; the
# second half is held out.
phd:
  extract_threshold: 0.8    # report a label only with most of a person's mass: fewer sliding tracks on walls
  clutter_intensity: 1.0    # per m² per scan: this scene's clusters are mostly structure and clutter
  birth_weight: 0.03        # a newborn needs several supporting scans
  p_survival: 0.95          # unsupported components fade within ~1 s (7.5 Hz)
# Free-space evidence: a cluster on cells the online grid has seen through is
# something that moved in (a walker showing no leg pattern); it may give a birth,
# and clutter is 50x less likely there than on unknown or occupied cells.
free_cluster_fraction: 0.5
free_cluster_birth_weight: 0.1
free_cluster_clutter_scale: 0.02
clusters:
  max_width: 0.45           # m: wall pieces wider than a person are not measurements
  tolerance: 0.5            # m: the two legs of a walking person stay one cluster
  min_points: 5
  centre_offset: 0.0        # m: the annotators clicked the visible surface, not the body centre
  sigma: 0.15               # m: the centre of a cluster of one or two legs is uncertain
static_grid:
  static_threshold: 2.0     # structure counts as static after ~6 scans of hits (the base moves)
nn_kalman:
  nn:
    min_hits: 6             # ~0.8 s of detections before a track is reported
    max_misses: 2
    gate: 4.0
