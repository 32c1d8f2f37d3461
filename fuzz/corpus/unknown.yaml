simulation:
  duraton: 3
