# The tunnel, the cable mount and the envelope guard.
tunnel:
  # NAL large low-speed wind tunnel test section, 6.5 m wide by 5.5 m high.
  width_m: 6.5
  height_m: 5.5
  turbulence:
    # Assumed: free-stream turbulence of a large closed-circuit low-speed tunnel, about 0.3 %
    # per component, with a 0.5 m integral scale (a fraction of the honeycomb-to-model distance).
    intensity_pct: 0.3
    length_scale_m: 0.5
    update_s: 0.01       # gust samples, interpolated linearly between
cables:
  # `cables: {}` is a free body (verification runs), which needs initial_state.from: given.
  # Memo sec. 1, fig. 2: a front cable through the front fuselage stretched in the horizontal
  # plane between the side walls, a rear cable through the rear fuselage stretched vertically
  # between floor and ceiling. Anchors in the tunnel frame (x upstream, y right, z down, origin at
  # the tunnel centre); attachments from the nose tip in body axes (the CM is at x = -1.90 m).
  # Assumed geometry, chosen after linear analysis (docs/defaults.md "Default rig"): the front cable is
  # clamped to the model (kind: fixed, each side its own spring) at the CM station in the front
  # fuselage; the rear cable runs through an eyelet (kind: pulley), so the tail may slide up and
  # down it. A front cable far ahead of the CM with a sliding eyelet couples heave and pitch
  # through the lift slope into a flutter-like divergence of 2.5 1/s, which the memo's rig, flown
  # with the control OFF during every response test, clearly did not have.
  front:
    kind: fixed
    anchor1_m: [0.0, -3.25, 0.0]
    anchor2_m: [0.0, 3.25, 0.0]
    attach_m: [-1.90, 0.0, 0.0]
    # Assumed: the memo says pre-tension sets the motion range but gives no value. 2150 N gives
    # a transverse (heave and surge) stiffness 2 T0 / (W/2) of 1320 N/m at the model (a 3-4 mm
    # steel wire carries it with a wide margin). Raised from 1000 N (615 N/m), at which the
    # elevator cases' heave with the control OFF reached the envelope guard in mid-input (issue
    # 15); 1950 N kept them off it but, with CL_de at 0.30, left too little heave in the records
    # to tell q from alphadot (correlation 0.984 > 0.98, docs/analysis.md "Identification"). With the
    # elevator's own lift (aero.yaml CL_de) now putting heave in directly, 2150 N is what keeps
    # the SAS-on heave mode at zeta >= 0.2 at 40 m/s with fog_digital's delay (a softer cable
    # lowers it: docs/defaults.md "Default rig"). The cost: at 30 m/s the lift's heave damping is spread
    # over a stiffer spring, so the SAS-on heave mode's zeta falls (0.28 at 1000 N -> 0.21).
    pretension_N: 2150.0
    # Assumed: a steel cable with an in-line spring, stiffness set by the spring.
    stiffness_N_m: 2000.0
    damping_N_s_m: 20.0   # assumed: the spring's hysteresis
    # Optional, not set here: rest_length1_m / rest_length2_m [m], each segment's unstretched
    # length (kind: fixed; default: its length with the model at the tunnel centre, level, so
    # the pre-tension alone sets the force there). A pulley cable takes one rest_length_m for
    # both segments together (default: their summed length likewise).
  rear:
    kind: pulley
    anchor1_m: [-0.80, 0.0, -2.75]
    anchor2_m: [-0.80, 0.0, 2.75]
    attach_m: [-2.70, 0.0, 0.0]
    pretension_N: 300.0
    stiffness_N_m: 2000.0
    damping_N_s_m: 20.0
environment:
  # Standard gravity g_n (CGPM 1901; the default when this mapping is left out), along +z_T
  # (down). The tunnel's local gravity differs from it by well under 0.3 %. Must be >= 0: 0 is
  # a weightless verification run (config/verification/torque_free.yaml).
  gravity_mps2: 9.80665
envelope:
  # Optional, not set here: enabled (default true). false turns the hard limits and the guard
  # off, for verification runs only (a tumbling or falling body leaves any tunnel).
  # Assumed: the model must stay well clear of the walls and the cable anchors; the guard
  # re-engages a disengaged SAS at half of any limit, as the rig operator would. With the
  # default rig and airframe no Table 4 response case reaches it: over seeds 1-5 and the
  # default IMUs the largest SAS-off excursion is 0.57 of the guard threshold (elevator
  # doublets, heave), 0.56 (elevator 3211), 0.43 (elevator M-sequence), 0.55 (rudder, roll
  # angle), 0.25 (aileron), so every test keeps the control OFF through the input as the memo
  # flew it (docs/defaults.md "Default rig").
  position_limit_m: [0.6, 1.2, 1.2]
  attitude_limit_deg: [35.0, 25.0, 35.0]   # |phi|, |theta - theta_trim|, |psi|
  guard_fraction: 0.5
