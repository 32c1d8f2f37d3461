plant:
  friction:
    model: paper
    variation: {type: step, at: 2, factor: 1.5}
