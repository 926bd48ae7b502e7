"""One vocabulary (app.dynamics.vocabulary): every term kind the analysis produces (paper, §2)
and every zero class the classifier produces (Eqs. 5, 6) is a word of it, with a label and a
colour; function names have one canonical form (D21 → D12, D132 → D123)."""

from __future__ import annotations

import typing

import pytest

from app.analysis.terms import force_terms
from app.arm_files import load_arm
from app.dynamics.model import canonical_function_name, derive
from app.dynamics.vocabulary import (
    KIND_WORDS,
    KINDS,
    MODES,
    OVERLAY,
    ZERO_CLASS_WORDS,
    ZERO_CLASSES,
    Mode,
    TermKind,
    ZeroClass,
    vocabulary,
)
from app.dynamics.zeros import classify_zeros


def test_the_literals_and_the_words_agree() -> None:
    assert KINDS == typing.get_args(TermKind) == ("effective_inertia", "coupling_inertia",
                                                  "centripetal", "coriolis", "gravity",
                                                  "actuator_inertia", "viscous_friction",
                                                  "coulomb_friction")
    assert typing.get_args(ZeroClass) == ZERO_CLASSES
    assert typing.get_args(Mode) == MODES
    words = vocabulary()
    assert [w["id"] for w in words["term_kinds"]] == list(KINDS)
    assert [w["id"] for w in words["zero_classes"]] == list(ZERO_CLASSES)
    assert [w["id"] for w in words["overlay"]] == list(OVERLAY)


def test_zero_map_colours_are_distinct() -> None:
    """Symmetry, geometry and parameters each get their own colour, unlike the overlay's."""
    colours = [w.colour for w in ZERO_CLASS_WORDS.values()] + [w["colour"] for w in
                                                               vocabulary()["overlay"]]
    assert len(set(colours)) == len(colours)
    assert len({w.colour for w in KIND_WORDS.values()}) == len(KINDS)


def test_every_kind_of_term_is_a_word() -> None:
    model = derive(load_arm("planar_2r"), "numeric")
    produced = {t.kind for i in (1, 2) for t in force_terms(model, i, include_zero=True)}
    assert produced == set(KINDS)
    assert all(KIND_WORDS[k].label and KIND_WORDS[k].formula and KIND_WORDS[k].unit
               and KIND_WORDS[k].description.endswith(".") for k in produced)


def test_every_zero_class_is_a_word() -> None:
    """The Stanford arm gives eq5, eq6 (joint 3 prismatic), geometry, symmetry and nonzero; a
    planar 2R arm balanced about joint 2 gives ``parameters`` (numeric mode)."""
    stanford = load_arm("stanford")
    produced = {z.kind for z in classify_zeros(derive(stanford, "symbolic")).values()}
    arm = load_arm("planar_2r")
    link = arm.joints[1]
    balanced = arm.model_copy(update={"joints": (arm.joints[0], link.model_copy(
        update={"com": (-link.a, 0.0, 0.0)}))})
    produced |= {z.kind for z in classify_zeros(derive(balanced, "numeric")).values()}
    assert produced == set(ZERO_CLASSES)
    assert all(ZERO_CLASS_WORDS[c].description.endswith(".") for c in produced)


@pytest.mark.parametrize(("given", "canonical"), [
    ("D21", "D12"), ("D12", "D12"), ("D11", "D11"), ((2, 1), "D12"),
    ("D132", "D123"), ("D123", "D123"), ("D455", "D455"), ("D544", "D544"), ((6, 5, 4), "D645"),
    ("D6", "D6"), ((6,), "D6"),
])
def test_canonical_function_name(given, canonical) -> None:
    assert canonical_function_name(given) == canonical


@pytest.mark.parametrize("bad", ["X12", "D", "D1234", "Dab", ""])
def test_canonical_function_name_rejects_what_is_not_a_name(bad) -> None:
    with pytest.raises(ValueError, match="expected a name"):
        canonical_function_name(bad)
