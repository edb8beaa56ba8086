"""shade_render: shade's GPU renderer of the classic local illumination model, from Python.

Render a scene (a file path, TOML text or a dict with a scene file's keys) to an ``(H, W, 4)``
``uint8`` numpy array, compare images with golden references, verify a render against shade's
f64 reference, check a folder of scenes as ``shade check`` does, and write golden tests in
pytest with the ``shade_golden`` fixture (the plugin this wheel registers).

>>> import shade_render
>>> image = shade_render.render("assets/scenes/demo.toml", width=64, height=48)  # doctest: +SKIP
>>> image.shape, image.dtype  # doctest: +SKIP
((48, 64, 4), dtype('uint8'))

The GPU device is created on first use and kept for the life of the process; renders release
the GIL, and threads may render at once. The distribution is ``shade-render``; the import name
``shade_render``.
"""

from __future__ import annotations

import dataclasses
import json
import os
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _shade

# The drivers' environment, before any of them loads (shade::gpu::headless_environment: one
# Mesa shader cache per llvmpipe width; Mesa's device-select layer left out where it can only
# print errors). Only variables the process has not set are added.
for _name, _value in _shade.headless_environment():
    os.environ.setdefault(_name, _value)

from ._shade import (  # noqa: E402
    MAX_IMAGE_SIDE,
    BlessRefusedError,
    GoldenError,
    GpuError,
    InternalError,
    MismatchError,
    MissingReferenceError,
    SceneError,
    ShadeError,
)

__all__ = [
    "MAX_IMAGE_SIDE",
    "BlessRefusedError",
    "Comparison",
    "GoldenError",
    "GpuError",
    "Image",
    "InternalError",
    "MismatchError",
    "MissingReferenceError",
    "SceneError",
    "ShadeError",
    "Verdict",
    "adapter",
    "backend",
    "check",
    "check_image",
    "compare",
    "render",
    "render_f32",
    "verify",
]

__version__ = "0.1.0"

#: What ``render`` and the other functions take as a scene: a path (``str`` without a newline
#: or ``=``, or any ``os.PathLike``), TOML text (a ``str`` with a newline or ``=``), or a dict
#: with the keys of a scene file.
SceneLike = Union[str, "os.PathLike[str]", Mapping[str, Any]]
#: A tolerance: a preset name (``"exact"``, ``"default"``, ``"loose"``), or a dict of fields
#: (``per_channel``, ``max_bad_fraction``, ``hard_max``, ``max_bad_pixels``) set over a preset
#: (``"preset"``, by default ``"default"``).
ToleranceLike = Union[str, Mapping[str, Any]]

_MODEL_SUFFIXES = (".gltf", ".glb", ".obj")

#: The process that made the device (``None``: none made yet). A process forked after that
#: inherits a device whose driver threads did not come along: its first render would wait for
#: them forever, so it is refused instead.
_DEVICE_PID: Optional[int] = None


class _OnDevice:
    """Around a call that may make or use the device: refuses a device that the parent of a
    forked process made, and notes which process made it once one exists (a call that fails
    before making it, a bad scene say, notes nothing)."""

    def __enter__(self) -> None:
        if _DEVICE_PID is not None and _DEVICE_PID != os.getpid():
            raise GpuError(
                "this process was forked after shade_render made its device in the parent "
                f"(pid {_DEVICE_PID}): a GPU device does not survive fork. Start workers with "
                "multiprocessing's 'spawn' or 'forkserver' context "
                "(multiprocessing.get_context('spawn')), or fork before the first render"
            )

    def __exit__(self, *_: Any) -> None:
        global _DEVICE_PID
        if _DEVICE_PID is None and _shade.device_made():
            _DEVICE_PID = os.getpid()


_on_device = _OnDevice()


def _plain(value: Any) -> Any:
    """``value`` with numpy scalars and arrays turned into Python numbers and lists (a dict
    scene may hold them)."""
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    return value


