include: [airframe.yaml, airframe.yaml]
