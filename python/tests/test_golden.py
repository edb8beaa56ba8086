"""compare, check_image, verify and check over a folder, against the Rust library's figures
and the CLI's `shade check`."""

import html
import json
import re
import shutil

import numpy as np
import pytest

import shade_render
from conftest import REPO
from test_render import LIGHT_POINT


def pattern(w=32, h=24):
    y, x = np.mgrid[0:h, 0:w]
    image = np.zeros((h, w, 4), dtype=np.uint8)
    image[..., 0] = (x * 7 % 200 + 20).astype(np.uint8)
    image[..., 1] = (y * 11 % 200 + 20).astype(np.uint8)
    image[..., 2] = ((x + y) * 3 % 200 + 20).astype(np.uint8)
    image[..., 3] = 255
    return image


def test_compare_gives_the_figures_and_a_heat_map():
    reference = pattern()
    actual = reference.copy()
    actual[4, 3, 0] += 40
    c = shade_render.compare(reference, actual)
    assert not c.passed
    assert c.report["max_delta"] == 40
    assert c.report["bad_pixels"] == 1
    assert c.report["bad_bbox"] == [3, 4, 3, 4]
    assert c.report["worst"][0]["x"] == 3 and c.report["worst"][0]["y"] == 4
    assert any("hard_max" in f or "hard max" in f for f in c.failures), c.failures
    assert "max channel delta: 40 (hard_max 32)" in c.text
    # The heat map: the images' pixels (with a legend below), the bad one drawn apart.
    assert c.heat_map.dtype == np.uint8 and c.heat_map.shape[2] == 4
    assert c.heat_map.shape[0] >= 24 and c.heat_map.shape[1] >= 32
    assert not np.array_equal(c.heat_map[4, 3], c.heat_map[0, 0])
    same = shade_render.compare(reference, reference, "exact")
    assert same.passed and same.report["max_delta"] == 0 and same.failures == []


def test_a_tolerance_is_a_preset_or_fields():
    reference = pattern()
    actual = reference.copy()
    actual[0, 0, 1] += 5
    assert not shade_render.compare(reference, actual, "exact").passed
    assert shade_render.compare(reference, actual, {"per_channel": 5}).passed
    loose = shade_render.compare(reference, actual, {"preset": "loose"})
    assert loose.passed and loose.report["tolerance"]["per_channel"] == 8
    with pytest.raises(ValueError, match="unknown key `per_chanel`"):
        shade_render.compare(reference, actual, {"per_chanel": 5})
    with pytest.raises(ValueError, match="max_bad_fraction 2: must lie in 0.0..=1.0"):
        shade_render.compare(reference, actual, {"max_bad_fraction": 2.0})


