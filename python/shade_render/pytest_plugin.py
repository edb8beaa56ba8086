"""The pytest plugin of shade_render (registered through the ``pytest11`` entry point).

- The fixture ``shade_golden``: ``shade_golden.check(name, image_or_scene)`` compares an image
  (or the render of a scene) with ``tests/golden/NAME.png`` (the ini option
  ``shade_golden_dir``, relative to pytest's rootdir) under a tolerance;
  ``shade_golden.verify(name, scene)`` checks a render against shade's f64 reference.
- A missing reference fails and says how to create it; ``--shade-bless`` writes the missing and
  failing references, and is refused when ``CI`` is set.
- Artefacts (``NAME.actual.png``, ``NAME.diff.png``, ``NAME.report.json``) go under the test's
  ``tmp_path``; the failure message names them and carries the Rust failure's figures.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np
import pytest

import shade_render
from shade_render import _shade

_BLESS_HINT = (
    "with pytest: rerun with `--shade-bless` to write the missing and failing references "
    "(refused when CI is set)"
)


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("shade", "golden images with shade_render")
    group.addoption(
        "--shade-bless",
        action="store_true",
        default=False,
        help="write the missing and failing golden references of shade_golden (refused when "
        "CI is set)",
    )
    parser.addini(
        "shade_golden_dir",
        "folder of shade_golden's reference PNGs, relative to the rootdir",
        default="tests/golden",
    )


def pytest_configure(config: pytest.Config) -> None:
    if config.getoption("shade_bless", False) and _shade.in_ci():
        raise pytest.UsageError(
            "--shade-bless is refused: CI is set; references are blessed locally (or accepted "
            "from a downloaded run: `shade check --accept`)"
        )


_BLESSED = pytest.StashKey[List[str]]()


def pytest_terminal_summary(terminalreporter: Any, config: pytest.Config) -> None:
    blessed = config.stash.get(_BLESSED, [])
    if blessed:
        terminalreporter.section("shade_render: references written")
        for path in blessed:
            terminalreporter.write_line(path)


class ShadeGolden:
    """What the ``shade_golden`` fixture gives a test."""

    def __init__(self, refs: Path, out: Path, bless: bool, blessed: List[str]) -> None:
        #: The folder of reference PNGs.
        self.refs = refs
        #: Where this test's artefacts go (under its ``tmp_path``).
        self.out = out
        self._bless = "changed" if bless else None
        self._blessed = blessed

    def check(
        self,
        name: str,
        image_or_scene: Any,
        *,
        tolerance: shade_render.ToleranceLike = "default",
        width: Optional[int] = None,
        height: Optional[int] = None,
        mode: Optional[str] = None,
    ) -> Dict[str, Any]:
        """Compare an image (``(H, W, 4)`` ``uint8``), or the render of a scene (a path, TOML
        text or a dict, with ``width``, ``height`` and ``mode`` as ``render`` takes them), with
        ``<refs>/<name>.png``; fail the test with the figures and the artefacts' paths."""
        if isinstance(image_or_scene, np.ndarray):
            image = image_or_scene
        else:
            image = shade_render.render(image_or_scene, width=width, height=height, mode=mode)
        try:
            figures = shade_render.check_image(
                name, image, refs=self.refs, out=self.out, tolerance=tolerance, bless=self._bless
            )
            if figures["blessed"]:
                self._blessed.append(figures["blessed"])
            return figures
        except (shade_render.MismatchError, shade_render.MissingReferenceError) as e:
            message = f"{e}\n{_BLESS_HINT}"
        except shade_render.BlessRefusedError as e:
            message = str(e)
        # Outside the `except`: the failure alone, not chained to the exception it reports.
        pytest.fail(message, pytrace=False)

    def verify(
        self,
        name: str,
        scene: shade_render.SceneLike,
        *,
        width: Optional[int] = None,
        height: Optional[int] = None,
        mode: Optional[str] = None,
    ) -> shade_render.Verdict:
        """Verify the render of ``scene`` against shade's f64 reference (no stored image); fail
        the test with the verdict's sentence and the artefacts' paths."""
        verdict = shade_render.verify(
            scene, name=name, out=self.out, width=width, height=height, mode=mode
        )
        if not verdict.passed:
            pytest.fail(verdict.message, pytrace=False)
        return verdict


@pytest.fixture
def shade_golden(request: pytest.FixtureRequest, tmp_path: Path) -> ShadeGolden:
    """Golden images: ``shade_golden.check(name, image_or_scene)`` against
    ``tests/golden/NAME.png``; artefacts under ``tmp_path``."""
    config = request.config
    refs = Path(config.rootpath) / config.getini("shade_golden_dir")
    blessed = config.stash.setdefault(_BLESSED, [])
    bless = bool(config.getoption("shade_bless", False))
    return ShadeGolden(refs, tmp_path / "shade-golden", bless, blessed)


__all__ = ["ShadeGolden", "shade_golden"]
