"""``supportfem explore``: a local design explorer in the browser (Dash, served on 127.0.0.1).

The designer picks the fabric, the scheme, the pre-stretch, the pattern's dip angle and widths,
the placement and the posture, presses *Solve*, watches the load steps go by, and gets the
pressure on the body and on the flat pattern next to the previous design's (one colour scale),
and the metrics of both with their change. Solutions are cached by their settings
(:class:`DesignSolver`): going back to a design shows it at once.

* :class:`ExplorerSettings` — one design's settings (a frozen dataclass, its :meth:`key` the cache key);
* :class:`DesignSolver` — solves settings on the parametric torso, cached;
* :func:`build_app` / :func:`serve` — the Dash app and its local server.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

from .._validation import check_choice, check_real, fail

__all__ = ["METRICS", "DesignSolver", "ExplorerSettings", "Solution", "build_app", "serve"]

_POSTURES = ("standing", "walking", "turning", "sitting")
_SCHEMES = ("uniform", "front_enhanced", "three_zone", "gradient")
_QUICK = (0.025, 0.01)  # belt element size, torso resolution [m]
_DEFAULT = (0.015, 0.005)

METRICS: tuple[tuple[str, str, float], ...] = (
    ("support_force_N", "support force [N]", 1.0),
    ("peak_pressure_kPa", "peak pressure [kPa]", 1.0),
    ("mean_pressure_kPa", "mean pressure [kPa]", 1.0),
    ("dispersion", "dispersion", 1.0),
    ("contact_area_m2", "contact area [cm²]", 1e4),
    ("area_fraction_comfortable", "area comfortable [%]", 100.0),
    ("comfort_index", "comfort index", 1.0),
)
"""``(metric key, label, display factor)`` shown by the explorer."""


@dataclass(frozen=True)
class ExplorerSettings:
    """One design on the 30-week torso (lengths in m, angle in degrees)."""

    fabric: str = "power_net"
    scheme: str = "uniform"
    prestretch: float = 0.15
    dip_angle_deg: float = 20.0
    front_width: float = 0.15
    side_width: float = 0.10
    back_width: float = 0.12
    clearance: float = 0.02
    posture: str = "standing"
    quick: bool = True

    def __post_init__(self) -> None:
        from ..materials.library import FABRICS

        check_choice(self.fabric, "fabric", tuple(FABRICS))
        check_choice(self.scheme, "scheme", _SCHEMES)
        check_choice(self.posture, "posture", _POSTURES)
        check_real(self.prestretch, "prestretch", low=0.0, high=0.5)
        check_real(self.dip_angle_deg, "dip_angle_deg", low=0.0, high=45.0)
        for name in ("front_width", "side_width", "back_width"):
            check_real(getattr(self, name), name, low=0.04, high=0.30)
        check_real(self.clearance, "clearance", low=-0.05, high=0.15)

    def key(self) -> str:
        """The cache key: the settings as canonical JSON."""
        return json.dumps(asdict(self), sort_keys=True)


@dataclass
class Solution:
    """A solved design: the result, its body, the metrics and the solve time [s]."""

    settings: ExplorerSettings
    result: Any
    body: Any
    metrics: dict[str, float]
    seconds: float
    info: dict[str, Any] = field(default_factory=dict)


class DesignSolver:
    """Wears :class:`ExplorerSettings` on the parametric 30-week torso; solutions cached by settings.

    Parameters
    ----------
    week, height, mass
        The torso (gestational week, stature [m], mass [kg]).
    """

    def __init__(self, *, week: float = 30.0, height: float = 1.63, mass: float = 65.0) -> None:
        self.week, self.height, self.mass = week, height, mass
        self.cache: dict[str, Solution] = {}
        self._torsos: dict[float, Any] = {}
        self._lock = threading.Lock()

    def torso(self, resolution: float) -> Any:
        from ..bodies.torso import PregnantTorso

        if resolution not in self._torsos:
            self._torsos[resolution] = PregnantTorso(self.week, self.height, self.mass, resolution=resolution)
        return self._torsos[resolution]

    def solve(self, settings: ExplorerSettings,
              progress: Callable[[str, dict[str, Any]], None] | None = None) -> Solution:
        """The solution of ``settings`` (from the cache when solved before)."""
        from ..design import BeltPattern, Placement
        from ..metrics.comfort import frame_metrics
        from ..solver.wearing import solve_wearing
        from ..study.compare import default_designs, support_target_mask

        if not isinstance(settings, ExplorerSettings):
            raise fail("settings", "an ExplorerSettings", type(settings).__name__)
        key = settings.key()
        with self._lock:
            if key in self.cache:
                return self.cache[key]
        h, res = _QUICK if settings.quick else _DEFAULT
        t0 = time.perf_counter()
        torso = self.torso(res)
        pattern = BeltPattern(front_width=settings.front_width, side_width=settings.side_width,
                              back_width=settings.back_width, dip_angle_deg=settings.dip_angle_deg)
        design = default_designs(torso, fabric=settings.fabric, prestretch=settings.prestretch, pattern=pattern,
                                 placement=Placement(clearance=settings.clearance))[settings.scheme]
        body = torso.posed(settings.posture)
        result = solve_wearing(design.pattern, design.fabric, body, element_size=h, progress=progress,
                               physics=design.physics(body))
        metrics = frame_metrics(result, support_mask=support_target_mask(body, result.body_points),
                                body_load=torso.abdominal_load)
        sol = Solution(settings, result, body, metrics, time.perf_counter() - t0,
                       {"status": result.status, "iterations": result.iterations})
        with self._lock:
            self.cache[key] = sol
        return sol


class _Job:
    """The one solve running in the background (the app serves one designer)."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.running = False
        self.message = "Set the design and press Solve."
        self.error = ""
        self.current: Solution | None = None
        self.previous: Solution | None = None
        self.generation = 0

    def start(self, solver: DesignSolver, settings: ExplorerSettings) -> bool:
        with self.lock:
            if self.running:
                return False
            self.running, self.error = True, ""
            self.message = "solving: placing the belt on the body …"
        t0 = time.perf_counter()

        def report(event: str, info: dict[str, Any]) -> None:
            with self.lock:
                self.message = (f"solving: load step {info.get('step', '?')} done "
                                f"(contact ×{info.get('contact_factor', 1):g}, "
                                f"hold released {100 * info.get('hold_released', 0):.0f} %, "
                                f"{info.get('iterations', 0)} Newton iterations) — {time.perf_counter() - t0:.0f} s")

        def work() -> None:
            try:
                cached = settings.key() in solver.cache
                sol = solver.solve(settings, progress=report)
                with self.lock:
                    if self.current is None or self.current.settings != sol.settings:
                        self.previous, self.current = self.current, sol
                    self.message = (f"solved ({sol.info['status']}, {sol.info['iterations']} Newton iterations) in "
                                    f"{sol.seconds:.1f} s" + (" — from the cache" if cached else ""))
            except Exception as exc:  # shown to the designer, the server keeps running
                with self.lock:
                    self.error = f"{type(exc).__name__}: {exc}"
                    self.message = f"failed: {self.error}"
            finally:
                with self.lock:
                    self.running = False
                    self.generation += 1

        threading.Thread(target=work, daemon=True).start()
        return True


