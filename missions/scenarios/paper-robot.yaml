# The paper's robot as well as the paper and the parts' datasheets describe it: a Raspberry Pi B+ on two
# geared DC motors through an L298N, an HMC5883L compass, an HC-SR04 in front, slotted-disc encoders.
# Each number says where it comes from; "assumed" marks the few the sources leave open (chosen on the
# mild side). Sources: the paper (shared/PAPER.md), shared/HARDWARE.md, the review
# shared/reviews/paper-and-hardware.md (B1-B13), the HMC5883L and HC-SR04 datasheets, gpiozero 2.0.1.
robot:
  # motors and floor
  turn_rate_deg_s: 180       # btnav's default: the paper gives no speeds
  speed_cm_s: 100            # btnav's default: the paper gives no speeds
  dead_band_pwm: 0.2         # the paper turns at PWM 30, so it is below 0.3; gear motors on an L298N: 0.2-0.35 (review B1)
  accel_cm_s2: 900           # assumed: rolls on 1.4 cm from 50 cm/s; small robots coast 1-5 cm (review B2)
  encoder_slip: 0.015        # the paper: 47-51.5 cm for a 50 cm command, mean 49.25 cm, 1.5 % short
  drive_spread: 0.023        # the paper: 47-51.5 cm taken as +-2 SD of 49.25 cm
  drift_cm_per_m: 11         # the paper: 3-8 cm off the line per ~50 cm (6-16 cm/m); the middle
  turn_creep_cm: 1           # assumed: a caster dragging through a quarter turn
  # compass
  compass_noise_deg: 1.0     # HMC5883L datasheet: 1-2 deg heading accuracy
  compass_bias_deg: 0        # the bearings are measured on site with this compass (the paper's set-up)
  compass_rate_hz: 15        # HMC5883L datasheet: 15 Hz at power-on, what the paper's robot ran (btnav's driver now sets 30)
  compass_motor_deg: 2       # assumed: a compass a few cm above the motors' wires
  compass_field_sd_deg: 2    # assumed: a building's field varies by degrees from place to place (review B3)
  compass_field_cells: 3     # assumed: about 2 m between changes
  # ultrasonic
  range_noise_cm: 1.0        # HC-SR04 datasheet 3 mm, plus edge-timing jitter of Python callbacks (HARDWARE.md)
  range_far_noise_cm_per_m: 5  # the paper: readings beyond 100 cm were not accurate (how much: assumed)
  range_dropout: 0.02        # assumed: an occasional lost echo
  range_ping_s: 0.06         # gpiozero DistanceSensor: a ping every 60 ms (HARDWARE.md; review B6)
  range_median_of: 3         # btnav's HC-SR04 driver: queue_len 3, the median of the last three
  range_min_cm: 2            # HC-SR04 datasheet: 2 cm - 4 m
  range_grazing_deg: 45      # assumed: smooth walls more than 45 deg off square glance the sound away
  person_echo_p: 0.8         # assumed: clothes absorb some pings
  # encoders
  encoder_miss_rate: 0.002   # assumed: a Python callback now and then too late (HARDWARE.md)
  encoder_bounce_rate: 0.005 # assumed: slotted discs without debounce chatter (review B11)
