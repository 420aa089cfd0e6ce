include:
