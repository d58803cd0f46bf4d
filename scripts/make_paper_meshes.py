#!/usr/bin/env python3
"""Writes the OBJ meshes of the paper scenes (scenes/meshes/paper_scene_*.obj).

The paper (Zhang et al., CCDC 2017) only draws its cubic buildings in figures, so the layouts
are this project's: boxes placed so that the straight line from start to goal is blocked and the
optimum must detour. One OBJ object per building; Z up, metres. Rerun after editing a layout.
"""
import pathlib

SCENES = {
    # map 75 x 120 x 40 (E 30..105, N -60..60); start (65, -60, 0), goal (98, 50, 10).
    # The start sits in a pocket (b5 north of it, b6 east, both to the 40 m ceiling) open to
    # the west: a short horizon sees no way out that lowers the cost and is trapped (N <= 5).
    # A wall from the floor to the ceiling (b1 + b2, E 30..94) leaves a narrow gap at the east
    # edge, and a 30 m block (b3) stands before the goal; b4 is low. M* = 16 > M_min = 13.
    "paper_scene_one": [
        ("b1", (30, -15, 0), (62, -3, 40)),
        ("b2", (62, -15, 0), (94, -3, 40)),
        ("b3", (70, 20, 0), (105, 32, 22)),
        ("b4", (40, 25, 0), (55, 40, 15)),
        ("b5", (60, -50, 0), (80, -44, 40)),
        ("b6", (80, -60, 0), (88, -44, 40)),
    ],
    # map 200 x 300 x 100 (E 0..200, N 0..300); start (0, 0, 0), goal (200, 300, 50).
    "paper_scene_two": [
        ("b01", (20, 30, 0), (60, 70, 80)),
        ("b02", (80, 20, 0), (120, 60, 60)),
        ("b03", (40, 100, 0), (90, 140, 100)),
        ("b04", (110, 90, 0), (160, 130, 90)),
        ("b05", (150, 40, 0), (190, 80, 70)),
        ("b06", (0, 160, 0), (50, 200, 60)),
        ("b07", (70, 170, 0), (120, 210, 100)),
        ("b08", (140, 160, 0), (190, 200, 85)),
        ("b09", (30, 240, 0), (80, 280, 70)),
        ("b10", (100, 230, 0), (150, 270, 95)),
        ("b11", (165, 230, 0), (200, 265, 80)),
    ],
}


def box_obj(name, lo, hi, base):
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
         (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    # Outward-facing quads (counter-clockwise seen from outside), 1-based from `base`.
    quads = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
    lines = [f"o {name}"]
    lines += [f"v {x:g} {y:g} {z:g}" for x, y, z in v]
    for q in quads:
        a, b, c, d = (base + i for i in q)
        lines.append(f"f {a} {b} {c}")
        lines.append(f"f {a} {c} {d}")
    return lines


def main():
    out_dir = pathlib.Path(__file__).resolve().parent.parent / "scenes" / "meshes"
    out_dir.mkdir(parents=True, exist_ok=True)
    for scene, boxes in SCENES.items():
        lines = [f"# {scene}: {len(boxes)} buildings, written by scripts/make_paper_meshes.py"]
        for i, (name, lo, hi) in enumerate(boxes):
            lines += box_obj(name, lo, hi, 1 + 8 * i)
        (out_dir / f"{scene}.obj").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
