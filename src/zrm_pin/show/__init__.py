"""Pictures of the arm: the paper's figures (matplotlib), the meshcat viewer and its loopback server.

The public names, each imported on first use (PEP 562), so that ``import zrm_pin.show.figures`` (and so a
figure) loads neither meshcat nor the viewer:

* the figures of :mod:`zrm_pin.show.figures`, each returning a :class:`matplotlib.figure.Figure`:
  :func:`plot_reach` (Fig. 3), :func:`plot_workspace` (Fig. 4), :func:`plot_cases` (Fig. 5),
  :func:`plot_trajectory`, :func:`plot_robustness` (with :func:`plot_peak_histogram` and
  :func:`plot_sensitivity`), :func:`plot_pareto`, :func:`plot_attitude`, :func:`plot_conditioning` (the spatial
  arm), and :func:`save_png` to write one;
* the viewer of :mod:`zrm_pin.show.viewer`: :func:`show` (live, on 127.0.0.1), and the pages of
  :mod:`zrm_pin.show.pages`: :func:`export_html` and :func:`export_comparison_html` (self-contained pages),
  :func:`notebook_html` (a page embedded in a notebook);
* :func:`link_segments` (:mod:`zrm_pin.show.links`): each of the nine links' centre line at a configuration,
  placed by Pinocchio's forward kinematics [m].

Typical use::

    from zrm_pin import Arm, simulate
    from zrm_pin.cases import build_case
    from zrm_pin.show import plot_cases, save_png

    arm = Arm.exact()
    fig = plot_cases(arm, {"reactionless": simulate(arm, build_case("reactionless", arm).trajectory)})
    save_png(fig, "fig5.png")
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .figures import (
        plot_attitude,
        plot_cases,
        plot_conditioning,
        plot_pareto,
        plot_peak_histogram,
        plot_reach,
        plot_robustness,
        plot_sensitivity,
        plot_trajectory,
        plot_workspace,
        save_png,
    )
    from .links import link_segments
    from .pages import export_comparison_html, export_html, notebook_html
    from .viewer import show

#: Each public name and the module that defines it, imported on first use.
_EXPORTS = {
    **dict.fromkeys(("plot_attitude", "plot_cases", "plot_conditioning", "plot_pareto", "plot_peak_histogram",
                     "plot_reach", "plot_robustness", "plot_sensitivity", "plot_trajectory", "plot_workspace",
                     "save_png"),
                    ".figures"),
    "link_segments": ".links",
    **dict.fromkeys(("export_comparison_html", "export_html", "notebook_html"), ".pages"),
    "show": ".viewer",
}


def __getattr__(name: str) -> Any:
    """Import a public name on first use (PEP 562); any other name is not an attribute (a submodule, such as
    ``viewer``, is then imported by ``from zrm_pin.show import viewer`` as usual)."""
    if name not in _EXPORTS:
        raise AttributeError(f"module 'zrm_pin.show' has no attribute {name!r}")
    value = getattr(importlib.import_module(_EXPORTS[name], __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


__all__ = [
    "export_comparison_html",
    "export_html",
    "link_segments",
    "notebook_html",
    "plot_attitude",
    "plot_cases",
    "plot_conditioning",
    "plot_pareto",
    "plot_peak_histogram",
    "plot_reach",
    "plot_robustness",
    "plot_sensitivity",
    "plot_trajectory",
    "plot_workspace",
    "save_png",
    "show",
]
