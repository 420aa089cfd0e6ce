include: fuzz.yaml
