# The data-collection driver for the large mismatch (configs/mismatch_large.yaml): the
# nominal NMPC believing in 15-30 % less grip than its model has (the plant has 15 % less),
# so that it survives the laps it collects; otherwise as the default collection.
race:
  model_grip_scale: 0.8
randomisation:
  grip_scale_min: 0.7
  grip_scale_max: 0.85