def _metrics_table(dash: Any, cur: Solution, prev: Solution | None) -> Any:
    html = dash.html
    head = ["metric", "this design", "previous design", "change"]
    rows = []
    for key, label, factor in METRICS:
        a = cur.metrics.get(key, float("nan")) * factor
        b = None if prev is None else prev.metrics.get(key, float("nan")) * factor
        rows.append(html.Tr([html.Td(label), html.Td(f"{a:.4g}", className="value"),
                             html.Td("–" if b is None else f"{b:.4g}"),
                             html.Td("–" if b is None else f"{a - b:+.3g}")]))
    rows.append(html.Tr([html.Td("solve"), html.Td(f"{cur.info['status']}, {cur.seconds:.1f} s"),
                         html.Td("–" if prev is None else f"{prev.info['status']}, {prev.seconds:.1f} s"),
                         html.Td("")]))
    return html.Table([html.Thead(html.Tr([html.Th(h) for h in head])), html.Tbody(rows)], id="metrics-table",
                      style={"borderCollapse": "collapse", "border": "1px solid #ccc", "margin": "0.5em 0"})


def _describe(s: ExplorerSettings) -> str:
    return (f"{s.scheme}, {s.fabric}, pre-stretch {s.prestretch:g}, dip {s.dip_angle_deg:g}°, widths "
            f"{100 * s.front_width:g}/{100 * s.side_width:g}/{100 * s.back_width:g} cm, clearance "
            f"{100 * s.clearance:g} cm, {s.posture}")


