# Flaky sensors: the compass stops answering for a second, the ultrasonic goes quiet, the encoders stick.
faults:
  - {sensor: compass, kind: error, from_s: 10, to_s: 11}
  - {sensor: range, kind: none, from_s: 20, to_s: 25}
  - {sensor: encoders, kind: stuck, from_s: 30, to_s: 30.5}
