a: !include other.yaml
