"""Support force of a belt through a motion
=========================================

A band is worn on a triangulated ellipsoid ("a trunk") that then leans forward and back by 10°
in one second, 21 frames. Friction carries the belt with the body (its anchors live in the body's
material coordinates), so the pressure on the skin does not change — only its direction does:
the support force along the fixed vertical, ``F_t = −Σ p_i A_i n_i·z`` (the belt sits below the
widest section and lifts), follows the lean as ``−Σ p_i A_i (R_t n_i)·z`` with the normals ``n_i``
of frame 0 and the rotation ``R_t`` of frame ``t``.
The example solves the motion with :func:`supportfem.solve_motion`, compares ``F_t`` with that
prediction and plots both over time.

Run it as a script (``python examples/plot_motion_support.py``) or import :func:`main`.
"""

from __future__ import annotations

import numpy as np

import supportfem as sf


def _rx(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def main(*, frames: int = 21, lean_deg: float = 10.0, element_size: float = 0.02) -> dict[str, object]:
    """Solve the motion; return times [s], support forces [N] (solved and predicted), the largest
    relative difference and the peak pressure range [kPa]."""
    curve = sf.TensileCurve(strain=[0.0, 0.1, 0.2, 0.3, 0.5], force_per_width=[0.0, 30.0, 70.0, 120.0, 260.0])
    fabric = sf.Fabric.isotropic(curve, poisson=0.3)
    trunk = sf.TriangulatedBody.ellipsoid(0.13, 0.11, 0.25, 8)
    times = np.linspace(0.0, 1.0, frames)
    angles = np.deg2rad(lean_deg) * np.sin(2.0 * np.pi * times)
    bodies = [trunk.with_vertices(trunk.vertices @ _rx(a).T, check=False) for a in angles]
    band = sf.Band(length=0.6, width=0.06)
    res = sf.solve_motion(band, fabric, bodies, times=times, friction=0.4, element_size=element_size, height=-0.09)
    first = res.frames[0]
    force = first.pressure * first.current_area
    # the belt presses the body along -n: the lift is -Σ p A n·z
    predicted = np.array([-float(np.sum(force * (first.normals @ _rx(a).T)[:, 2])) for a in angles])
    solved = np.asarray(res.metrics["support_force_N"], dtype=float)
    return {
        "status": res.status,
        "times": times,
        "support_force_N": solved,
        "predicted_N": predicted,
        "max_relative_difference": float(np.max(np.abs(solved - predicted)) / np.max(np.abs(predicted))),
        "peak_pressure_kPa": (float(np.min(res.metrics["peak_pressure_kPa"])),
                              float(np.max(res.metrics["peak_pressure_kPa"]))),
        "median_iterations": float(np.median(res.metrics["iterations"][1:])),
    }


if __name__ == "__main__":
    import matplotlib.pyplot as plt

    out = main()
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(out["times"], out["support_force_N"], "o", label="solve_motion")
    ax.plot(out["times"], out["predicted_N"], "-", label="rigid prediction")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("support force $F_t$ [N]")
    ax.legend()
    fig.tight_layout()
    print(f"status {out['status']}; largest relative difference {out['max_relative_difference']:.2e}; "
          f"peak pressure {out['peak_pressure_kPa'][0]:.3f}..{out['peak_pressure_kPa'][1]:.3f} kPa")
    plt.show()
