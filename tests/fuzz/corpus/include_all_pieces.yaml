include: [airframe.yaml, aero.yaml, rig.yaml, actuators.yaml, control.yaml, sensors.yaml, run.yaml, cases.yaml]
