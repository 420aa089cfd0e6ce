&k a: 1
