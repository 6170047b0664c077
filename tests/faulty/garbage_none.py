"""decompose answers None (a forgotten return)."""

convention = "ZYX"


def decompose(matrix):
    return None
