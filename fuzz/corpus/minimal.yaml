simulation:
  duration: 5
