"""The controller templates of examples/templates.py: each reads its skill's named fields,
plays its skill's episodes within the action box, and solves a fair share of them."""

import warnings

import pytest

from benchmark import evaluate
from examples.templates import TEMPLATES, make


@pytest.mark.parametrize(
    ("skill", "at_least"), [("go-to-ball", 0.8), ("turn-and-shoot", 0.5), ("shoot-goalie", 0.3)]
)
def test_each_template_plays_its_skill_within_the_action_box(skill, at_least):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an action outside [-1, 1] warns: a template's bug
        result = evaluate(make(skill), skill, episodes=20, workers=1)
    assert result.summary.success_rate >= at_least, result.summary
    assert set(TEMPLATES) == {"go-to-ball", "turn-and-shoot", "shoot-goalie"}


def test_a_skill_without_a_template_says_so():
    with pytest.raises(ValueError, match="no template for attack"):
        make("attack")
