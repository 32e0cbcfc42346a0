"""The contact tangent against finite differences of the contact residual on the parametric torso.

Places ``--nodes`` points 0.5–3 mm inside the posed default torso (its soft-tissue law and
thickness field), half of them sticking and half slipping against random friction anchors, and
prints, for ``NodalContact(tangent="smoothed")`` (the default) and ``tangent="exact"``, the largest
difference between the tangent and central differences of the residual, relative to the largest
tangent entry, and the worst node's relative error — without friction, with the true Coulomb
limits and with frozen limits.

    python benchmarks/contact_tangent_error.py [--posture walking] [--nodes 40] [--resolution 0.005]
"""

from __future__ import annotations

import argparse

import numpy as np


def main() -> None:
    import supportfem as sf
    from supportfem.solver.contact import NodalContact

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--posture", default="walking")
    ap.add_argument("--nodes", type=int, default=40)
    ap.add_argument("--resolution", type=float, default=0.005, help="torso resolution [m] (the default setting)")
    args = ap.parse_args()
    body = sf.PregnantTorso(30.0, 1.63, 65.0, resolution=args.resolution).posed(args.posture)
    rng = np.random.default_rng(1)
    n = args.nodes
    q0 = body.query(body.vertices[rng.choice(body.n_vertices, n, replace=False)])
    x = q0.closest - rng.uniform(0.5e-3, 3e-3, n)[:, None] * q0.normal + 1e-3 * rng.standard_normal((n, 3))
    anchors = x.copy()
    anchors[: n // 2] += rng.normal(scale=1e-6, size=(n // 2, 3))
    anchors[n // 2:] += rng.normal(scale=2e-3, size=(n - n // 2, 3))
    print(f"{n} nodes 0.5-3 mm inside the torso ({args.posture}, resolution {args.resolution} m), "
          "area 1e-4 m2, k_t 2e6 Pa/m")
    print(f"{'friction':>20} {'tangent':>9} {'max|K-Kfd|/max|K|':>18} {'worst node':>11}")
    for mu, frozen in ((0.0, False), (0.35, False), (0.35, True)):
        for mode in ("smoothed", "exact"):
            c = NodalContact(body, body.tissue, np.full(n, 1e-4), friction=mu, tangential_stiffness=2e6, tangent=mode)
            c.anchor = anchors
            if frozen:
                c.frozen_limit = mu * c.evaluate(x, tangent=False).normal_force
            k = c.evaluate(x).tangent.toarray()
            x0, eps = x.ravel(), 1e-8
            cols = []
            for i in range(len(x0)):
                e = np.zeros_like(x0)
                e[i] = eps
                cols.append((c.evaluate((x0 + e).reshape(-1, 3), tangent=False).residual
                             - c.evaluate((x0 - e).reshape(-1, 3), tangent=False).residual) / (2 * eps))
            err = np.abs(k - np.array(cols).T)
            node = err.reshape(n, 3, n, 3).max(axis=(1, 3)).diagonal()
            size = np.abs(k).reshape(n, 3, n, 3).max(axis=(1, 3)).diagonal()
            label = "none" if mu == 0 else f"mu {mu} " + ("frozen" if frozen else "Coulomb")
            print(f"{label:>20} {mode:>9} {err.max() / np.abs(k).max():18.2e} "
                  f"{np.max(node / np.where(size > 0, size, 1.0)):11.2e}")


if __name__ == "__main__":
    main()
