base: &b {x: 1, y: [1, 2]}
copy: *b
