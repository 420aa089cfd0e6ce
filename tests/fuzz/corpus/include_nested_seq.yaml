include: [[airframe.yaml]]
