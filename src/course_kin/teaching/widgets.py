"""An interactive explorer: move joints and errors, watch the real robot leave the nominal one.

:class:`Explorer` draws any serial robot (a :class:`~course_kin.model.chain.KinematicScheme`, for
instance read from a robot file; by default the paper's FANUC LR Mate 100iB). It puts sliders for
the joint coordinates ``q1..qn`` (degrees for a revolute joint, mm for a prismatic one), the joint
errors ``dq1..dqn`` (same units), the length errors ``dl..`` (mm) and a magnification factor
beside a 3D drawing of the nominal robot and of the real robot, and a readout of the tool pose and
of the position and orientation errors. The errors are a fraction of a millimetre and of a degree,
far too small to see on a drawing of a robot a metre tall, so the *drawn* real robot carries the
errors multiplied by the magnification factor; the *readout* always gives the errors as set,
unmagnified. Its presets come from the robot file's ``[[presets]]``
(:func:`course_kin.teaching.explorer_settings.paper_presets`).

The module holds no kinematics of its own: the readout comes from
:func:`course_kin.numeric.pose.pose_function` and
:class:`course_kin.analysis.comparison.PoseComparison`
(whose errors come from :mod:`course_kin.numeric.pose_error`), the drawing from
:func:`course_kin.model.chain.chain_numeric` and :mod:`course_kin.teaching.plotting`. The figure
is a plain Agg figure rendered to PNG bytes and shown in an ``ipywidgets.Image``: it needs no
matplotlib backend in the browser (no ipympl) and works the same in JupyterLab, Notebook 7 and VS
Code.
ipywidgets and matplotlib are imported only when an explorer is made.

>>> explorer = Explorer()
>>> explorer.values()["q1"], explorer.values()["dq5"], explorer.values()["magnification"]
(45.0, 0.425, 30.0)
>>> round(explorer.position_error_mm, 4)
4.5847
>>> explorer.set_values(dq1=0.0, dq2=0.0, dq3=0.0, dq4=0.0, dq5=0.0,
...                     dl0=0.0, dl1=0.0, dl2=0.0, dl3=0.0, dl4=0.0)
>>> explorer.position_error_mm
0.0
>>> explorer.set_values(q6=1.0)
Traceback (most recent call last):
...
ValueError: set_values: expected names among q1..q5, dq1..dq5, dl0..dl4, magnification, got 'q6'
"""

from __future__ import annotations

import io

import numpy as np

from course_kin._validate import describe, real_scalar
from course_kin.analysis.comparison import PoseComparison
from course_kin.model.chain import chain_numeric
from course_kin.model.scheme import KinematicScheme, check_scheme, joints_from_edge
from course_kin.numeric.pose import pose_function
from course_kin.teaching.explorer_settings import (  # noqa: F401 - the explorer's settings
    DEFAULT_ROBOT,
    JOINT_ERROR_RANGE,
    JOINT_RANGE,
    LENGTH_ERROR_RANGE,
    MAGNIFICATION_RANGE,
    default_scheme,
    joint_ranges,
    paper_presets,
    reach_mm,
)


def _vector(text: str, values) -> str:
    return text + "(" + ", ".join(f"{v:+9.3f}" for v in values) + ")"


