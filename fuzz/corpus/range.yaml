sensors:
  encoder_counts: [0, -1]