def test_check_image_passes_fails_misses_and_blesses(tmp_path, monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.delenv("SHADE_BLESS", raising=False)
    refs, out = tmp_path / "refs", tmp_path / "out"
    image = shade_render.render(LIGHT_POINT, width=48, height=32)
    with pytest.raises(shade_render.MissingReferenceError) as e:
        shade_render.check_image("lp", image, refs=refs, out=out)
    assert "no reference image for `lp`" in str(e.value)
    assert (out / "lp.actual.png").is_file()
    blessed = shade_render.check_image("lp", image, refs=refs, out=out, bless="all")
    assert blessed["blessed"] == str(refs / "lp.png") and (refs / "lp.png").is_file()
    passed = shade_render.check_image("lp", image, refs=refs, out=out)
    assert passed["passed"] and passed["max_delta"] == 0 and passed["blessed"] is None
    changed = image.copy()
    changed[10:12, 10:12, :3] = 255 - changed[10:12, 10:12, :3]
    with pytest.raises(shade_render.MismatchError) as e:
        shade_render.check_image("lp", changed, refs=refs, out=out)
    report = json.loads(e.value.report)
    expected = shade_render.compare(image, changed)
    assert report["max_delta"] == expected.report["max_delta"]
    assert report["bad_pixels"] == expected.report["bad_pixels"] == 4
    for path in (e.value.actual, e.value.diff, e.value.report_json):
        assert path in str(e.value)
        assert (out / path.rsplit("/", 1)[1]).is_file()
    # The Rust message's figures, line for line.
    for line in expected.text.splitlines():
        assert line in str(e.value), line


def test_blessing_is_refused_under_ci(tmp_path, monkeypatch):
    monkeypatch.setenv("CI", "true")
    with pytest.raises(shade_render.BlessRefusedError, match="CI is set"):
        shade_render.check_image(
            "x", pattern(), refs=tmp_path / "refs", out=tmp_path / "out", bless="all"
        )
    assert not (tmp_path / "refs" / "x.png").exists()


def test_verify_a_shipped_scene(tmp_path):
    verdict = shade_render.verify(
        REPO / "assets" / "scenes" / "light-point.toml", name="light-point", out=tmp_path
    )
    assert verdict.passed, verdict.message
    assert verdict.figures["passed"] is True
    assert verdict.message.startswith("passed")
    assert (tmp_path / "light-point.verdict.json").is_file()


def test_check_a_folder_as_the_cli_does(cli, tmp_path, monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    monkeypatch.delenv("SHADE_BLESS", raising=False)
    scenes = tmp_path / "scenes"
    scenes.mkdir()
    for name in ("light-point", "light-spot", "cube-ambient"):
        shutil.copy(REPO / "assets" / "scenes" / f"{name}.toml", scenes)
    refs = tmp_path / "refs"
    # No references yet: every case is missing, in Python as in the CLI.
    missing = shade_render.check(scenes, refs=refs, out=tmp_path / "py-out")
    assert [c["status"] for c in missing["cases"]] == ["missing"] * 3
    blessed = shade_render.check(scenes, refs=refs, out=tmp_path / "py-out", bless="missing")
    assert [c["status"] for c in blessed["cases"]] == ["blessed"] * 3
    # The CLI agrees with the references Python blessed.
    run = cli("check", scenes, "--refs", refs, "--out", tmp_path / "cli-out")
    assert run.returncode == 0, run.stderr
    cli_results = json.loads((tmp_path / "cli-out" / "results.json").read_text())
    assert {c["status"] for c in cli_results["cases"]} == {"pass"}
    # A changed reference fails in both, with the same figures.
    broken = refs / "light-spot.png"
    run = cli("render", scenes / "light-point.toml", "-o", broken)
    assert run.returncode == 0, run.stderr
    py = shade_render.check(
        scenes, refs=refs, out=tmp_path / "py-out", junit=tmp_path / "py-out" / "junit.xml"
    )
    run = cli(
        "check", scenes, "--refs", refs, "--out", tmp_path / "cli-out",
        "--junit", tmp_path / "cli-out" / "junit.xml",
    )
    assert run.returncode == 1
    cli_results = json.loads((tmp_path / "cli-out" / "results.json").read_text())
    # The same report page and JUnit, but for the folder each names, the timings and the
    # hint on how to act (the CLI names its own flags).
    fixes = {c["name"]: c["fix"] for c in py["cases"] if c.get("fix")}
    cli_fixes = {c["name"]: c["fix"] for c in cli_results["cases"] if c.get("fix")}
    assert fixes.keys() == cli_fixes.keys() == {"light-spot"}

    def strip(text):
        for hint in (*fixes.values(), *cli_fixes.values()):
            for form in (hint, html.escape(hint, quote=True).replace("&#x27;", "&apos;")):
                text = text.replace(form, "")
        return re.sub(r'time="[0-9.]+"|[0-9.]+ s\b|py-out|cli-out', "", text)

    for report in ("index.html", "junit.xml"):
        ours = (tmp_path / "py-out" / report).read_text()
        theirs = (tmp_path / "cli-out" / report).read_text()
        assert "light-spot" in ours and "fail" in ours.lower(), report
        assert strip(ours) == strip(theirs), report
    messages = {c["name"]: c["message"] for c in py["cases"]}
    assert messages == {c["name"]: c["message"] for c in cli_results["cases"]}
    statuses = {c["name"]: c["status"] for c in py["cases"]}
    assert statuses == {"cube-ambient": "pass", "light-point": "pass", "light-spot": "fail"}
    assert statuses == {c["name"]: c["status"] for c in cli_results["cases"]}
    fig = {c["name"]: c["figures"] for c in py["cases"]}["light-spot"]
    cli_fig = {c["name"]: c["figures"] for c in cli_results["cases"]}["light-spot"]
    assert fig == cli_fig
    assert (tmp_path / "py-out" / "results.json").is_file()
    assert (tmp_path / "py-out" / "light-spot.diff.png").is_file()
    # A sidecar's rules judge its case, as in the CLI.
    (refs / "light-spot.check.toml").write_text("per_channel = 255\nhard_max = 255\n")
    py = shade_render.check(scenes, refs=refs, out=tmp_path / "py-out")
    assert {c["name"]: c["status"] for c in py["cases"]}["light-spot"] == "pass"


def test_check_bless_is_refused_under_ci(tmp_path, monkeypatch):
    monkeypatch.setenv("CI", "1")
    scenes = tmp_path / "scenes"
    scenes.mkdir()
    shutil.copy(REPO / "assets" / "scenes" / "light-point.toml", scenes)
    with pytest.raises(shade_render.BlessRefusedError):
        shade_render.check(scenes, refs=tmp_path / "refs", out=tmp_path / "out", bless="all")
    # Refused before anything was drawn or written, as `shade check --bless` is.
    assert not (tmp_path / "out").exists()


def test_check_reads_shade_bless_as_its_hint_says(tmp_path, monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    scenes = tmp_path / "scenes"
    scenes.mkdir()
    shutil.copy(REPO / "assets" / "scenes" / "light-point.toml", scenes)
    missing = shade_render.check(scenes, refs=tmp_path / "refs", out=tmp_path / "out")
    assert missing["cases"][0]["status"] == "missing"
    assert "SHADE_BLESS=light-point" in missing["cases"][0]["fix"]
    monkeypatch.setenv("SHADE_BLESS", "light-point")
    blessed = shade_render.check(scenes, refs=tmp_path / "refs", out=tmp_path / "out")
    assert blessed["cases"][0]["status"] == "blessed"


@pytest.mark.parametrize(
    "tolerance, says",
    [
        ({"per_channel": 300}, "tolerance: per_channel 300: must be an integer in 0..=255"),
        ({"hard_max": "big"}, "tolerance: hard_max 'big': must be an integer in 0..=255"),
        ({"max_bad_pixels": -1}, "tolerance: max_bad_pixels -1: must be an integer in 0..="),
    ],
)
def test_a_bad_tolerance_names_its_field_and_range(tolerance, says):
    image = np.zeros((4, 4, 4), dtype=np.uint8)
    with pytest.raises(ValueError) as e:
        shade_render.compare(image, image, tolerance)
    assert says in str(e.value)
    assert "heat_map" not in repr(shade_render.compare(image, image))
