a: !!str 1
