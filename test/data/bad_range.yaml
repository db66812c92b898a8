pid:
  kp: -0.2
