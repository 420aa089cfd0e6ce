# NAL 5% spaceplane model: mass properties and reference geometry.
# Positions are body axes (x nose, y right wing, z down) from the nose tip, in metres.
airframe:
  mass_kg: 30.0          # memo TM-705 sec. 1: "about 30 kg"
  length_m: 3.2          # memo sec. 1: overall length
  span_m: 1.49           # memo sec. 1: span, used as the reference span b
  # Assumed: planform area of a double-delta wing of 1.49 m span and ~1.5 m root chord; the memo
  # gives no reference area.
  area_m2: 1.10
  # Assumed: mean aerodynamic chord of that planform (2/3 of the root chord, rounded).
  chord_m: 0.95
  # Assumed: CM at 59 % of the length, typical of a winged re-entry shape balanced for low speed.
  cm_m: [-1.90, 0.0, 0.0]
  # Assumed: derivatives are quoted about the CM, so the reference point is the CM.
  moment_reference_m: [-1.90, 0.0, 0.0]
  # Assumed: a slender 3.2 m body of 30 kg with most of its mass along the fuselage:
  # Iyy ~ m L^2 / 17, Ixx from the 1.49 m wing, Izz ~ Ixx + Iyy; small Ixz from the wing sweep.
  inertia_kg_m2:
    Ixx: 1.4
    Iyy: 18.0
    Izz: 19.0
    Ixy: 0.0
    Ixz: -0.3
    Iyz: 0.0
