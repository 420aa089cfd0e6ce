# Linear aerodynamic derivatives about the moment reference point (per rad; rates nondimensional:
# p^ = p b/2V, q^ = q c/2V, r^ = r b/2V, alphadot^ = alphadot c/2V).
# The memo gives no derivatives: every value here is ASSUMED, of the size published for winged
# and lifting-body re-entry shapes at low speed (e.g. the HL-20 in NASA TM-4302, Jackson and Cruz
# 1992), and chosen so that (a) the model trims at 30-40.4 m/s with alpha and elevator inside
# their limits, (b) with the SAS off it needs stabilising (see docs/defaults.md "Default airframe"),
# (c) with the SAS on every mode is well damped. Sign convention: positive elevator, aileron and
# rudder give negative pitching, positive rolling and negative yawing moment.
aero:
  air_density_kg_m3: 1.225   # assumed: ISA sea level; the tunnel is at atmospheric pressure
  # Optional, not set here: enabled (default true). false removes every aerodynamic force and
  # moment, for verification runs against analytic solutions (config/verification/,
  # docs/verification.md).
  derivatives:
    CL0: 0.05
    # Low-aspect-ratio (b^2/S = 2.0) delta: slender-wing theory gives pi A / 2 = 3.1 per rad,
    # taken as it stands (the body's lift and the leading-edge vortices' offset what thickness
    # loses). Was 2.6, then 2.9: the lift slope is what damps heave on the cables, and with the
    # stiffer front cable (rig.yaml) less left the SAS-on heave mode at 30 m/s below zeta 0.2.
    CL_alpha: 3.1
    CL_q: 2.0
    CL_alphadot: 0.5
    # The elevon's lift: thin-aerofoil theory puts a 15-25 % chord flap's lift 0.17-0.20 chord
    # behind the aerodynamic centre; with Cm_de below that makes CL_de = 0.6 (the lift 0.29 m,
    # 0.31 chord, behind the CM; the AC is 0.09 chord behind it), 0.010 per deg, the size of the
    # HL-20's elevons. Was 0.30 (the lift put 0.6 m behind the CM): the elevator's direct lift is
    # what puts heave into the response records independently of the pitch, so that q and
    # alphadot stay separable (correlation 0.976, was 0.984 against the estimator's 0.98 limit).
    CL_de: 0.60
    CD0: 0.045
    CD_alpha: 0.0
    CD_alpha2: 0.9       # induced drag of a low-aspect-ratio wing
    Cm0: 0.025
    # Statically stable, static margin -Cm_alpha/CL_alpha = 9.0 % of the chord (was -0.20, 7.7 %);
    # the cable mount's heave-pitch coupling still needs the SAS (docs/defaults.md "Default airframe").
    # Raised with Cm_de lowered so that an elevator input pitches the model by 0.66 of its
    # deflection (was 1.75) with the control OFF.
    Cm_alpha: -0.28
    # Was -0.9: the 1.3 m of body aft of the CM adds to the delta wing's own pitch damping. With
    # the changes above it keeps the free (SAS-off) heave-pitch oscillation near neutral at the
    # response tests' 35 m/s (zeta -0.003) instead of diverging at 0.18 1/s.
    Cm_q: -1.15
    Cm_alphadot: -0.3
    # The elevon's lift (CL_de) is carried by the wing ahead of the hinge, centred about 0.29 m
    # behind the CM: Cm_de = -CL_de * 0.29 / c = -0.185. Was -0.35 (the lift at the hinge line,
    # 1.1 m aft), which pitched the free model 7 deg for a 4 deg doublet (issue 15).
    Cm_de: -0.185
    CY_beta: -0.30
    CY_p: 0.0
    CY_r: 0.25
    CY_da: 0.0
    CY_dr: 0.15
    Cl_beta: -0.09
    Cl_p: -0.22
    Cl_r: 0.08
    Cl_da: 0.10
    Cl_dr: 0.02
    Cn_beta: 0.10
    Cn_p: -0.04
    Cn_r: -0.06
    Cn_da: -0.008
    Cn_dr: -0.10
