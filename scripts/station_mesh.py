#!/usr/bin/env python3
"""Writes scenarios/space/station.obj, the example station of docs/space.md
(*Structures from a mesh*): three box modules, two solar-array wings and the
yoke plate under them that bridges the wings' gap, in
the Hill frame of the shipped space scenarios (x along-track, y cross-track,
z radial up, metres), with the tether's deployer at the origin, clear of
every panel.

    python3 scripts/station_mesh.py            # rewrites the file
    python3 scripts/station_mesh.py --check    # fails if the file differs

| object          | what                        | x, m        | y, m          | z, m     |
|-----------------|-----------------------------|-------------|---------------|----------|
| core            | box module 12 x 4 x 4 m     | -14 ... -2  | -2 ... 2      | -2 ... 2 |
| node            | box module 4 x 4 x 4 m      | -19 ... -15 | -2 ... 2      | -2 ... 2 |
| lab             | box module 6 x 4 x 4 m      | -11 ... -5  | 3 ... 7       | -2 ... 2 |
| yoke            | flat plate 2 x 6 m          | 7 ... 9     | -3 ... 3      | 8.5      |
| wing-port       | flat wing 30 x 12 m         | -5 ... 25   | -12.8 ... -0.8| 9        |
| wing-starboard  | flat wing 30 x 12 m         | -5 ... 25   | 0.8 ... 12.8  | 9        |

The modules stand 1 m apart (the hatches and tunnels between them, and the
wings' mast, are not modelled); the wings leave a 1.6 m gap over the
deployer, as in skip-rope-retrieval.toml, bridged 7 m ahead by the yoke,
0.5 m below them. Every face is a quad with its
corners counter-clockwise seen from outside (outward normals); the wings
are one quad each, written as two triangles sharing a diagonal so that
the reader merges them back into one panel (docs/space.md).
"""
import sys
from pathlib import Path

OUT = Path(__file__).resolve().parent.parent / "scenarios" / "space" / "station.obj"

BOXES = [
    ("core", (-14, -2), (-2, 2), (-2, 2)),
    ("node", (-19, -15), (-2, 2), (-2, 2)),
    ("lab", (-11, -5), (3, 7), (-2, 2)),
]
WINGS = [
    ("wing-port", (-5, 25), (-12.8, -0.8), 9),
    ("wing-starboard", (-5, 25), (0.8, 12.8), 9),
]
# The yoke: a flat plate 0.5 m under the wings, bridging their gap.
PLATES = [("yoke", (7, 9), (-3, 3), 8.5)]


def fmt(x):
    return f"{x:g}"


def main():
    lines = [
        "# Example station for tether (docs/space.md, Structures from a mesh).",
        "# Written by scripts/station_mesh.py: edit that script, not this file.",
        "# Hill frame, metres: x along-track, y cross-track, z radial (up).",
    ]
    n = 0  # vertices so far

    def vertices(points):
        for p in points:
            lines.append("v " + " ".join(fmt(c) for c in p))

    for name, (x0, x1), (y0, y1), (z0, z1) in BOXES:
        lines.append(f"o {name}")
        corners = [
            (x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
            (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1),
        ]
        vertices(corners)
        # Six faces, counter-clockwise seen from outside.
        faces = [
            (1, 4, 3, 2),  # bottom, z = z0, normal -z
            (5, 6, 7, 8),  # top, z = z1, normal +z
            (1, 2, 6, 5),  # y = y0, normal -y
            (3, 4, 8, 7),  # y = y1, normal +y
            (2, 3, 7, 6),  # x = x1, normal +x
            (1, 5, 8, 4),  # x = x0, normal -x
        ]
        for f in faces:
            lines.append("f " + " ".join(str(n + i) for i in f))
        n += 8
    for name, (x0, x1), (y0, y1), z in WINGS:
        lines.append(f"o {name}")
        vertices([(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)])
        # One rectangle as two triangles (merged back into one panel).
        lines.append(f"f {n + 1} {n + 2} {n + 3}")
        lines.append(f"f {n + 1} {n + 3} {n + 4}")
        n += 4
    for name, (x0, x1), (y0, y1), z in PLATES:
        lines.append(f"o {name}")
        vertices([(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)])
        lines.append(f"f {n + 1} {n + 2} {n + 3} {n + 4}")
        n += 4
    text = "\n".join(lines) + "\n"
    if "--check" in sys.argv:
        if OUT.read_text() != text:
            sys.exit(f"{OUT} differs from what {__file__} writes")
        return
    OUT.write_text(text)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
