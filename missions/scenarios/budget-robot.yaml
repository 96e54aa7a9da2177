# A cheap robot in a steel building: weak motors with a wide dead band, a lot of coast, a compass near
# the motors in a field that steel shelving bends by several degrees, worn tyres that slip, a chattering
# encoder. Nothing here is measured: it is the pessimistic end of each range the paper-robot profile cites.
robot:
  # motors and floor
  dead_band_pwm: 0.25        # turning at PWM 0.3 is barely above it
  accel_cm_s2: 300           # rolls on ~3.6 cm after each stop
  encoder_slip: 0.04
  drive_spread: 0.05
  drift_cm_per_m: 16         # the paper's worst: 8 cm off the line per 50 cm
  turn_creep_cm: 2
  # compass
  compass_noise_deg: 2.0
  compass_bias_deg: 0
  compass_rate_hz: 15
  compass_motor_deg: 5
  compass_field_sd_deg: 5
  compass_field_cells: 1.5
  # ultrasonic
  range_noise_cm: 2.0
  range_far_noise_cm_per_m: 10
  range_dropout: 0.05
  range_ping_s: 0.06
  range_median_of: 3
  range_min_cm: 2
  range_grazing_deg: 50
  person_echo_p: 0.6
  # encoders
  encoder_miss_rate: 0.01
  encoder_bounce_rate: 0.02
