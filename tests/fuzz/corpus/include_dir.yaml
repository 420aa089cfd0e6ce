include: .
