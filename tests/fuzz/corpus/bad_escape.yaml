a: "\q \x4 \U0011FFFF"
