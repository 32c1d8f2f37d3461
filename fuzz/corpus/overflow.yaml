simulation: {duration: 1e400}
