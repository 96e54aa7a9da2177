# An empty world with perfect sensors: the run must follow the plan exactly.
robot: {compass_noise_deg: 0, range_noise_cm: 0, range_dropout: 0}
