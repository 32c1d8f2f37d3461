 [a, b], b]
