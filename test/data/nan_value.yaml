zem:
  navigation_constant: .nan
