"""The pytest plugin, through pytest's own pytester: pass, fail (with the figures and the
artefacts' paths), missing (saying how to create it), bless, and bless refused under CI."""

import re
from pathlib import Path

import pytest

from conftest import REPO

SCENE = REPO / "assets" / "scenes" / "light-point.toml"

GOLDEN_TEST = f'''
import os
import numpy as np
import shade_render

SCENE = {str(SCENE)!r}

def image():
    img = shade_render.render(SCENE, width=48, height=32)
    if os.environ.get("PLANT_CHANGE"):
        img[10:14, 10:14, :3] = 255 - img[10:14, 10:14, :3]
    return img

def test_an_image(shade_golden):
    shade_golden.check("lp-image", image())

def test_a_scene(shade_golden):
    shade_golden.check("lp-scene", SCENE, width=48, height=32)
'''


@pytest.fixture
def project(pytester, monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.delenv("SHADE_BLESS", raising=False)
    monkeypatch.delenv("PLANT_CHANGE", raising=False)
    pytester.makepyfile(test_golden_images=GOLDEN_TEST)
    return pytester


def refs(pytester):
    return Path(pytester.path) / "tests" / "golden"


def test_the_plugin_is_registered(project):
    result = project.runpytest("--help")
    result.stdout.fnmatch_lines(["*--shade-bless*"])
    result = project.runpytest("--fixtures")
    result.stdout.fnmatch_lines(["*shade_golden*"])


def test_missing_then_bless_then_pass_then_fail(project, monkeypatch):
    # Missing: fails, saying where the actual image went and how to create the reference.
    result = project.runpytest()
    result.assert_outcomes(failed=2)
    out = result.stdout.str()
    assert "no reference image for `lp-image`" in out
    assert "--shade-bless" in out
    assert out.count("lp-image.actual.png for inspection") == 1, "said more than once"
    assert "During handling of the above exception" not in out
    actual = re.search(r"written to (\S+lp-image\.actual\.png)", out).group(1)
    assert Path(actual).is_file() and "shade-golden" in actual
    assert not refs(project).exists()

    # Bless: writes both references and passes.
    result = project.runpytest("--shade-bless")
    result.assert_outcomes(passed=2)
    result.stdout.fnmatch_lines(["*shade_render: references written*", "*golden/lp-image.png"])
    assert (refs(project) / "lp-image.png").is_file()
    assert (refs(project) / "lp-scene.png").is_file()

    # Pass: nothing changed (and nothing written).
    result = project.runpytest()
    result.assert_outcomes(passed=2)
    assert "references written" not in result.stdout.str()

    # Fail: a planted change, with the Rust message's figures and the artefacts' paths.
    monkeypatch.setenv("PLANT_CHANGE", "1")
    result = project.runpytest()
    result.assert_outcomes(passed=1, failed=1)
    out = result.stdout.str()
    assert "golden image `lp-image` does not match its reference" in out
    assert "max channel delta: " in out and "pixels with delta > 2: 16 = " in out
    assert "broken rules:" in out
    for kind in ("actual", "diff", "report"):
        path = re.search(rf"^{kind}: +(\S+)", out, re.M).group(1)
        assert Path(path).is_file(), path
        assert "pytest-" in path, f"{path} is not under pytest's temporary folder"
    assert "--shade-bless" in out


def test_shade_bless_the_variable_blesses_one_name(project, monkeypatch):
    monkeypatch.setenv("SHADE_BLESS", "lp-scene")
    result = project.runpytest()
    result.assert_outcomes(passed=1, failed=1)
    assert (refs(project) / "lp-scene.png").is_file()
    assert not (refs(project) / "lp-image.png").exists()


def test_bless_is_refused_under_ci(project, monkeypatch):
    monkeypatch.setenv("CI", "true")
    result = project.runpytest("--shade-bless")
    assert result.ret == pytest.ExitCode.USAGE_ERROR
    result.stderr.fnmatch_lines(["*--shade-bless is refused: CI is set*"])
    assert not refs(project).exists()


def test_verify_in_a_test(pytester):
    pytester.makepyfile(
        f'''
def test_verified(shade_golden):
    verdict = shade_golden.verify("lp", {str(SCENE)!r}, width=64, height=48)
    assert verdict.passed
'''
    )
    pytester.runpytest().assert_outcomes(passed=1)


def test_a_failed_verdict_fails_the_test_with_its_sentence(pytester):
    # No shipped scene fails verify on a working GPU (the Rust tests plant shader bugs for
    # that): the verdict is planted here, to show the fixture fails with its message.
    pytester.makepyfile(
        f'''
import shade_render

def test_verified(shade_golden, monkeypatch):
    failed = shade_render.Verdict(False, "verify `lp` failed: specular of light 1 (point): 3 "
                                  "pixels over their bound", {{}})
    monkeypatch.setattr(shade_render, "verify", lambda *a, **k: failed)
    shade_golden.verify("lp", {str(SCENE)!r})
'''
    )
    result = pytester.runpytest()
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*verify `lp` failed: specular of light 1 (point): 3 pixels*"])

