"""The parametric pregnant torso: a smooth surface ``r(θ, z)`` triangulated on a (θ, z) grid.

Frame: ``z`` up, metres, the origin on the floor below the body's axis, the front facing
``+y``, the subject's right at ``+x``. The surface runs from the upper thighs
(:data:`~supportfem.bodies.growth.LEVELS` ``bottom``) to just under the bust (``top``); both
ends are closed by flat caps, so the mesh is watertight and outward oriented by construction.

Cross-section at height ``z``, in polar coordinates ``(ρ, θ)`` about the section centre
``(0, y_c(z))`` (``θ = −π/2`` at the back, ``+π/2`` at the front)::

    ρ(θ, z) = S(θ; a(z)·(1 + ε B(z)), b(θ, z), p(θ, z)) · (1 − n(z) N(θ)) + I(θ, z)

* ``S`` is a superellipse ``(|cos θ / a|^p + |sin θ / b|^p)^(−1/p)`` whose depth ``b`` and
  exponent ``p`` blend smoothly from the front values ``(b_f, p_f ≈ 2)`` to the back values
  ``(b_b, p_b ≈ 2.5)`` with the weights ``(1 ± sin θ)/2`` — a rounded front, a *flattened
  back*, the *lateral waist* where the half-breadth ``a(z)`` is smallest;
* ``a, b_f, b_b, y_c, p_f, p_b, n`` interpolate (monotone PCHIP) between the anatomical levels
  of :data:`~supportfem.bodies.growth.LEVELS`, their girths from
  :func:`~supportfem.bodies.growth.nonpregnant_girths` at the pre-pregnancy mass plus the
  maternal fat gain, the chest girth grown by
  :func:`~supportfem.bodies.growth.chest_girth_increase`;
* the **abdominal bulge** adds ``P f(u)`` to the front depth ``b_f`` with
  ``u = (z − z_s)/(z_e − z_s)``, ``f ∝ u²(1 − u)³`` (peak 1 at ``u = 0.4``): zero slope at the
  pubic symphysis ``z_s``, a steep *underside* whose outward normal points down (the
  support target), the fundus at ``u = 0.8`` and a tail to ``z_e``. ``P`` is
  :func:`~supportfem.bodies.growth.abdominal_protrusion`; the fundus height ``z_f`` is solved
  so that the tape length from the symphysis to the fundus over the anterior midline equals
  :func:`~supportfem.bodies.growth.fundal_height` (McDonald's rule);
* the girth at the navel is matched to the non-pregnant girth plus
  :func:`~supportfem.bodies.growth.navel_girth_increase` by a smooth widening
  ``ε B(z)`` (``B`` a Gaussian of width 0.05 H about the navel) of the half-breadth;
* ``I`` is a 3 mm lateral ridge at the *iliac crests*; ``n(z) N(θ)`` the notches between the
  thighs at the front and back below the crotch (the thighs are merged into the lower cap).

Rows are spaced evenly along the longest meridian and vertices evenly in arc length along
each half-section, so the default ``resolution`` of 2.5 mm is the longest edge of the
contact region — four times finer than a 1 cm belt mesh; below the inguinal crease the rows
are twice as coarse.
"""

from __future__ import annotations

import warnings

import numpy as np

from .._typing import FloatArray
from .._validation import check_real, fail
from . import growth
from ._torso_mesh import _build
from ._torso_shape import _Shape
from .posture import PostureState, resolve_posture
from .skeleton import Skeleton, posed_vertices
from .triangulated import TriangulatedBody

__all__ = ["PregnantTorso"]