def _options(
    width: Optional[int], height: Optional[int], mode: Optional[str]
) -> Tuple[Optional[int], Optional[int], Optional[str]]:
    """The render options, checked for their type: sizes are integers (the scene's own check
    then holds them to 1..=MAX_IMAGE_SIDE and says so), the mode a name."""
    sizes = []
    for name, v in (("image.width", width), ("image.height", height)):
        if v is not None:
            if isinstance(v, np.integer):
                v = int(v)
            if isinstance(v, bool) or not isinstance(v, int):
                raise SceneError(
                    f"`{name}`: {v!r} is not an image size: "
                    f"must be an integer in 1..={MAX_IMAGE_SIDE}"
                )
            if not 0 <= v < 2**32:
                raise SceneError(f"`{name}`: {v} is out of range: must be in 1..={MAX_IMAGE_SIDE}")
        sizes.append(v)
    if mode is not None and not isinstance(mode, str):
        raise SceneError(
            f"`mode`: {mode!r} is not a shading mode: must be \"flat\", \"gouraud\" or \"phong\""
        )
    return sizes[0], sizes[1], mode



class Image(np.ndarray):
    """An ``(H, W, 4)`` ``uint8`` RGBA image: a numpy array that Jupyter displays as a picture.

    It is an ``np.ndarray`` subclass, so everything numpy takes it as it is; ``np.asarray(image)``
    gives the plain array.
    """

    def __new__(cls, array: Any) -> "Image":
        return np.asarray(array).view(cls)

    def __array_wrap__(self, array: Any, context: Any = None, return_scalar: bool = False) -> Any:
        """What numpy computes from an image (``img.mean()``, ``img / 255``) is a plain array,
        or a Python-level scalar for a reduction: a picture no more."""
        plain = np.asarray(array)
        if return_scalar or plain.ndim == 0:
            return plain[()]
        return plain

    def _repr_png_(self) -> Optional[bytes]:
        """The image as PNG, as ``shade render`` writes it (``None`` unless ``(H, W, 4)`` uint8)."""
        if self.ndim != 3 or self.shape[2] != 4 or self.dtype != np.uint8:
            return None
        pixels = np.ascontiguousarray(self).tobytes()
        return _shade.encode_png(pixels, self.shape[1], self.shape[0])


def _scene(scene: SceneLike) -> Tuple[str, Any]:
    """The kind (``path``, ``toml``, ``table``) and value the Rust module takes."""
    if isinstance(scene, os.PathLike):
        scene = os.fspath(scene)
        if not isinstance(scene, str):
            raise TypeError("a scene path must be a str path, not bytes")
        kind = "path"
    elif isinstance(scene, Mapping):
        return "table", _plain(scene)
    elif isinstance(scene, str):
        # Text with a newline or `=` is TOML, but for an existing scene file's path.
        toml_like = "\n" in scene or "=" in scene
        is_file = (
            "\n" not in scene
            and scene.lower().endswith((".toml", *_MODEL_SUFFIXES))
            and os.path.isfile(scene)
        )
        kind = "toml" if toml_like and not is_file else "path"
    else:
        raise TypeError(
            f"a scene is a path, TOML text or a dict, not {type(scene).__name__}"
        )
    if kind == "path" and scene.lower().endswith(_MODEL_SUFFIXES):
        raise ShadeError(
            f"{scene}: model files (.gltf, .glb, .obj) are rendered by the CLI "
            "(`shade render`), not yet by shade_render; give a scene file (.toml)"
        )
    return kind, scene


def render(
    scene: SceneLike,
    *,
    width: Optional[int] = None,
    height: Optional[int] = None,
    mode: Optional[str] = None,
) -> Image:
    """Render ``scene`` to an ``(H, W, 4)`` ``uint8`` RGBA array, encoded as the scene says.

    ``scene`` is a scene file path, TOML text or a dict with the same keys. ``width`` and
    ``height`` override the image size and ``mode`` (``"flat"``, ``"gouraud"``, ``"phong"``)
    the shading mode of every object, as ``shade render --width --height --mode`` do. For a
    scene file the pixels are those of ``shade render SCENE -o X.png``, byte for byte.

    Raises ``SceneError`` for a bad scene or option (the CLI's message: file, line, column,
    key and range), ``GpuError`` when the GPU fails or in a process forked after the device
    was made (use multiprocessing's ``spawn`` context), ``TypeError`` for a scene of another
    type.
    """
    kind, value = _scene(scene)
    options = _options(width, height, mode)
    with _on_device:
        data, h, w = _shade.render(kind, value, *options)
    return Image(np.frombuffer(data, dtype=np.uint8).reshape(h, w, 4))


