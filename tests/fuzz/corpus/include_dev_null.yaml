include: /dev/null