class PregnantTorso(TriangulatedBody):
    """Parametric pregnant torso, from the upper thighs to just under the bust.

    A watertight, outward-oriented :class:`~supportfem.bodies.triangulated.TriangulatedBody`
    whose shape follows the growth rules of :mod:`supportfem.bodies.growth` (see the module
    docstring for the surface). Frame: z up [m], origin on the floor under the body axis,
    front towards +y, the subject's right towards +x.

    Parameters
    ----------
    gestational_week
        Completed weeks of pregnancy, in [20, 40].
    height
        Stature [m], in [1.50, 1.80].
    mass
        Current (pregnant) body mass [kg], in [45, 95], with a body-mass index in [15, 45].
        The shape uses the pre-pregnancy mass, estimated as ``mass`` minus the mean
        gestational gain (:func:`~supportfem.bodies.growth.gestational_weight_gain`) and not
        less than BMI 16, plus the maternal fat gain.
    resolution
        Longest edge length in the contact region [m], in [0.001, 0.05] (default 2.5 mm:
        4× finer than a 1 cm belt mesh; 162k triangles for the default subject, 127k–209k
        over the validity ranges; 3 mm gives ≤ 150k everywhere). Use 0.01–0.025 for fast tests.
    name
        Label (default ``"pregnant torso, week W"``).
    check
        Validate the mesh (watertight, oriented, no degenerate triangle).

    Attributes
    ----------
    landmarks
        ``navel``, ``pubic_symphysis``, ``fundus`` (anterior midline), ``iliac_crest_left`` /
        ``_right`` (lateral points of the iliac crests), ``lateral_waist_left`` / ``_right``
        (lateral points of the natural waist) — each a mesh vertex (:attr:`landmark_vertices`).
    regions
        Vertex ids: ``abdomen`` (front ±60° about the midline, symphysis to fundus),
        ``support_target`` Ω_s (the abdomen vertices between the symphysis and the navel whose
        outward normal points down by at least 10°, ``n_z ≤ −sin 10°``: the underside of the
        bulge the belt is meant to lift), ``lumbar`` (back ±45°, L5/S1 to T12/L1),
        ``lateral_waist`` (sides ±25°, iliac crest to the same distance above the natural waist)
        and ``belt_region`` (the side wall from the symphysis to the under-bust line).
    tissue_thickness
        (n_vertices,) skin + subcutaneous fat [m]: the anterior value of
        :func:`~supportfem.bodies.growth.abdominal_tissue_thickness` (≈ 11–12 mm) at the
        front, 0.6× at the flanks (Hwang 2021: lateral sites often < 6–7 mm) and 0.8× at the back
        (low trust), blended as ``0.6 + 0.4 sin₊²θ + 0.2 sin₋²θ``.
    tissue
        :class:`~supportfem.materials.tissue.SoftTissueContact` (documented parameters): the torso is
        soft, and :func:`~supportfem.solve_wearing` presses the belt into this layer by default
        (also on its :meth:`posed` bodies, which keep the thickness and the law).
    bulge_weights
        (n_vertices,) weight of the anterior abdominal wall in the volume-preserving posture
        correction (:mod:`supportfem.bodies.skeleton`).
    """

    def __init__(
        self,
        gestational_week: float = 30.0,
        height: float = 1.63,
        mass: float = 65.0,
        *,
        resolution: float = 0.0025,
        name: str | None = None,
        check: bool = True,
    ) -> None:
        w = check_real(gestational_week, "gestational_week", low=20.0, high=40.0)
        h = check_real(height, "height", low=1.50, high=1.80)
        m = check_real(mass, "mass", low=45.0, high=95.0)
        bmi = m / (h * h)
        if not 15.0 <= bmi <= 45.0:
            raise fail("mass", f"a mass giving a body-mass index in [15, 45] at height {h:g} m", mass)
        res = check_real(resolution, "resolution", low=0.001, high=0.05)
        shape = _Shape(w, h, m)
        parts = _build(shape, res)
        self.gestational_week, self.height, self.mass, self.resolution = w, h, m, res
        self._shape = shape
        self.landmark_vertices: dict[str, int] = dict(parts["landmark_ids"])
        self.bulge_weights: FloatArray = parts["bulge_weights"]
        self.bulge_weights.setflags(write=False)
        self.grid_shape: tuple[int, int] = parts["grid"]
        verts = parts["vertices"]
        super().__init__(
            verts,
            parts["triangles"],
            landmarks={k: verts[i] for k, i in self.landmark_vertices.items()},
            regions=parts["regions"],
            tissue_thickness=parts["thickness"],
            name=name if name is not None else f"pregnant torso, week {w:g}",
            check=check,
        )

    # ---------------------------------------------------------------- growth quantities
    @property
    def levels(self) -> dict[str, float]:
        """Heights [m] of the anatomical levels (:class:`~supportfem.bodies.growth.BodyLevels`)."""
        return dict(self._shape.z)

    @property
    def navel_height(self) -> float:
        """Height of the navel [m]."""
        return float(self.landmarks["navel"][2])

    @property
    def symphysis_height(self) -> float:
        """Height of the upper border of the pubic symphysis [m]."""
        return float(self.landmarks["pubic_symphysis"][2])

    @property
    def fundus_height(self) -> float:
        """Height (z) of the uterine fundus on the anterior midline [m]."""
        return float(self._shape.z_f)

    @property
    def fundal_height(self) -> float:
        """Symphysis–fundal height [m]: tape length over the anterior midline of the model.

        Equal to :func:`~supportfem.bodies.growth.fundal_height` (McDonald's rule) except
        where the fundus would rise above the top cut: it is then held 5 mm below it and the
        tape is short (by < 1 cm for a 1.50 m woman at 40 weeks).
        """
        return self._shape._front_arc(self._shape.z_s, self._shape.z_f)

    @property
    def protrusion(self) -> float:
        """Forward displacement of the anterior midline at the peak of the bulge [m]."""
        return float(self._shape.protrusion)

    @property
    def pre_pregnancy_mass(self) -> float:
        """Estimated non-pregnant mass [kg]."""
        return float(self._shape.mass0)

    @property
    def abdominal_load(self) -> float:
        """Weight of uterus + contents ``W_b`` [N] at this week (:func:`~supportfem.bodies.growth.abdominal_load`)."""
        return growth.abdominal_load(self.gestational_week)

    def girth_at(self, z: float) -> float:
        """Girth of the (rest) surface at height ``z`` [m], from the parametric section."""
        zz = check_real(z, "z", low=self._shape.z_bottom, high=self._shape.z_top)
        return self._shape.perimeter(zz)

    def baseline_front(self, z: float) -> float:
        """y [m] of the anterior midline at height ``z`` without the uterine bulge."""
        zz = check_real(z, "z", low=self._shape.z_bottom, high=self._shape.z_top)
        return float(self._shape.front_y(np.asarray(zz), with_bulge=False))

    def front_profile(self, z: float) -> float:
        """Deprecated: y [m] of the anterior midline at height ``z`` with the bulge.

        Use the largest ``y`` of :meth:`cross_section` at ``z`` (the same number up to the
        facets of the mesh), or :meth:`baseline_front` for the front without the bulge. Emits a
        :class:`DeprecationWarning`; will be removed in a later release.
        """
        warnings.warn("PregnantTorso.front_profile is deprecated; read the front of cross_section(z), or "
                      "baseline_front(z) without the bulge.", DeprecationWarning, stacklevel=2)
        zz = check_real(z, "z", low=self._shape.z_bottom, high=self._shape.z_top)
        return float(self._shape.front_y(np.asarray(zz)))

    # ---------------------------------------------------------------- postures
    @property
    def skeleton(self) -> Skeleton:
        """The skinning skeleton of this torso (:class:`~supportfem.bodies.skeleton.Skeleton`), from its levels."""
        if "skeleton" not in self._cache:
            z = self.levels
            shape = self._shape

            def back(zz: float) -> float:
                return float(shape.xy(np.array([-0.5 * np.pi]), np.array([zz]))[1][0])

            self._cache["skeleton"] = Skeleton.from_levels(
                z,
                back_y=(back(z["lumbosacral"]), back(z["thoracolumbar"])),
                front_y=float(shape.front_y(np.asarray(z["hip_crease"]), with_bulge=False)),
                centre_y=float(shape.centre_y(np.asarray(z["symphysis"]))),
                spine_depth=0.07 * shape.k,
                hip_split=0.04 * shape.k,
            )
        skel: Skeleton = self._cache["skeleton"]
        return skel

    def posed(self, posture: str | PostureState = "standing", *, check_range: bool = True) -> TriangulatedBody:
        """The torso deformed into ``posture`` (same vertex ids, landmarks carried along).

        ``posture`` is ``"standing"``, ``"walking"``, ``"turning"``, ``"sitting"`` or a
        :class:`~supportfem.bodies.posture.PostureState`; ``check_range`` rejects states
        outside the documented joint ranges (:data:`~supportfem.bodies.posture.JOINT_RANGES`).
        """
        state = resolve_posture(posture, check_range=check_range)
        v = posed_vertices(self, state)
        body = self.with_vertices(v, check=False)
        body.name = f"{self.name}, {posture if isinstance(posture, str) else 'posed'}"
        return body

    def __repr__(self) -> str:
        return (
            f"PregnantTorso(week={self.gestational_week:g}, height={self.height:g} m, mass={self.mass:g} kg; "
            f"{self.n_vertices} vertices, {self.n_triangles} triangles)"
        )
