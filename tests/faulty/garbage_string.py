"""decompose answers a string."""

convention = "ZYX"


def decompose(matrix):
    return "yaw pitch roll"
