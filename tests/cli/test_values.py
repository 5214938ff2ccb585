"""Reading the command line's values (vislight.cli.values): numbers, colours, sizes, ``--set``
and negative numbers after an option, each error naming its option."""

from __future__ import annotations

import argparse

import pytest

from vislight.cli.errors import CliError
from vislight.cli.values import (
    colour,
    floats,
    join_negative_values,
    positive_int,
    size,
    split_sets,
)
from vislight.models import default_registry
from vislight.models.schema import ParamValueError
from vislight.scene.limits import MAX_IMAGE_SIDE


def test_floats_reads_exactly_n_numbers_and_names_the_option():
    assert floats("1, -2.5,3e1", 3, "--light-dir") == (1.0, -2.5, 30.0)
    assert floats("0.25", 1, "--x") == (0.25,)
    with pytest.raises(
        CliError, match=r"--light-dir: expected 3 comma-separated numbers, got '1,2'"
    ):
        floats("1,2", 3, "--light-dir")
    with pytest.raises(CliError, match="--light-dir: .*'1,a,3'"):
        floats("1,a,3", 3, "--light-dir")
    with pytest.raises(CliError, match="--x"):
        floats("", 1, "--x")


def test_a_colour_is_one_grey_value_or_three():
    assert colour("0.5", "--background") == (0.5, 0.5, 0.5)
    assert colour("1,0,0.25", "--background") == (1.0, 0.0, 0.25)
    with pytest.raises(CliError, match="--background: expected 3"):
        colour("1,0", "--background")
    with pytest.raises(CliError, match="--background: expected 1"):
        colour("grey", "--background")


def test_a_size_is_w_or_wxh_within_the_image_limit():
    assert size("64") == (64, 64)
    assert size(" 640x480 ") == (640, 480)
    assert size("3X2") == (3, 2)
    assert size(f"1x{MAX_IMAGE_SIDE}") == (1, MAX_IMAGE_SIDE)
    for bad in ("", "64x", "x64", "-5", "6.5", "64x48x2"):
        with pytest.raises(CliError, match="--size: expected W or WxH"):
            size(bad)
    with pytest.raises(CliError, match=f"0x10 is outside 1..{MAX_IMAGE_SIDE}"):
        size("0x10")
    with pytest.raises(CliError, match="outside"):
        size(str(MAX_IMAGE_SIDE + 1))


def test_a_positive_int_is_at_least_one_and_at_most_its_limit():
    assert positive_int(None, "--spp") is None
    assert positive_int(1, "--spp") == 1
    assert positive_int(8, "--spp", most=8) == 8
    with pytest.raises(CliError, match="--spp must be at least 1, got 0"):
        positive_int(0, "--spp")
    with pytest.raises(CliError, match="--spp must be at most 8, got 9"):
        positive_int(9, "--spp", most=8)


def test_sets_go_to_the_models_parameters_or_the_material():
    phong = default_registry().get("phong")
    params, material = split_sets(phong, ["shininess=20", " kd =0.5", "ks=1,0,0"])
    assert params == {"shininess": 20.0}
    assert material == {"kd": 0.5, "ks": (1.0, 0.0, 0.0)}  # a grey value, coerced later
    assert split_sets(phong, []) == ({}, {})
    with pytest.raises(CliError, match="--set: expected PARAM=VALUE, got 'shininess'"):
        split_sets(phong, ["shininess"])
    with pytest.raises(CliError, match="--set: expected PARAM=VALUE"):
        split_sets(phong, ["=3"])
    with pytest.raises(CliError, match=r"model 'phong' has no parameter 'nope' \(parameters: .*kd"):
        split_sets(phong, ["nope=1"])
    with pytest.raises(ParamValueError):
        split_sets(phong, ["kd=red"])


def _parser():
    parser = argparse.ArgumentParser()
    parser.add_argument("--light-dir")
    parser.add_argument("--quiet", action="store_true")
    sub = parser.add_subparsers()
    render = sub.add_parser("render")
    render.add_argument("--offset")
    return parser


def test_a_negative_number_after_an_option_is_joined_to_it():
    parser = _parser()
    argv = ["--quiet", "--light-dir", "-0.6,0.1,0.55", "render", "--offset", "-.5"]
    joined = join_negative_values(argv, parser)
    assert joined == ["--quiet", "--light-dir=-0.6,0.1,0.55", "render", "--offset=-.5"]
    args = parser.parse_args(joined)
    assert args.light_dir == "-0.6,0.1,0.55" and args.offset == "-.5"
    # Not a number, or after a flag that takes no value, or at the end: left as it is.
    assert join_negative_values(["--light-dir", "-x"], parser) == ["--light-dir", "-x"]
    assert join_negative_values(["--quiet", "-1"], parser) == ["--quiet", "-1"]
    assert join_negative_values(["--light-dir"], parser) == ["--light-dir"]