def build_app(*, quick: bool = True, solver: DesignSolver | None = None) -> Any:
    """The Dash app of the explorer (call ``app.run(host="127.0.0.1")`` or :func:`serve`)."""
    from ..materials.library import FABRICS
    from ._deps import dash as _dash
    from .figures import body_figure, pattern_figure

    dash = _dash()
    html, dcc = dash.html, dash.dcc
    Input, Output, State = dash.Input, dash.Output, dash.State
    slv = solver or DesignSolver()
    job = _Job()
    d = ExplorerSettings(quick=quick)
    app = dash.Dash(__name__, title="supportfem explorer")

    def number(id_: str, label: str, value: float, step: float, lo: float, hi: float) -> Any:
        return html.Label([label, dcc.Input(id=id_, type="number", value=value, step=step, min=lo, max=hi,
                                            debounce=True, style={"width": "6em", "marginLeft": "0.5em"})],
                          style={"display": "block", "margin": "0.35em 0"})

    def choice(id_: str, label: str, options: Any, value: str) -> Any:
        return html.Label([label, dcc.Dropdown(id=id_, options=list(options), value=value, clearable=False)],
                          style={"display": "block", "margin": "0.35em 0"})

    controls = html.Div([
        choice("fabric", "fabric", FABRICS, d.fabric),
        choice("scheme", "scheme", _SCHEMES, d.scheme),
        number("prestretch", "pre-stretch", d.prestretch, 0.01, 0.0, 0.5),
        number("dip", "dip angle [°]", d.dip_angle_deg, 1, 0, 45),
        number("front-width", "front width [cm]", 100 * d.front_width, 0.5, 4, 30),
        number("side-width", "side width [cm]", 100 * d.side_width, 0.5, 4, 30),
        number("back-width", "back width [cm]", 100 * d.back_width, 0.5, 4, 30),
        number("clearance", "clearance above the symphysis [cm]", 100 * d.clearance, 0.5, -5, 15),
        choice("posture", "posture", _POSTURES, d.posture),
        html.Button("Solve", id="solve", n_clicks=0, style={"marginTop": "0.8em", "fontSize": "1.1em"}),
        html.P(job.message, id="progress", style={"color": "#555"}),
        html.P(f"mesh: {'quick (2.5 cm belt, 1 cm torso)' if quick else 'default (1.5 cm belt, 5 mm torso)'}",
               style={"color": "#888", "fontSize": "0.85em"}),
    ], style={"width": "290px", "flex": "none", "paddingRight": "18px"})
    results = html.Div([
        html.Div(id="design-label"),
        html.Div(id="metrics"),
        dcc.Graph(id="body-map", style={"height": "480px"}),
        dcc.Graph(id="pattern-map"),
    ], style={"flex": "1", "minWidth": "0"})
    app.layout = html.Div([
        html.H1("supportfem explorer", style={"fontSize": "1.5em"}),
        html.Div([controls, results], style={"display": "flex"}),
        dcc.Interval(id="poll", interval=1000, disabled=True),
        dcc.Store(id="shown", data=-1),
    ], style={"fontFamily": "system-ui, sans-serif", "margin": "0 18px"})

    inputs = [State(i, "value") for i in ("fabric", "scheme", "prestretch", "dip", "front-width", "side-width",
                                          "back-width", "clearance", "posture")]

    callback: Callable[..., Callable[[Callable[..., Any]], Any]] = app.callback

    @callback(Output("progress", "children"), Output("poll", "disabled"), Input("solve", "n_clicks"), *inputs,
              prevent_initial_call=True)
    def on_solve(_: int, fabric: str, scheme: str, pre: float, dip: float, fw: float, sw: float, bw: float,
                 clear: float, posture: str) -> tuple[str, bool]:
        try:
            s = ExplorerSettings(fabric=fabric, scheme=scheme, prestretch=float(pre), dip_angle_deg=float(dip),
                                 front_width=float(fw) / 100, side_width=float(sw) / 100, back_width=float(bw) / 100,
                                 clearance=float(clear) / 100, posture=posture, quick=quick)
        except (TypeError, ValueError) as exc:
            return f"check the settings: {exc}", True
        started = job.start(slv, s)
        return (job.message if started else "a solve is running; wait for it"), False

    @callback(Output("progress", "children", allow_duplicate=True), Output("poll", "disabled", allow_duplicate=True),
              Output("shown", "data"), Input("poll", "n_intervals"), State("shown", "data"), prevent_initial_call=True)
    def on_poll(_: int, shown: int) -> tuple[Any, ...]:
        # cheap, every tick: the progress line; a finished solve's generation goes to the store once, and the
        # store triggers the drawing (a slow response to a tick would be dropped by the next tick)
        with job.lock:
            running, message, gen, cur = job.running, job.message, job.generation, job.current
        done = not running and cur is not None and gen != shown
        return message, not running, gen if done else dash.no_update

    @callback(Output("body-map", "figure"), Output("pattern-map", "figure"), Output("metrics", "children"),
              Output("design-label", "children"), Input("shown", "data"), prevent_initial_call=True)
    def on_done(_: int) -> tuple[Any, ...]:
        with job.lock:
            cur, prev = job.current, job.previous
        if cur is None:
            nu = dash.no_update
            return nu, nu, nu, nu
        both = {"this design": cur.result, **({"previous design": prev.result} if prev else {})}
        top = max(float(r.pressure_kpa.max()) for r in both.values()) or 1.0
        fig3 = body_figure({"design": {"this design": cur.result}}, {"design": cur.body}, cmax=top, columns=1,
                           title="this design on the body (drag to rotate; hover: kPa)")
        figp = pattern_figure(both, cmax=top, title="the flat pattern: this design and the previous one, one scale")
        label = html.P([html.B("this design: "), _describe(cur.settings)]
                       + ([html.Br(), html.B("previous: "), _describe(prev.settings)] if prev else []))
        return fig3, figp, _metrics_table(dash, cur, prev), label

    return app


def serve(*, quick: bool = True, port: int = 8050) -> None:
    """Serve the explorer on ``http://127.0.0.1:<port>/`` until interrupted."""
    app = build_app(quick=quick)
    app.run(host="127.0.0.1", port=port, debug=False)
