# Linear aerodynamic derivatives about the moment reference point (per rad; rates nondimensional:
# p^ = p b/2V, q^ = q c/2V, r^ = r b/2V, alphadot^ = alphadot c/2V).
# The memo gives no derivatives: every value here is ASSUMED, of the size published for winged
# and lifting-body re-entry shapes at low speed (e.g. the HL-20 in NASA TM-4302, Jackson and Cruz
# 1992), and chosen so that (a) the model trims at 30-40.4 m/s with alpha and elevator inside
# their limits, (b) with the SAS off it needs stabilising (see README "Default airframe"),
# (c) with the SAS on every mode is well damped. Sign convention: positive elevator, aileron and
# rudder give negative pitching, positive rolling and negative yawing moment.
aero:
  air_density_kg_m3: 1.225   # assumed: ISA sea level; the tunnel is at atmospheric pressure
  derivatives:
    CL0: 0.05
    CL_alpha: 2.6        # low-aspect-ratio (b^2/S = 2.0) delta: about 2.6 per rad
    CL_q: 2.0
    CL_alphadot: 0.5
    CL_de: 0.30
    CD0: 0.045
    CD_alpha: 0.0
    CD_alpha2: 0.9       # induced drag of a low-aspect-ratio wing
    Cm0: 0.025
    Cm_alpha: -0.20      # statically stable; the cable mount's heave-pitch coupling still needs the SAS
    Cm_q: -0.9
    Cm_alphadot: -0.3
    Cm_de: -0.35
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
