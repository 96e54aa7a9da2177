# The ideal robot: btnav's simulator as it always was. Every robot key at its default, written out so
# that this file says what "ideal" means. Use it to test the plan and the tree, not the robot.
robot:
  # motors and floor
  turn_rate_deg_s: 180       # rotation in place at PWM 1.0, proportional to PWM
  speed_cm_s: 100            # forward speed at PWM 1.0, proportional to PWM
  dead_band_pwm: 0           # every PWM turns the wheels
  accel_cm_s2: 0             # speed changes at once: no roll-on after a stop
  encoder_slip: 0
  drive_spread: 0
  drift_cm_per_m: 0          # matched wheels: a straight run stays straight
  turn_creep_cm: 0
  # compass
  compass_noise_deg: 0.5
  compass_bias_deg: 0
  compass_rate_hz: 0         # a fresh sample at every read
  compass_motor_deg: 0
  compass_field_sd_deg: 0    # a uniform field over the floor
  compass_field_cells: 3
  compass_hard_iron: [0, 0]
  compass_soft_iron: [1, 1]
  # ultrasonic
  range_noise_cm: 1.0
  range_far_noise_cm_per_m: 0
  range_dropout: 0
  range_ping_s: 0            # a fresh ping at every read
  range_median_of: 1
  range_min_cm: 0
  range_grazing_deg: 0       # every wall echoes
  person_echo_p: 1
  # encoders
  encoder_miss_rate: 0
  encoder_bounce_rate: 0
