a: |
  x
  y
b: >-
  z
c: |2+
   w
