pid:
  kp: 0.2
  kq: 0.1