class Explorer:
    """Sliders, a 3D drawing and a readout of one robot with its errors, kept in step.

    Parameters
    ----------
    scheme : KinematicScheme, optional
        The robot, any serial one (default: the FANUC LR Mate 100iB, read from its robot file).
        One slider per joint in its unit: degrees for a revolute joint (-180..180), mm for a
        prismatic one (plus or minus the robot's reach, :func:`reach_mm`), or the robot's
        ``joint_limits`` where it has them (:func:`joint_ranges`); its error slider in the
        same unit.
    preset : str
        The starting values, a key of ``presets`` (default: the first preset with errors, such
        as the paper's pose and errors, else the first).
    magnification : float
        How many times the errors are enlarged in the drawing of the real robot (not in the
        readout).
    figsize, dpi
        Size of the drawing (inches) and its resolution; the PNG is ``figsize * dpi`` pixels.
    presets : dict, optional
        Named slider values; default :func:`paper_presets`.

    Attributes
    ----------
    widget : ipywidgets.Box
        The whole explorer, to display in a notebook.
    sliders : dict
        ``name -> FloatSlider`` for ``q1..``, ``dq1..``, ``dl0..`` and ``"magnification"``.
    readout : str
        The readout as plain text (also shown in ``readout_widget``).
    image : ipywidgets.Image
        The drawing, as PNG bytes in ``image.value``.
    """

    def __init__(self, scheme: KinematicScheme | None = None, preset: str | None = None,
                 magnification: float = 30.0, figsize=(5.6, 5.0), dpi: int = 80,
                 presets: dict | None = None):
        scheme = default_scheme() if scheme is None else check_scheme(scheme)
        self.scheme = scheme
        self.presets = paper_presets(scheme) if presets is None else dict(presets)
        preset = self._starting_preset(preset)
        if isinstance(dpi, bool) or not isinstance(dpi, int) or dpi < 20:
            raise ValueError(f"dpi: expected an integer >= 20, got {describe(dpi)}")
        self.dpi = dpi
        self._fk = pose_function(scheme)
        self._q_names = list(scheme.joint_names)     # names, not symbols: no sympy
        self._dq_names = list(scheme.error_names[:scheme.n_joints])
        self._dl_names = list(scheme.error_names[scheme.n_joints:])
        self._units = scheme.joint_units
        self._holding = False
        self.updates = 0
        self._make_sliders(magnification, preset)
        self._make_buttons()
        self._make_drawing(figsize)
        self._make_layout()
        for s in self.sliders.values():
            s.observe(self._on_change, names="value")
        self.update()

    # -- building ----------------------------------------------------------------------------

    def _starting_preset(self, preset: str | None) -> str:
        if preset is None:
            preset = next(iter(k for k in self.presets if k.endswith("pose and errors")),
                          next(iter(self.presets)))
        if preset not in self.presets:
            raise ValueError(f"preset: expected one of {sorted(self.presets)}, got {preset!r}")
        return preset

    @staticmethod
    def _slider(name: str, unit: str, spec):
        import ipywidgets as w

        lo, hi, step, fmt = spec
        s = w.FloatSlider(value=0.0, min=lo, max=hi, step=step, description=f"{name} {unit}",
                          readout_format=fmt, continuous_update=False,
                          style={"description_width": "80px"}, layout=w.Layout(width="330px"))
        s.add_class("course-kin-slider")
        s.add_class(f"course-kin-{name}")
        return s

    def _make_sliders(self, magnification: float, preset: str) -> None:
        self.sliders = {}
        for name, unit, spec in zip(self._q_names, self._units, joint_ranges(self.scheme),
                                    strict=True):
            self.sliders[name] = self._slider(name, f"({unit})", spec)
        for name, unit in zip(self._dq_names, self._units, strict=True):
            self.sliders[name] = self._slider(name, f"({unit})", JOINT_ERROR_RANGE)
        for name in self._dl_names:
            self.sliders[name] = self._slider(name, "(mm)", LENGTH_ERROR_RANGE)
        self.sliders["magnification"] = self._slider("magnification", "(x)", MAGNIFICATION_RANGE)
        self.sliders["magnification"].description = "drawing x"
        self.sliders["magnification"].value = real_scalar(magnification, "magnification")
        for name, values in self.presets.items():
            self._check_values(values, f"presets[{name!r}]")
        for name, value in self.presets[preset].items():
            self.sliders[name].value = value

    def _make_buttons(self) -> None:
        import ipywidgets as w

        self.buttons = {}
        for name in self.presets:
            button = w.Button(description=name, layout=w.Layout(width="auto"))
            button.add_class("course-kin-preset")
            button.on_click(lambda _b, name=name: self.apply_preset(name))
            self.buttons[name] = button

    def _make_drawing(self, figsize) -> None:
        """The drawing: a figure that pyplot forgets at once (so the inline backend never shows
        it by itself), rendered to PNG by Agg on each update."""
        import matplotlib.pyplot as plt
        from matplotlib.ticker import MaxNLocator

        from course_kin.teaching import plotting

        self.figure, self.axes = plotting.new_axes_3d(figsize=figsize,
                                                      title="nominal (grey) and real (orange)")
        plt.close(self.figure)
        self.axes.view_init(elev=18, azim=40)
        for axis in (self.axes.xaxis, self.axes.yaxis, self.axes.zaxis):
            axis.set_major_locator(MaxNLocator(4))  # fewer tick labels: faster to render
        q, dq, dl, k = self._arrays()
        # Every frame on the nominal robot; on the real one the links and the tool frame, enough
        # to see both the position and the orientation error without doubling every label.
        self._nominal = plotting.draw_robot(self.axes, chain_numeric(self.scheme, q),
                                            color="0.45", label="nominal", frame_length=60.0,
                                            names=plotting.frame_names(self.scheme))
        frames_real = chain_numeric(self.scheme, q, dq=k * dq, dl=k * dl)
        self._real = plotting.draw_robot(self.axes, frames_real, color="tab:orange",
                                         label="real, errors magnified", show_frames=False,
                                         linestyle="--", linewidth=2.5)
        self._real_tool = plotting.draw_frame(self.axes, frames_real[-1], length=90.0,
                                              alpha=0.8)   # no label: it would cover the nominal
        self.axes.legend(loc="upper left", fontsize=8)

    def _make_layout(self) -> None:
        import ipywidgets as w

        width = self.figure.get_figwidth() * self.dpi
        self.image = w.Image(format="png", layout=w.Layout(width=f"{width:.0f}px"))
        self.image.add_class("course-kin-figure")
        self.readout_widget = w.HTML()
        self.readout_widget.add_class("course-kin-readout")

        def group(title, names):
            return [w.HTML(f"<b>{title}</b>")] + [self.sliders[n] for n in names]

        controls = w.VBox(
            group("Joint coordinates", self._q_names)
            + group("Joint errors dq", self._dq_names)
            + group("Length errors dl", self._dl_names)
            + group("Drawing", ["magnification"])
            + [w.HTML("<b>Presets</b>"), w.VBox(list(self.buttons.values()))]
        )
        self.widget = w.HBox([controls, w.VBox([self.image, self.readout_widget])])
        self.widget.add_class("course-kin-explorer")

    # -- state -------------------------------------------------------------------------------

    def values(self) -> dict[str, float]:
        """The current slider values by name (degrees, mm, and the magnification)."""
        return {name: float(s.value) for name, s in self.sliders.items()}

    def _check_values(self, values: dict, what: str) -> dict[str, float]:
        if not isinstance(values, dict):
            raise TypeError(f"{what}: expected a dict of name -> value, got {describe(values)}")
        checked = {}
        for name, value in values.items():
            if name not in self.sliders:
                groups = [f"{g[0]}..{g[-1]}" if len(g) > 1 else g[0]
                          for g in (self._q_names, self._dq_names, self._dl_names) if g]
                names = ", ".join(groups + ["magnification"])
                raise ValueError(f"{what}: expected names among {names}, got {name!r}")
            x = real_scalar(value, name)
            s = self.sliders[name]
            if not s.min <= x <= s.max:
                raise ValueError(f"{name}: expected a value in [{s.min:g}, {s.max:g}], got {x:g}")
            checked[name] = x
        return checked

    def set_values(self, **values) -> None:
        """Set several sliders at once (degrees, mm), then update once.

        Names: ``q1``.., ``dq1``.., ``dl0``.., ``magnification``; joints and their errors in
        degrees (revolute) or mm (prismatic). Values outside a slider's range are refused rather
        than silently clipped.
        """
        checked = self._check_values(values, "set_values")
        self._holding = True
        try:
            for name, x in checked.items():
                self.sliders[name].value = x
        finally:
            self._holding = False
        self.update()

    def apply_preset(self, name: str, **overrides) -> None:
        """Set the sliders to one of ``presets``, changed by ``overrides``, and update once.

        The magnification is kept unless given: ``apply_preset("paper pose, zero errors",
        dq5=0.425)`` sets the paper's pose with one joint error.
        """
        if name not in self.presets:
            raise ValueError(f"preset: expected one of {sorted(self.presets)}, got {name!r}")
        self.set_values(**{**self.presets[name], **overrides})

    def _on_change(self, _change) -> None:
        if not self._holding:
            self.update()

    def _arrays(self):
        v = self.values()
        q = joints_from_edge(self.scheme, [v[n] for n in self._q_names])   # radians or mm
        dq = joints_from_edge(self.scheme, [v[n] for n in self._dq_names])
        dl = np.array([v[n] for n in self._dl_names], dtype=float)
        return q, dq, dl, v["magnification"]

    # -- computing and drawing ---------------------------------------------------------------

    def update(self) -> None:
        """Recompute the poses and the errors, move the drawing, render it and the readout."""
        from course_kin.teaching import plotting

        q, dq, dl, k = self._arrays()
        # Readout: the vectorised model, nominal and real in one call, errors NOT magnified.
        T = self._fk(np.stack([q, q]), dq=np.stack([np.zeros_like(dq), dq]),
                     dl=np.stack([np.zeros_like(dl), dl]))
        self.comparison = PoseComparison(nominal=T[0], real=T[1])
        # Drawing: every frame, the real robot with magnified errors.
        frames_nominal = chain_numeric(self.scheme, q)
        frames_real = chain_numeric(self.scheme, q, dq=k * dq, dl=k * dl)
        self._nominal.update(frames_nominal)
        self._real.update(frames_real)
        self._real_tool.update(frames_real[-1])
        plotting.set_equal_3d(self.axes, np.vstack([self._nominal.origins(),
                                                    self._real.origins()]), margin=0.25)
        buffer = io.BytesIO()
        self.figure.savefig(buffer, format="png", dpi=self.dpi)
        self.image.value = buffer.getvalue()
        self.readout = self._readout_text(k)
        self.readout_widget.value = "<pre style='line-height:1.3'>" + self.readout + "</pre>"
        self.updates += 1

    @property
    def T_nominal(self) -> np.ndarray:
        """The nominal T_0_n of the current pose."""
        return self.comparison.nominal

    @property
    def T_real(self) -> np.ndarray:
        """The real T_0_n of the current pose, errors as set (not magnified)."""
        return self.comparison.real

    @property
    def position_error(self) -> np.ndarray:
        """``p_real - p_nominal`` (mm), errors not magnified."""
        return self.comparison.position_error

    @property
    def position_error_mm(self) -> float:
        """Distance between the real and the nominal tool point (mm), errors not magnified."""
        return self.comparison.position_error_mm

    @property
    def orientation_error_vector_deg(self) -> np.ndarray:
        """Rotation vector from the nominal to the real orientation (deg), not magnified."""
        return self.comparison.orientation_error_vector_deg

    @property
    def orientation_error_deg(self) -> float:
        """Angle between the real and the nominal tool orientation (deg), errors not magnified."""
        return self.comparison.orientation_error_deg

    @property
    def drawn_tool_gap_mm(self) -> float:
        """Distance between the drawn tool points (mm): the position error, magnified."""
        return float(np.linalg.norm(self._real.origins()[-1] - self._nominal.origins()[-1]))

    def _readout_text(self, k: float) -> str:
        v = self.values()
        if len(set(self._units)) == 1:
            pose = f"({', '.join(f'{v[n]:.1f}' for n in self._q_names)}) {self._units[0]}"
        else:
            pairs = zip(self._q_names, self._units, strict=True)
            pose = "(" + ", ".join(f"{v[n]:.1f} {unit}" for n, unit in pairs) + ")"
        return "\n".join([
            f"pose q = {pose}",
            _vector("tool point, nominal  p = ", self.T_nominal[:3, 3]) + " mm",
            _vector("tool point, real     p = ", self.T_real[:3, 3]) + " mm",
            _vector("position error  p_real - p_nom = ", self.position_error) + " mm",
            f"position error    |dp| = {self.position_error_mm:.3f} mm",
            _vector("orientation error  w = ", self.orientation_error_vector_deg) + " deg",
            f"orientation error |w|  = {self.orientation_error_deg:.4f} deg",
            f"(errors as set, not magnified; the drawing magnifies them x{k:g})",
        ])

    def close(self) -> None:
        """Close every widget of the explorer (they leave the kernel and the saved notebook)."""
        stack = [self.widget]
        while stack:
            widget = stack.pop()
            stack.extend(getattr(widget, "children", ()))
            for trait in ("layout", "style"):
                child = getattr(widget, trait, None)
                if child is not None and hasattr(child, "close"):
                    child.close()
            widget.close()

    #: What a notebook shows where the live widget cannot be drawn (a notebook opened but not run,
    #: a text-only viewer), instead of the widget tree's repr.
    PLACEHOLDER = "The error explorer: run this cell to get its sliders and live drawing."

    def _repr_mimebundle_(self, **kwargs):
        bundle = self.widget._repr_mimebundle_(**kwargs)
        if isinstance(bundle, dict) and "text/plain" in bundle:
            bundle = {**bundle, "text/plain": self.PLACEHOLDER}
        return bundle


def explore(scheme: KinematicScheme | None = None, **kwargs) -> Explorer:
    """Make an :class:`Explorer`, display it in the notebook, and return it.

    Keyword arguments go to :class:`Explorer`. Assign the result (``explorer = explore()``) to
    drive it from code, e.g. ``explorer.set_values(dq5=0.0)`` or ``print(explorer.readout)``.

    >>> import contextlib, io
    >>> with contextlib.redirect_stdout(io.StringIO()):      # outside a notebook display prints
    ...     explorer = explore()
    >>> print(explorer.readout.splitlines()[4])              # the paper's errors, as preset
    position error    |dp| = 4.585 mm
    """
    from IPython.display import display

    explorer = Explorer(scheme, **kwargs)
    display(explorer)
    return explorer
