"""The argparse types every command shares: NaN, infinity and words are refused by name."""

import argparse

import pytest

from shipsim_common.argument_types import finite_number, positive_count, positive_number


@pytest.mark.parametrize("text", ["nan", "inf", "-inf", "abc", ""])
def test_a_finite_number_refuses_non_finite_and_words(text):
    with pytest.raises(argparse.ArgumentTypeError, match=f"must be a finite number, got {text!r}"):
        finite_number(text)


def test_a_finite_number_keeps_negative_and_zero():
    assert finite_number("-2.5") == -2.5 and finite_number("0") == 0.0


@pytest.mark.parametrize("text", ["0", "-1", "nan", "inf", "abc"])
def test_a_positive_number_names_its_unit(text):
    with pytest.raises(
        argparse.ArgumentTypeError, match=f"must be a finite number of seconds > 0, got {text!r}"
    ):
        positive_number("seconds")(text)
    with pytest.raises(argparse.ArgumentTypeError, match=f"must be a finite number > 0, got {text!r}"):
        positive_number()(text)


def test_a_positive_number_keeps_small_values():
    assert positive_number("seconds")("1e-3") == 1e-3


@pytest.mark.parametrize("text", ["0", "-3", "1.5", "two", "nan"])
def test_a_count_is_a_whole_number_from_one(text):
    with pytest.raises(argparse.ArgumentTypeError, match=f"must be a whole number >= 1, got {text!r}"):
        positive_count(text)
    assert positive_count("7") == 7


def test_argparse_says_which_option_was_refused(capsys):
    parser = argparse.ArgumentParser(prog="x")
    parser.add_argument("--duration", type=positive_number("seconds"))
    with pytest.raises(SystemExit):
        parser.parse_args(["--duration", "nan"])
    assert "argument --duration: must be a finite number of seconds > 0, got 'nan'" in capsys.readouterr().err
