"""render() against the CLI's bytes, the dict form against the TOML form, the options, the
float path and the Jupyter wrapper."""

import sys

import numpy as np
import pytest

import shade_render
from conftest import REPO, SCENES
from pngread import read_png

LIGHT_POINT = {
    "image": {"width": 480, "height": 360},
    "camera": {"eye": [0.0, 2.0, 6.0], "target": [0.0, 0.0, 0.0]},
    "ambient": {"intensity": 0.05},
    "light": [
        {
            "kind": "point",
            "position": [1.5, 2.5, 1.5],
            "intensity": 1.5,
            "attenuation": [1.0, 0.1, 0.05],
        }
    ],
    "material": {
        "plastic": {"ka": [0.8, 0.5, 0.2], "kd": [0.8, 0.5, 0.2], "ks": 0.4, "n": 10.0},
        "floor": {"ka": 0.6, "kd": 0.6, "ks": 0.0},
    },
    "object": [
        {"mesh": "sphere", "segments": 48, "material": "plastic"},
        {
            "mesh": "plane",
            "segments": 8,
            "material": "floor",
            "translate": [0.0, -1.0, 0.0],
            "scale": 6.0,
        },
    ],
}


def test_the_shipped_scenes_are_shipped():
    assert len(SCENES) >= 10, SCENES


@pytest.mark.parametrize("scene", SCENES, ids=[s.stem for s in SCENES])
def test_render_is_the_clis_png_byte_for_byte(scene, cli, tmp_path):
    png = tmp_path / f"{scene.stem}.png"
    run = cli("render", scene, "-o", png)
    assert run.returncode == 0, run.stderr
    expected = read_png(png)
    image = shade_render.render(str(scene))
    assert isinstance(image, np.ndarray)
    assert image.dtype == np.uint8 and image.shape == expected.shape
    assert image.shape[2] == 4
    assert np.array_equal(image, expected), f"{(image != expected).sum()} bytes differ"
    # In Jupyter: the same PNG as the file the CLI wrote, and a plain array through asarray.
    assert image._repr_png_() == png.read_bytes()
    assert type(np.asarray(image)) is np.ndarray


def test_the_options_are_the_clis(cli, tmp_path):
    scene = REPO / "assets" / "scenes" / "demo.toml"
    png = tmp_path / "small-flat.png"
    run = cli("render", scene, "-o", png, "--width", 96, "--height", 64, "--mode", "flat")
    assert run.returncode == 0, run.stderr
    image = shade_render.render(scene, width=96, height=64, mode="flat")
    assert image.shape == (64, 96, 4)
    assert np.array_equal(image, read_png(png))
    phong = shade_render.render(scene, width=96, height=64, mode="phong")
    assert not np.array_equal(image, phong), "the mode changed nothing"


def test_a_path_object_a_path_string_and_toml_text_agree():
    scene = REPO / "assets" / "scenes" / "light-point.toml"
    by_path = shade_render.render(scene, width=120, height=90)
    by_str = shade_render.render(str(scene), width=120, height=90)
    by_text = shade_render.render(scene.read_text(), width=120, height=90)
    assert np.array_equal(by_path, by_str) and np.array_equal(by_path, by_text)


def test_the_dict_form_is_the_toml_form():
    scene = REPO / "assets" / "scenes" / "light-point.toml"
    assert np.array_equal(shade_render.render(LIGHT_POINT), shade_render.render(scene))


@pytest.mark.skipif(sys.version_info < (3, 11), reason="tomllib is in the stdlib from 3.11")
@pytest.mark.parametrize("scene", SCENES, ids=[s.stem for s in SCENES])
def test_every_shipped_scene_as_a_dict(scene):
    import tomllib

    table = tomllib.loads(scene.read_text())
    options = dict(width=160, height=120)
    assert np.array_equal(
        shade_render.render(table, **options), shade_render.render(scene, **options)
    )


def test_a_none_value_is_an_absent_key():
    with_none = dict(LIGHT_POINT, shadows=None)
    assert np.array_equal(shade_render.render(with_none), shade_render.render(LIGHT_POINT))


TRIANGLE_OBJ = "v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n"


def test_toml_text_reads_relative_meshes_from_the_current_folder(tmp_path, monkeypatch):
    (tmp_path / "tri.obj").write_text(TRIANGLE_OBJ)
    text = '[image]\nwidth = 32\nheight = 32\n[[object]]\nmesh = "tri.obj"\n'
    monkeypatch.chdir(tmp_path)
    image = shade_render.render(text)
    assert image.shape == (32, 32, 4)
    monkeypatch.chdir(tmp_path.parent)
    with pytest.raises(shade_render.SceneError, match="tri.obj"):
        shade_render.render(text)


def test_the_result_is_writable_and_owned():
    image = shade_render.render(LIGHT_POINT, width=8, height=8)
    image[0, 0] = 7
    assert (image[0, 0] == 7).all()


def test_render_f32_is_the_linear_image():
    scene = dict(LIGHT_POINT, image={"width": 64, "height": 48, "encoding": "linear"})
    linear = shade_render.render_f32(scene)
    assert linear.dtype == np.float32 and linear.shape == (48, 64, 4)
    assert np.isfinite(linear).all()
    eight_bit = shade_render.render(scene).astype(np.int32)
    from_float = np.round(np.clip(linear, 0.0, 1.0) * 255.0).astype(np.int32)
    assert np.abs(from_float - eight_bit).max() <= 1
    assert linear[..., :3].max() > 0.1, "a black image"


def test_help_shows_the_signatures():
    doc = shade_render.render.__doc__
    assert "(H, W, 4)" in doc and "SceneError" in doc
    import inspect

    params = inspect.signature(shade_render.render).parameters
    assert list(params) == ["scene", "width", "height", "mode"]


def test_numpy_values_stand_in_a_dict_scene():
    plain = {**LIGHT_POINT, "image": {"width": 64, "height": 48}}
    with_numpy = {
        **plain,
        "image": {"width": np.int64(64), "height": np.uint16(48)},
        "camera": {"eye": np.array([0.0, 2.0, 6.0]), "target": (0.0, 0.0, 0.0)},
        "ambient": {"intensity": np.float32(0.05)},
    }
    assert np.array_equal(shade_render.render(plain), shade_render.render(with_numpy))


def test_what_numpy_computes_from_an_image_is_a_plain_value():
    image = shade_render.render(LIGHT_POINT, width=32, height=24)
    mean = image.mean()
    assert not isinstance(mean, shade_render.Image) and float(mean) > 0
    assert type(image / 255) is np.ndarray
    assert image._repr_png_() is not None


def test_an_existing_scene_path_holding_an_equals_sign_is_a_path(tmp_path):
    folder = tmp_path / "a=b"
    folder.mkdir()
    scene = folder / "light-point.toml"
    scene.write_text((REPO / "assets" / "scenes" / "light-point.toml").read_text())
    assert shade_render.render(str(scene), width=32, height=24).shape == (24, 32, 4)
