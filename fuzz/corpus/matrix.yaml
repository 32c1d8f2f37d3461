controller:
  gains:
    K_D: [[100, 1], [1, 10]]
    Gamma1: [0.2, 0.8, 0.6, 0.3]
