base: &b {x: 1}
d:
  <<: *b
  x: 2
