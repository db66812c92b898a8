waypoints:
  - {offset_from_dock: {x: 0, y: 0, z: 2}, threshold_m: 1.0, law: pid}
  - {offset_from_dock: {x: 0, y: 0, z: 0}, threshold_m: 0.5, law: lqr}