def render_f32(
    scene: SceneLike,
    *,
    width: Optional[int] = None,
    height: Optional[int] = None,
    mode: Optional[str] = None,
) -> np.ndarray:
    """Render ``scene`` into a float target: ``(H, W, 4)`` ``float32``, linear values after the
    scene's tone map (``tone_map = "none"`` keeps values above 1). Options as ``render``."""
    kind, value = _scene(scene)
    options = _options(width, height, mode)
    with _on_device:
        data, h, w = _shade.render_f32(kind, value, *options)
    return np.frombuffer(data, dtype=np.float32).reshape(h, w, 4)


def adapter() -> str:
    """The adapter shade renders on, in one line (creating the device if need be)."""
    with _on_device:
        return _shade.adapter()


def backend() -> str:
    """The wgpu backend shade renders on, in lower case (``vulkan``, ``gl``, ...)."""
    with _on_device:
        return _shade.backend()


def _rgba(image: Any, what: str) -> Tuple[bytes, Tuple[int, int]]:
    """``image`` as RGBA8 bytes and ``(width, height)``; ``(H, W, 3)`` gets an opaque alpha."""
    array = np.asarray(image)
    if array.dtype != np.uint8:
        raise TypeError(f"{what}: the image must be uint8, not {array.dtype}")
    if array.ndim == 3 and array.shape[2] == 3:
        alpha = np.full(array.shape[:2] + (1,), 255, dtype=np.uint8)
        array = np.concatenate([array, alpha], axis=2)
    if array.ndim != 3 or array.shape[2] != 4:
        raise ValueError(f"{what}: the image must be (H, W, 4) RGBA, not {array.shape}")
    return np.ascontiguousarray(array).tobytes(), (array.shape[1], array.shape[0])


def _tolerance(tolerance: ToleranceLike) -> Tuple[str, Optional[str]]:
    if isinstance(tolerance, str):
        return tolerance, None
    fields = _plain(dict(tolerance))
    preset = fields.pop("preset", "default")
    if not isinstance(preset, str):
        raise ValueError(f"tolerance: preset {preset!r}: must be \"exact\", \"default\" or \"loose\"")
    # The integer fields' types and ranges, in the words the library uses for the fraction's
    # (`max_bad_fraction 2: must lie in 0.0..=1.0`), which it checks itself.
    for key, high in _TOLERANCE_COUNTS.items():
        v = fields.get(key)
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= high):
            raise ValueError(f"tolerance: {key} {v!r}: must be an integer in 0..={high}")
    return preset, json.dumps(fields)


#: The largest value of each integer field of a tolerance.
_TOLERANCE_COUNTS = {"per_channel": 255, "hard_max": 255, "max_bad_pixels": 2**64 - 1}


@dataclasses.dataclass(frozen=True)
class Comparison:
    """What ``compare`` found."""

    #: Whether every rule of the tolerance held.
    passed: bool
    #: The figures (``shade::golden::Report`` as a dict: ``max_delta``, ``bad_pixels``,
    #: ``bad_fraction``, ``bad_bbox``, ``worst``, ``tolerance``, ...).
    report: Dict[str, Any]
    #: One sentence per broken rule; empty when it passed.
    failures: List[str]
    #: The figures in words, as the Rust failure message gives them.
    text: str
    #: The heat map, ``(H, W, 4)`` ``uint8``: dark grey equal, light grey within the tolerance,
    #: red to yellow beyond it (left out of the repr: it is the size of the image).
    heat_map: Image = dataclasses.field(repr=False)


def compare(reference: Any, actual: Any, tolerance: ToleranceLike = "default") -> Comparison:
    """Compare two RGBA images (``(H, W, 4)`` ``uint8``) under ``tolerance``, as shade's golden
    tests do: figures, broken rules and a heat map."""
    ref, ref_size = _rgba(reference, "reference")
    act, act_size = _rgba(actual, "actual")
    preset, overrides = _tolerance(tolerance)
    report, failures, text, heat, h, w = _shade.compare(
        ref, ref_size, act, act_size, preset, overrides
    )
    report = json.loads(report)
    heat_map = Image(np.frombuffer(heat, dtype=np.uint8).reshape(h, w, 4))
    return Comparison(report["passed"], report, failures, text, heat_map)


