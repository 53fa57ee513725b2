"""facevo from Python: evolve and render 3D facial expression animations.

The same library code as the ``facevo`` CLI (SPEC in docs/spec.md), bound with PyO3:

* :class:`Chromosome` and population files (:func:`read_population`, :func:`write_population`),
* :class:`Renderer` / :func:`render` -> uint8 RGBA frames ``(frames, H, W, 4)``,
* :class:`Poser` / :func:`pose` -> vertices per frame ``(frames, V, 3)`` and faces ``(T, 3)``,
* the IGA: :func:`similarity`, :func:`sim_i`, :func:`thresholds`, :class:`SimulatedUsers`,
  :class:`DiversityTracker`, :func:`evolve` (one generation), :func:`evolve_simulated`.

Errors are :class:`FacevoError` (a ``ValueError``) with the library's message.
"""

from __future__ import annotations

import operator
import threading
from typing import Optional, Sequence, Tuple, Union

from ._facevo import (
    GENE_COUNT,
    Chromosome,
    DiversityTracker,
    FacevoError,
    Individual,
    Poser,
    Renderer,
    SimulatedUsers,
    evolve,
    evolve_simulated,
    format_population,
    parse_population,
    read_population,
    sim_i,
    similarity,
    thresholds,
    write_population,
)

__all__ = [
    "GENE_COUNT",
    "Chromosome",
    "DiversityTracker",
    "FacevoError",
    "Individual",
    "Poser",
    "Renderer",
    "SimulatedUsers",
    "evolve",
    "evolve_simulated",
    "format_population",
    "parse_population",
    "pose",
    "read_population",
    "render",
    "sim_i",
    "similarity",
    "thresholds",
    "write_population",
]

# One renderer and one poser are kept and reused while the settings stay the same: opening a
# renderer (Vulkan device, pipelines) and preparing a rig's deformation cost far more than one
# small animation.
_renderer: Optional[Tuple[tuple, Renderer]] = None
_poser: Optional[Tuple[Optional[str], Poser]] = None
# Threads calling render() or pose() at once share the cache (the renderer itself takes turns).
_cache_lock = threading.Lock()


def _size_key(size) -> Union[int, Tuple[int, int]]:
    """``size`` as the cache key: an int (numpy integers too) or a (width, height) pair."""
    try:
        return operator.index(size)
    except TypeError:
        pass
    try:
        return tuple(size)
    except TypeError:
        raise TypeError(
            f"size: expected an int (square) or a (width, height) pair, got {size!r}") from None


def render(
    genes,
    size: Union[int, Tuple[int, int]] = 256,
    frame_cap: int = 10,
    easing: str = "smoothstep",
    *,
    depth: bool = False,
    msaa: int = 4,
    background: Tuple[int, int, int, int] = (232, 234, 238, 255),
    shadows: bool = True,
    adapter: str = "cpu",
    rig: Optional[str] = None,
):
    """Render the animation of ``genes`` (a :class:`Chromosome` or 134 numbers).

    Returns uint8 RGBA frames ``(frames, H, W, 4)`` (sRGB, straight alpha), or with
    ``depth=True`` a tuple ``(rgba, depth)`` with float32 view depth ``(frames, H, W)``.
    The renderer is opened on the first call and reused while the settings stay the same;
    hold a :class:`Renderer` yourself to keep several.
    """
    global _renderer
    size = _size_key(size)
    background = tuple(background)
    key = (size, msaa, background, depth, shadows, adapter, None if rig is None else str(rig))
    with _cache_lock:
        if _renderer is None or _renderer[0] != key:
            _renderer = None  # release the old device before opening another
            _renderer = (key, Renderer(size, msaa=msaa, background=background, depth=depth,
                                       shadows=shadows, adapter=adapter, rig=rig))
        renderer = _renderer[1]
    return renderer.render(genes, frame_cap, easing)


def pose(genes, frame_cap: int = 10, easing: str = "smoothstep", *, rig: Optional[str] = None):
    """Pose the animation of ``genes``: ``(vertices, faces)`` with float32 vertices per frame
    ``(frames, V, 3)`` and uint32 triangles ``(T, 3)``, ready for ``trimesh.Trimesh(v[i], f)``.
    The rig's deformation is prepared once and reused (hold a :class:`Poser` for colours).
    """
    global _poser
    key = None if rig is None else str(rig)
    with _cache_lock:
        if _poser is None or _poser[0] != key:
            _poser = (key, Poser(rig))
        p = _poser[1]
    return p.pose(genes, frame_cap, easing), p.faces
