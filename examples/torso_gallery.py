"""
The pregnant torso by week and posture
======================================

The parametric torso of a 1.63 m, 65 kg woman at weeks 24, 30 and 36 (the abdomen grows by the
clinical growth rules: fundal height, navel girth, protrusion), and the 30-week torso in the four
postures of the study (standing, walking, turning, sitting), seen from the side and three-quarter.

Run ``python examples/torso_gallery.py [output_dir]``; two PNG files are written
(``torso_weeks.png``, ``torso_postures.png``, into a temporary directory by default) and the
measured numbers are printed. ``main`` returns them as a dictionary (used by
``tests/test_example_torso.py``).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from supportfem.bodies.posture import POSTURES
from supportfem.bodies.torso import PregnantTorso
from supportfem.bodies.triangulated import TriangulatedBody

WEEKS = (24, 30, 36)
VIEWS = ((8.0, 0.0, "side"), (18.0, 50.0, "three-quarter"))


def _draw(ax: Any, body: TriangulatedBody, centre: np.ndarray, elev: float, azim: float, title: str) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    v, t = body.vertices, body.triangles
    normal = body.face_normals
    a, e = np.radians(azim), np.radians(elev)
    light = np.array([np.cos(e) * np.cos(a) + 0.3, np.cos(e) * np.sin(a) - 0.3, 0.7])
    light /= np.linalg.norm(light)
    shade = np.clip(0.25 + 0.75 * (normal @ light), 0.05, 1.0)
    import matplotlib.pyplot as plt

    faces = Poly3DCollection(v[t], linewidths=0.0)
    faces.set_facecolor(plt.cm.copper(shade))
    ax.add_collection3d(faces)
    r = 0.26
    ax.set_xlim(centre[0] - r, centre[0] + r)
    ax.set_ylim(centre[1] - r, centre[1] + r)
    ax.set_zlim(centre[2] - r, centre[2] + r)
    ax.set_box_aspect((1.0, 1.0, 1.0))
    ax.view_init(elev, azim)
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x [m]", fontsize=7)
    ax.set_ylabel("y [m]", fontsize=7)
    ax.set_zlabel("z [m]", fontsize=7)
    ax.tick_params(labelsize=6)


def _perimeter(section: np.ndarray) -> float:
    closed = np.vstack([section, section[:1]])
    return float(np.sum(np.linalg.norm(np.diff(closed, axis=0), axis=1)))


def main(output_dir: str | Path | None = None, *, resolution: float = 0.006) -> dict[str, Any]:
    """Render the gallery into ``output_dir`` and return the numbers shown.

    Returns
    -------
    dict
        ``weeks``: per week, the mesh girth at the navel [m], the fundal height [m], the
        protrusion [m], the navel and fundus heights [m], the abdominal load [N] and the
        triangle count; ``postures``: per posture at week 30, the navel position [m], the
        symphysis–fundus distance [m] and the forward offset of the navel from the chest [m];
        ``files``: the PNG paths; ``figures``: the two figures.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(output_dir) if output_dir is not None else Path(tempfile.mkdtemp(prefix="supportfem_"))
    out.mkdir(parents=True, exist_ok=True)
    result: dict[str, Any] = {"weeks": {}, "postures": {}, "files": [], "figures": []}

    fig = plt.figure(figsize=(3.2 * len(WEEKS), 3.2 * len(VIEWS)))
    torsos: dict[int, PregnantTorso] = {}
    for col, week in enumerate(WEEKS):
        torso = PregnantTorso(week, 1.63, 65.0, resolution=resolution)
        torsos[week] = torso
        centre = torso.vertices.mean(axis=0)
        for row, (elev, azim, label) in enumerate(VIEWS):
            ax = fig.add_subplot(len(VIEWS), len(WEEKS), 1 + col + row * len(WEEKS), projection="3d")
            _draw(ax, torso, centre, elev, azim, f"week {week}, {label}")
        result["weeks"][week] = {
            "girth_navel": _perimeter(torso.cross_section(torso.navel_height, 1024)),
            "fundal_height": torso.fundal_height,
            "protrusion": torso.protrusion,
            "navel_height": torso.navel_height,
            "fundus_height": torso.fundus_height,
            "abdominal_load": torso.abdominal_load,
            "n_triangles": torso.n_triangles,
        }
    fig.tight_layout()
    path = out / "torso_weeks.png"
    fig.savefig(path, dpi=90)
    result["files"].append(str(path))
    result["figures"].append(fig)

    torso = torsos[30]
    rows, cols = torso.grid_shape
    top = np.arange((rows - 1) * cols, rows * cols)
    centre = torso.vertices.mean(axis=0)
    fig = plt.figure(figsize=(3.2 * len(POSTURES), 3.2 * len(VIEWS)))
    for col, name in enumerate(POSTURES):
        body = torso.posed(name)
        for row, (elev, azim, label) in enumerate(VIEWS):
            ax = fig.add_subplot(len(VIEWS), len(POSTURES), 1 + col + row * len(POSTURES), projection="3d")
            _draw(ax, body, centre, elev, azim, f"{name}, {label}")
        marks = body.landmarks
        chest = body.vertices[top].mean(axis=0)
        result["postures"][name] = {
            "navel": marks["navel"].tolist(),
            "symphysis_fundus": float(np.linalg.norm(marks["fundus"] - marks["pubic_symphysis"])),
            "navel_ahead_of_chest": float(marks["navel"][1] - chest[1]),
            "self_intersections": body.self_intersections(torso.regions["belt_region"]),
        }
    fig.tight_layout()
    path = out / "torso_postures.png"
    fig.savefig(path, dpi=90)
    result["files"].append(str(path))
    result["figures"].append(fig)
    return result


if __name__ == "__main__":
    # a 1 cm torso mesh keeps the rendering to a few seconds; main() defaults to 6 mm
    numbers = main(sys.argv[1] if len(sys.argv) > 1 else None, resolution=0.01)
    for week, values in numbers["weeks"].items():
        print(
            f"week {week}: navel girth {100 * values['girth_navel']:.1f} cm, fundal height "
            f"{100 * values['fundal_height']:.1f} cm, protrusion {100 * values['protrusion']:.1f} cm, "
            f"W_b {values['abdominal_load']:.1f} N"
        )
    for name, values in numbers["postures"].items():
        print(f"{name}: symphysis-fundus {100 * values['symphysis_fundus']:.1f} cm")
    print("\n".join(numbers["files"]))
