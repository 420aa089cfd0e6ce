airframe:
  mass_kg: 30
  length_m: 2
  span_m: 1
  area_m2: 0.5
  chord_m: 0.3
  cm_m: [0, 0, 0]
  moment_reference_m: [0, 0, 0]
  inertia_kg_m2: {Ixx: 1, Iyy: 1, Izz: 5}
