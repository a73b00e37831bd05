# The data-collection driver for the large mismatch (configs/mismatch_large.yaml): the
# nominal NMPC believing in 15-30 % less grip than its model has (the plant has 15 % less),
# and with reference lines shifted by at most 0.3 m (0.5 by default: with the plant's
# understeer that puts it on the edge), so that it survives the laps it collects; otherwise
# as the default collection.
race:
  model_grip_scale: 0.8
randomisation:
  grip_scale_min: 0.7
  grip_scale_max: 0.85
  line_offset_max_m: 0.3
