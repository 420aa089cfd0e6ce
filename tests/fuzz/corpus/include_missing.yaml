include: [nope.yaml]
