include: airframe.yaml
airframe: {}
