include: ""
