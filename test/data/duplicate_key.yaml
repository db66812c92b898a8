pid:
  kp: 0.2
  ki: 0.01
  kp: 0.5
