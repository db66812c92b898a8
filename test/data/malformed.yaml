zem: {navigation_constant: 3.0
pid: [kp: 1
