"""compose answers an object that is not an array."""

convention = "ZYX"


def compose(angles):
    return object()
