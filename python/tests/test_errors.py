"""Errors as exceptions: a bad scene says what the CLI says, a GPU failure raises GpuError, and
a Rust panic becomes InternalError rather than crossing the boundary."""

import os
import subprocess
import sys

import pytest

import shade_render
from conftest import BAD
from test_render import LIGHT_POINT

BAD_SCENES = sorted(p for p in BAD.glob("*.toml"))


def cli_message(stderr):
    """The error the CLI printed, as its Display text: `error: ` off the first line, the two
    spaces off the others."""
    lines = stderr.rstrip("\n").split("\n")
    lines = [line for line in lines if not line.startswith("  caused by: ")]
    assert lines[0].startswith("error: "), stderr
    first = lines[0][len("error: ") :]
    return "\n".join([first] + [line[2:] if line.startswith("  ") else line for line in lines[1:]])


def test_the_bad_scenes_are_there():
    assert len(BAD_SCENES) >= 15


@pytest.mark.parametrize("scene", BAD_SCENES, ids=[s.stem for s in BAD_SCENES])
def test_a_bad_scene_raises_what_the_cli_says(scene, cli, tmp_path):
    run = cli("render", scene, "-o", tmp_path / "x.png")
    assert run.returncode == 2, (run.returncode, run.stderr)
    with pytest.raises(shade_render.SceneError) as e:
        shade_render.render(str(scene))
    assert str(e.value) == cli_message(run.stderr)
    assert isinstance(e.value, shade_render.ShadeError)


def test_the_message_names_the_key_and_the_range():
    with pytest.raises(shade_render.SceneError) as e:
        shade_render.render(str(BAD / "fov-180.toml"))
    # As docs/python.md shows it.
    assert str(e.value) == (
        f"{BAD / 'fov-180.toml'}:2:13: "
        "`camera.fov_y_deg`: 180 is out of range: must be in (0, 180) degrees"
    )


def test_a_bad_dict_names_the_key_and_the_range(cli, tmp_path):
    light = dict(LIGHT_POINT["light"][0], intensity=-2.0)
    scene = dict(LIGHT_POINT, light=[light])
    with pytest.raises(shade_render.SceneError) as e:
        shade_render.render(scene)
    # The CLI's message for the same scene as a file, less its file:line:column.
    as_file = tmp_path / "bad.toml"
    as_file.write_text(
        (BAD.parent.parent / "assets/scenes/light-point.toml")
        .read_text()
        .replace("intensity = 1.5", "intensity = -2.0")
    )
    run = cli("render", as_file, "-o", tmp_path / "x.png")
    said = cli_message(run.stderr)
    key_and_range = said[said.index("`light[0].intensity`") :]
    assert str(e.value) == f"<dict>: {key_and_range}"
    assert "`light[0].intensity`: -2 is out of range" in str(e.value)


def test_an_unknown_dict_key_is_named():
    with pytest.raises(shade_render.SceneError, match=r"`camera.fov`: unknown field `fov`"):
        shade_render.render(dict(LIGHT_POINT, camera={"eye": [0, 0, 5], "fov": 30}))


def test_a_value_no_scene_holds_is_a_type_error():
    with pytest.raises(TypeError, match=r"`camera.eye\[1\]`: a object"):
        shade_render.render(dict(LIGHT_POINT, camera={"eye": [0, object(), 5]}))


def test_bad_options_say_the_range():
    with pytest.raises(shade_render.SceneError, match=r"`image.width`: 0 is out of range"):
        shade_render.render(LIGHT_POINT, width=0)
    with pytest.raises(ValueError, match=r"mode `gourad`: must be one of flat, gouraud, phong"):
        shade_render.render(LIGHT_POINT, mode="gourad")


def test_a_model_file_as_the_scene_says_it_is_not_rendered_yet():
    with pytest.raises(shade_render.ShadeError, match=r"model files .* not yet by shade_render"):
        shade_render.render("model.glb")


def test_a_missing_file_names_it():
    with pytest.raises(shade_render.SceneError, match=r"no-such\.toml: cannot read the scene file"):
        shade_render.render("no-such.toml")


def test_a_gpu_failure_raises_gpu_error():
    # The device is made once per process: a fresh one, made to fail (no adapter matches).
    code = (
        "import shade_render\n"
        "try:\n"
        "    shade_render.render({'image': {'width': 8, 'height': 8}})\n"
        "except shade_render.GpuError as e:\n"
        "    print('GpuError:', e)\n"
    )
    env = dict(os.environ, SHADE_EXPECT_ADAPTER="no-such-adapter")
    run = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
    )
    assert run.returncode == 0, run.stderr
    assert "GpuError: adapter `" in run.stdout, (run.stdout, run.stderr)
    assert "does not match SHADE_EXPECT_ADAPTER=`no-such-adapter`" in run.stdout


def test_a_rust_panic_becomes_an_exception():
    with pytest.raises(shade_render.InternalError) as e:
        shade_render._shade._test_panic()
    assert "a Rust panic inside shade: the test hook _test_panic was called" in str(e.value)
    assert isinstance(e.value, shade_render.ShadeError)
    assert isinstance(e.value, Exception)
    # The process goes on: the next render works.
    assert shade_render.render(LIGHT_POINT, width=8, height=8).shape == (8, 8, 4)


@pytest.mark.parametrize(
    "options, says",
    [
        ({"width": -1}, "`image.width`: -1 is out of range: must be in 1..=65536"),
        ({"height": 2**40}, "`image.height`: 1099511627776 is out of range: must be in 1..=65536"),
        ({"height": 2**20}, "`image.height`: 1048576 is out of range"),
        ({"width": True}, "`image.width`: True is not an image size"),
        ({"width": 3.5}, "`image.width`: 3.5 is not an image size"),
        ({"mode": 3}, "`mode`: 3 is not a shading mode"),
    ],
)
def test_bad_options_are_scene_errors_naming_the_option(options, says):
    with pytest.raises(shade_render.SceneError) as e:
        shade_render.render(LIGHT_POINT, **options)
    assert says in str(e.value)


def test_a_process_forked_after_the_device_was_made_is_refused_not_hung():
    # Before the guard the child's first render waited forever for driver threads that did
    # not survive the fork; it must now raise GpuError at once. In a subprocess, with a
    # timeout, so that a hang fails the test instead of stopping the suite.
    script = """
import os, sys
import shade_render
# A call that fails before any device is made marks nothing: a child forked after it renders.
try:
    shade_render.render({"image": {"width": 0}})
except shade_render.SceneError:
    pass
early = os.fork()
if early == 0:
    # Forked before any device: the child makes its own.
    image = shade_render.render({"image": {"width": 8, "height": 8}})
    os._exit(0 if image.shape == (8, 8, 4) else 5)
_, status = os.waitpid(early, 0)
if os.waitstatus_to_exitcode(status) != 0:
    sys.exit(10 + os.waitstatus_to_exitcode(status))
shade_render.render({"image": {"width": 8, "height": 8}})
pid = os.fork()
if pid == 0:
    try:
        shade_render.render({"image": {"width": 8, "height": 8}})
        os._exit(3)
    except shade_render.GpuError as e:
        os._exit(0 if "spawn" in str(e) else 4)
_, status = os.waitpid(pid, 0)
sys.exit(os.waitstatus_to_exitcode(status))
"""
    run = subprocess.run([sys.executable, "-c", script], timeout=120, capture_output=True)
    assert run.returncode == 0, (run.returncode, run.stderr.decode())
