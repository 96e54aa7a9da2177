# Cheap sensors: a noisy, biased compass and an ultrasonic that misses one ping in ten.
robot: {compass_noise_deg: 1.0, compass_bias_deg: 0.5, range_noise_cm: 3.0, range_dropout: 0.1}
