"""Demos that ``ais5000 demo [NAME]`` runs on built-in data.

Each entry maps a demo name to ``"module:function"``; the function takes the parsed
arguments (with ``.out`` the output folder and ``.json``) and returns an exit status.
The first entry is the default.
"""

DEMOS: dict[str, str] = {
    "erode": "host.morphology.demo:run",
    "match": "host.matching.demo:run",
    "detect": "host.photointerp.demo:run",
}