def check_image(
    name: str,
    image: Any,
    *,
    refs: Union[str, "os.PathLike[str]"],
    out: Union[str, "os.PathLike[str]"],
    tolerance: ToleranceLike = "default",
    bless: Optional[str] = None,
) -> Dict[str, Any]:
    """Check ``image`` against ``<refs>/<name>.png`` as ``shade::golden::Checker`` does, with
    artefacts (``<name>.actual.png``, ``.diff.png``, ``.report.json``) in ``out``.

    ``bless``: ``None`` reads ``SHADE_BLESS``; else ``"all"``, ``"missing"``, ``"changed"`` or
    names, as ``SHADE_BLESS`` takes them (refused when ``CI`` is set). Returns the figures;
    raises ``MismatchError`` (attributes ``report``, ``actual``, ``diff``, ``report_json``,
    ``reference``), ``MissingReferenceError``, ``BlessRefusedError`` or ``GoldenError``, each
    with the Rust message.
    """
    pixels, size = _rgba(image, name)
    preset, overrides = _tolerance(tolerance)
    report, blessed = _shade.check(
        name, pixels, size, os.fspath(refs), os.fspath(out), preset, overrides, bless
    )
    figures = json.loads(report)
    figures["blessed"] = blessed
    return figures


@dataclasses.dataclass(frozen=True)
class Verdict:
    """What ``verify`` found."""

    #: Whether the render is within the f64 reference's bounds.
    passed: bool
    #: The verdict's sentence; on failure with the artefacts' paths, as ``shade verify`` says.
    message: str
    #: The verdict's figures (``NAME.verdict.json`` as a dict).
    figures: Dict[str, Any]


def verify(
    scene: SceneLike,
    *,
    name: str = "scene",
    out: Union[str, "os.PathLike[str]"] = "shade-verify",
    width: Optional[int] = None,
    height: Optional[int] = None,
    mode: Optional[str] = None,
) -> Verdict:
    """Verify ``scene``'s render against shade's f64 reference, with no stored image (``shade
    verify``): the verdict, and on failure the images of the guilty terms, go to ``out``."""
    kind, value = _scene(scene)
    options = _options(width, height, mode)
    with _on_device:
        passed, message, figures = _shade.verify(kind, value, name, os.fspath(out), *options)
    return Verdict(passed, message, json.loads(figures) if figures else {})


def check(
    folder: Union[str, "os.PathLike[str]"],
    *,
    refs: Union[str, "os.PathLike[str]"],
    out: Union[str, "os.PathLike[str]"] = "shade-check",
    tolerance: ToleranceLike = "default",
    bless: Optional[str] = None,
    junit: Optional[Union[str, "os.PathLike[str]"]] = None,
) -> Dict[str, Any]:
    """Render every scene file of ``folder`` and compare each with ``<refs>/<name>.png``, as
    ``shade check FOLDER --refs REFS --out OUT`` does (a scene's ``[check]`` table and
    ``<name>.check.toml`` sidecars included). Writes artefacts, ``results.json`` (which
    ``shade check --accept`` reads) and the HTML report ``index.html`` into ``out``, and with
    ``junit`` JUnit XML there, as ``--junit`` does; returns the results as a dict (``cases``:
    ``name``, ``status``, ``message``, ``figures``, ...).

    ``bless``: ``None`` reads ``SHADE_BLESS`` (unset: compare only), else ``"missing"``,
    ``"changed"`` or ``"all"``; refused (``BlessRefusedError``) when ``CI`` is set.
    """
    preset, overrides = _tolerance(tolerance)
    if bless is not None and _shade.in_ci():
        # Refused before anything is drawn, as `shade check --bless` is.
        raise BlessRefusedError(
            f"check(bless={bless!r}) is refused: CI is set; references are blessed locally "
            "(or accepted from a downloaded run: `shade check --accept`)"
        )
    with _on_device:
        results = _shade.check_folder(
            os.fspath(folder),
            os.fspath(refs),
            os.fspath(out),
            preset,
            overrides,
            bless,
            None if junit is None else os.fspath(junit),
        )
    return json.loads(results)
