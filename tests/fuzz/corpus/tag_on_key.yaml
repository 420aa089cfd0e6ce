!!str a: 1
