"""Says hostile text: decompose raises with terminal escapes (an OSC title change, BEL, a colour),
HTML, Markdown table syntax and a bidi override in its message; compose returns that text (a
string, garbage). Self-contained: the tests copy it under a hostile file name."""

convention = "ZYX"

HOSTILE = "\x1b]0;pwned\x07\x1b[31m <script>alert(1)</script>|x|`y` \u202eevil\u202c [link](http://x) ![i](y)"


def compose(angles):
    return HOSTILE


def decompose(matrix):
    raise RuntimeError(HOSTILE)
