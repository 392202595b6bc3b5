"""Required chains: the words over R and T that a scene's used materials can produce."""

from __future__ import annotations

import pytest

from specpoly.scene import SceneError, required_chains, shapes
from specpoly.scene.chains import all_words
from specpoly.scene.model import Camera, Material, PointLight, Scene

MATERIALS = {
    "floor": Material("floor", "diffuse"),
    "mirror": Material("mirror", "conductor"),
    "glass": Material("glass", "dielectric"),
}


def scene(*used, max_chain_length=1, dielectric_reflection=False, chains=None):
    meshes = [shapes.rectangle(1).with_material(m) for m in ("floor", *used)]
    return Scene(
        meshes,
        dict(MATERIALS),
        [PointLight((0.0, 0.0, 1.0), (1.0, 1.0, 1.0))],
        Camera((0.0, -1.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
        max_chain_length=max_chain_length,
        dielectric_reflection=dielectric_reflection,
        chains=chains,
        name="test.json",
    )


def test_mirrors_only_never_give_t():
    assert required_chains(scene("mirror")) == ["R"]
    assert required_chains(scene("mirror", max_chain_length=3)) == ["R", "RR", "RRR"]
    assert required_chains(scene("mirror", max_chain_length=2, dielectric_reflection=True)) == [
        "R",
        "RR",
    ]


def test_dielectrics_refract_and_reflect_only_when_asked():
    assert required_chains(scene("glass", max_chain_length=2)) == ["T", "TT"]
    assert required_chains(scene("glass", max_chain_length=2, dielectric_reflection=True)) == [
        "R",
        "T",
        "RR",
        "RT",
        "TR",
        "TT",
    ]
    assert required_chains(scene("glass", "mirror", max_chain_length=2)) == [
        "R",
        "T",
        "RR",
        "RT",
        "TR",
        "TT",
    ]


def test_unused_materials_and_diffuse_surfaces_add_nothing():
    # The dictionary holds a dielectric, but no triangle uses it.
    assert required_chains(scene("mirror", max_chain_length=2)) == ["R", "RR"]
    assert required_chains(scene()) == []


def test_words_are_sorted_by_length_then_alphabetically():
    words = all_words("RT", 3)
    assert len(words) == 2 + 4 + 8
    assert words == sorted(words, key=lambda w: (len(w), w))
    assert words[:6] == ["R", "T", "RR", "RT", "TR", "TT"]


def test_explicit_chains_are_kept_in_their_order():
    assert required_chains(scene("glass", "mirror", max_chain_length=2, chains=["TT", "R"])) == [
        "TT",
        "R",
    ]


@pytest.mark.parametrize(
    ("used", "chains", "message"),
    [
        (
            ("mirror",),
            ["R", "T"],
            "test.json: integrator.chains[1]: 'T': no material used by the scene refracts",
        ),
        (
            ("glass",),
            ["R"],
            "test.json: integrator.chains[0]: 'R': no material used by the scene reflects",
        ),
        (("mirror",), ["RX"], "test.json: integrator.chains[0]: 'RX': unknown letter 'X'"),
        (
            ("mirror",),
            ["RR"],
            "test.json: integrator.chains[0]: 'RR' is longer than max_chain_length 1",
        ),
        (("mirror",), [""], "test.json: integrator.chains[0]: a chain is a non-empty string"),
        (("mirror",), ["R", "R"], "test.json: integrator.chains[1]: 'R' is listed twice"),
    ],
)
def test_bad_explicit_chains_are_named(used, chains, message):
    with pytest.raises(SceneError) as error:
        required_chains(scene(*used, chains=chains))
    assert str(error.value).startswith(message), str(error.value)


def test_runtime_dict_carries_the_chains():
    assert scene("glass", max_chain_length=2).to_runtime()["chains"] == ["T", "TT"]
