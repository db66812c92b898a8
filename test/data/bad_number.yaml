pid:
  kp: fast
