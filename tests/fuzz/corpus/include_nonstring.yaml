include: {a: 1}
