"""Which specular chains a scene needs: words over R and T that its materials can produce."""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING

from .errors import SceneError

if TYPE_CHECKING:
    from .model import Scene

LETTERS = "RT"


def available_letters(scene: Scene) -> str:
    """The chain letters the materials used by triangles provide, in "RT" order.

    A conductor reflects (R); a dielectric refracts (T) and, with ``dielectric_reflection``,
    also reflects (R). Diffuse surfaces add nothing.
    """
    found = set()
    for name in scene.used_materials():
        kind = scene.materials[name].type
        if kind == "conductor":
            found.add("R")
        elif kind == "dielectric":
            found.add("T")
            if scene.dielectric_reflection:
                found.add("R")
    return "".join(letter for letter in LETTERS if letter in found)


def all_words(letters: str, max_length: int) -> list[str]:
    """Every word over ``letters`` of length 1..max_length, sorted by (length, word)."""
    words = [
        "".join(w)
        for n in range(1, max_length + 1)
        for w in itertools.product(sorted(letters), repeat=n)
    ]
    return sorted(words, key=lambda w: (len(w), w))


def chain_problem(word: object, letters: str, max_length: int) -> str | None:
    """What is wrong with an explicit chain, or None when the scene can produce it."""
    if not isinstance(word, str) or not word:
        return f"a chain is a non-empty string over {LETTERS}, got {word!r}"
    unknown = sorted(set(word) - set(LETTERS))
    if unknown:
        return f"'{word}': unknown letter '{unknown[0]}' (chains are words over R and T)"
    missing = sorted(set(word) - set(letters))
    if missing:
        what = {
            "R": "reflects (a conductor, or a dielectric with dielectric_reflection)",
            "T": "refracts (a dielectric)",
        }[missing[0]]
        return f"'{word}': no material used by the scene {what}"
    if len(word) > max_length:
        return f"'{word}' is longer than max_chain_length {max_length}"
    return None


def required_chains(scene: Scene) -> list[str]:
    """The chains to render: the scene's explicit ones (validated) or all possible words.

    Raises:
        SceneError: an explicit chain the scene cannot produce, naming it.
    """
    letters = available_letters(scene)
    if scene.chains is not None:
        for i, word in enumerate(scene.chains):
            problem = chain_problem(word, letters, scene.max_chain_length)
            if problem is None and word in scene.chains[:i]:
                problem = f"'{word}' is listed twice"
            if problem:
                raise SceneError(f"{scene.name}: integrator.chains[{i}]: {problem}")
        return list(scene.chains)
    return all_words(letters, scene.max_chain_length)
