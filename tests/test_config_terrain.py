"""A registered terrain's option written at the top level of a walk config (docs/guide/command-line.md)."""

import pytest

from bipedlab import config


def test_top_level_terrain_option_lands_in_terrain_options():
    s = config.parse_settings({"terrain": "slope", "slope": 0.03, "steps": 3})
    assert dict(s.scenario.terrain_options) == {"slope": 0.03}
    assert s.table["slope"] == 0.03  # the file's contents are echoed as written


def test_top_level_option_of_another_terrain_is_refused_naming_it():
    with pytest.raises(ValueError, match="'slope' is not an option of terrain 'flat'"):
        config.parse_settings({"terrain": "flat", "slope": 0.03})


def test_an_option_given_twice_is_refused():
    with pytest.raises(ValueError, match="'slope' given twice"):
        config.parse_settings({"terrain": "slope", "slope": 0.03, "terrain_options": {"slope": 0.02}})


def test_unknown_key_names_the_accepted_ones_and_the_terrain_options():
    with pytest.raises(ValueError, match=r"unknown key 'stepz'.*accepted: model.*terrain's option: .*slope"):
        config.parse_settings({"stepz": 3})
