"""scripts/mutants.py: every curated mutant still fits the code it mutates.

A mutant whose anchor no longer occurs in its file is not applied, so the suite's power
against that modelling error goes unmeasured without anyone noticing (three anchors had
drifted this way by session 13: the supports' damping sign, a race gap's depth and the
IMEX implicit diagonal). The check is text only, so it is cheap enough for every run; the
mutants themselves are run by hand (docs/testing.md)."""

from __future__ import annotations

import dataclasses

import pytest
from conftest import load_script


def test_every_mutant_anchor_occurs_in_its_file_as_often_as_listed():
    mutants = load_script("mutants")
    mutants.check_anchors(mutants.MUTANTS)


def test_a_mutant_whose_code_moved_is_named():
    mutants = load_script("mutants")
    moved = dataclasses.replace(mutants.MUTANTS[0], anchor="text the code does not hold")
    with pytest.raises(mutants.AnchorError, match=moved.name):
        mutants.check_anchors([moved])
