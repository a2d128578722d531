"""The meshcat view of an arm or of a run, inline in a notebook: the static page in an iframe.

:func:`show` builds the same self-contained page as :func:`~toolkit.viewer.export_view` and
:func:`~toolkit.viewer.export_animation` and puts it into the ``srcdoc`` of an ``<iframe>``:
no file is written, no server is started and the page fetches nothing (its own
Content-Security-Policy forbids it). The returned :class:`InlineView` is displayed by
Jupyter through its ``_repr_html_``, so no IPython import is needed to build one.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from toolkit.errors import InputError
from toolkit.model.planar_model import PlanarModel
from toolkit.obstacles.shapes import Obstacle
from toolkit.simulation.result import SimulationResult
from toolkit.viewer.export import animation_commands, view_commands
from toolkit.viewer.static_html import render_html

#: Default height of the inline view [CSS px].
DEFAULT_HEIGHT = 420


@dataclass(frozen=True)
class InlineView:
    """A meshcat page shown inline (Jupyter calls :meth:`_repr_html_`).

    Attributes:
        page: The whole self-contained HTML page.
        height: Height of the iframe [CSS px].
    """

    page: str
    height: int = DEFAULT_HEIGHT

    def iframe(self) -> str:
        """The ``<iframe srcdoc=...>`` holding :attr:`page` (scripts allowed, nothing else)."""
        return (
            f'<iframe srcdoc="{html.escape(self.page, quote=True)}" sandbox="allow-scripts" '
            f'style="width: 100%; height: {self.height}px; border: 0;"></iframe>'
        )

    def _repr_html_(self) -> str:
        return self.iframe()


def show(
    subject: Any,
    q: npt.ArrayLike | SimulationResult | None = None,
    obstacles: Sequence[Obstacle] | None = None,
    title: str | None = None,
    height: int = DEFAULT_HEIGHT,
) -> InlineView:
    """The meshcat view of an arm at a configuration, or of a run, for inline display.

    ``show(model)`` draws the arm at its neutral configuration, ``show(model, q)`` at ``q``
    [rad], ``show(model, result)`` animates a :class:`~toolkit.simulation.SimulationResult`
    (play, pause and scrub in the viewer's controls). ``subject`` may also be anything with
    a ``model`` and ``obstacles`` (a scenario's run setup, whose obstacles are drawn unless
    ``obstacles`` is given) or with a ``setup`` and a ``result`` (a finished scenario run:
    ``show(run_scenario(...))``).

    Args:
        subject: A :class:`~toolkit.model.PlanarModel`, a run setup or a finished run.
        q: The configuration [rad] (length ``model.dof``) or a simulation result.
        obstacles: Obstacles to draw (default: the subject's, else none).
        title: The page title (default: the model's name).
        height: Height of the inline view [CSS px].

    Returns:
        The view; the last expression of a notebook cell displays it.

    Raises:
        InputError: A subject that holds no model, a configuration of the wrong length or
            with non-finite entries, or a height that is not a positive integer.
    """
    if isinstance(height, bool) or not isinstance(height, int) or height <= 0:
        raise InputError(f"height must be a positive integer [px], got {height!r}")
    setup = getattr(subject, "setup", None)
    if (
        q is None
        and setup is not None
        and isinstance(getattr(subject, "result", None), SimulationResult)
    ):
        subject, q = setup, subject.result
    model = subject if isinstance(subject, PlanarModel) else getattr(subject, "model", None)
    if not isinstance(model, PlanarModel):
        raise InputError(
            f"show() needs a PlanarModel, a run setup (.model) or a finished run (.setup, "
            f".result); got {type(subject).__name__}"
        )
    if obstacles is None:
        obstacles = tuple(getattr(subject, "obstacles", ()))
    name = title or model.name
    if isinstance(q, SimulationResult):
        if q.q.ndim != 2 or q.q.shape[1] != model.dof:
            raise InputError(
                f"the result has {q.q.shape[-1]} joints; the model '{model.name}' has {model.dof}"
            )
        commands = animation_commands(model, q, obstacles)
    else:
        configuration = model.neutral() if q is None else np.asarray(q, dtype=float)
        if configuration.shape != (model.dof,) or not np.all(np.isfinite(configuration)):
            raise InputError(
                f"q must hold {model.dof} finite joint angles [rad] for '{model.name}', "
                f"got shape {configuration.shape}"
            )
        commands = view_commands(model, configuration, obstacles)
    return InlineView(render_html(commands, name), height)
