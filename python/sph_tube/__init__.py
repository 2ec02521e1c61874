"""SPH simulator of confined, nearly incompressible liquid flow in 2D, with
walls as boundary surfaces: the ``sph`` command's simulator as a Python module.

A scene is built from a built-in case, a RON scene file, RON text or a dict,
with the command line's overrides; a :class:`Simulation` steps it by the rules
``sph run`` steps by, so the same scene ends in the same state, bit for bit;
:func:`run` runs a scene whole and writes exactly what ``sph run`` writes.

>>> import sph_tube
>>> scene = sph_tube.load("poiseuille", particles=300, overrides={"time.end": 0.05})
>>> sim = sph_tube.Simulation(scene)
>>> sim.run()
'end'
>>> sim.positions.shape
(300, 2)
"""

from __future__ import annotations

import os
from importlib.metadata import PackageNotFoundError, version
from typing import Any, Mapping, Optional, Union

from ._native import (
    MAX_SCENE_BYTES,
    CheckpointError,
    OutputError,
    Scene,
    SceneError,
    Simulation,
    SimulationError,
    case_source,
    cases,
    resume,
    run,
    source_hash,
)

try:
    __version__ = version("sph_tube")
except PackageNotFoundError:  # imported from a source tree, not installed
    __version__ = "unknown"

__all__ = [
    "CheckpointError",
    "MAX_SCENE_BYTES",
    "OutputError",
    "Scene",
    "SceneError",
    "Simulation",
    "SimulationError",
    "case_source",
    "cases",
    "load",
    "resume",
    "run",
    "source_hash",
]


def load(
    source: Union[str, "os.PathLike[str]", Mapping[str, Any], Scene, None] = None,
    *,
    particles: Optional[int] = None,
    neighbors: Optional[str] = None,
    overrides: Optional[Mapping[str, Any]] = None,
) -> Scene:
    """A scene, as ``sph run SOURCE --particles N --neighbors S --set K=V`` reads it.

    ``source`` is a path to a RON scene file, the name of a built-in case
    (a path that exists wins, as on the command line), a dict of the scene's
    fields (the form :meth:`Scene.to_dict` returns), a :class:`Scene` (to apply
    more overrides), or None for the default case (the paper's tube).
    ``overrides`` maps dotted paths to values, e.g.
    ``{"viscosity.alpha": 0.05, "walls.*.friction": 0.3, "density": "summation"}``.
    Raises :class:`SceneError` naming the file, the field and what is wrong.
    """
    opts = dict(particles=particles, neighbors=neighbors, overrides=overrides)
    if source is None:
        return Scene.case("tube", **opts)
    if isinstance(source, Scene):
        return source.with_overrides(overrides, particles=particles, neighbors=neighbors)
    if isinstance(source, Mapping):
        return Scene.from_dict(dict(source), **opts)
    if isinstance(source, (str, os.PathLike)):
        path = os.fspath(source)
        if os.path.exists(path) or not isinstance(source, str) or path not in cases():
            return Scene.from_file(path, **opts)
        return Scene.case(path, **opts)
    raise TypeError(
        f"load: source must be a path, a case name, a dict or a Scene, not {type(source).__name__}"
    )
