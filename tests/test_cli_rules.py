"""The command-line rules of docs/cli.md, checked on every subparser of ``build_parser``."""

import argparse
import re

import pytest

from bendmap.cli import build_parser, main

#: Commands that write files: each has -o/--out.
WRITERS = {"fit", "inverse", "forward", "simulate", "acquire", "calibrate-tracker", "plan",
           "plan evaluate", "plot", "report", "export", "demo", "validate", "study montecarlo",
           "study design"}
#: Metavars that carry a unit, and how the help writes it.
UNIT_OF_METAVAR = {"G": "[g]", "DEG": "[deg]", "MM": "[mm]", "SEC": "[s]"}
UNIT_OF_SUFFIX = {"-g": "[g]", "-deg": "[deg]", "-mm": "[mm]", "-s": "[s]"}


def _parsers():
    """(name, parser) of every subcommand, nested ones and ``plan evaluate`` included."""
    out = []

    def walk(name, parser):
        out.append((name, parser))
        if getattr(parser, "evaluate", None) is not None:
            walk(f"{name} evaluate", parser.evaluate)
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub, p in action.choices.items():
                    walk(f"{name} {sub}".strip(), p)

    walk("", build_parser())
    return [(n, p) for n, p in out if n]


PARSERS = _parsers()
IDS = [n for n, _ in PARSERS]


def _visible(parser):
    return [a for a in parser._actions if a.help is not argparse.SUPPRESS
            and not isinstance(a, (argparse._HelpAction, argparse._SubParsersAction))]


def test_every_subcommand_is_walked():
    names = set(IDS)
    assert WRITERS <= names
    assert {"inverse", "forward", "solve", "twin", "devices", "study"} <= names


@pytest.mark.parametrize("name, parser", PARSERS, ids=IDS)
def test_every_option_has_help_with_its_unit(name, parser):
    for action in _visible(parser):
        label = "/".join(action.option_strings) or action.dest
        assert action.help and action.help.strip(), f"{name} {label}: no help text"
        metavar = str(action.metavar or "").split(",")[0]
        if metavar in UNIT_OF_METAVAR:
            assert UNIT_OF_METAVAR[metavar] in action.help, f"{name} {label}: {action.help!r}"
        for opt in action.option_strings:
            for suffix, unit in UNIT_OF_SUFFIX.items():
                if opt.endswith(suffix):
                    assert unit in action.help, f"{name} {opt}: no {unit} in {action.help!r}"


@pytest.mark.parametrize("name, parser", PARSERS, ids=IDS)
def test_gram_force_is_written_one_way(name, parser):
    texts = [parser.description or ""] + [a.help or "" for a in _visible(parser)]
    for text in texts:
        assert not re.search(r"\bgf\b|\bgrams?\b|\[gf\]", text), f"{name}: {text!r}"


@pytest.mark.parametrize("name, parser", PARSERS, ids=IDS)
def test_one_spelling_per_concept(name, parser):
    visible = {o for a in _visible(parser) for o in a.option_strings}
    for old in ("--output", "--levels", "--c", "--map"):
        assert old not in visible, f"{name}: {old} is an old spelling"
    if name in WRITERS:
        assert {"-o", "--out"} <= visible, f"{name} writes but has no -o/--out"
    for action in _visible(parser):
        if "--units" in action.option_strings:
            assert action.metavar in ("N", "N,N,.."), f"{name} --units: {action.metavar}"
        if "--tl" in action.option_strings:
            assert str(action.metavar).startswith("G"), f"{name} --tl: {action.metavar}"
    maps = [a for a in parser._actions if a.dest == "map"]
    for action in maps:
        assert not action.option_strings and action.metavar == "MAP.json", name


def test_choices_are_listed():
    parsers = dict(PARSERS)
    for name, opt in (("validate", "--method"), ("validate", "--approach"),
                      ("validate", "--robot"), ("plan", "--approach"), ("plan", "--planner"),
                      ("plot", "--planner")):
        action = parsers[name]._option_string_actions[opt]
        assert action.choices, f"{name} {opt}"


def test_plan_approaches_are_the_verifiers():
    from bendmap._cli.plan import APPROACHES
    from bendmap._cli.validate import ROBOTS, SECTION_METHODS
    from bendmap.planning.sections_verify import APPROACHES as SECTIONS_VERIFY
    from bendmap.planning.verify import APPROACHES as VERIFY
    from bendmap.validation.sections import SECTION_METHODS as SECTIONS

    assert APPROACHES == tuple(dict.fromkeys(VERIFY + SECTIONS_VERIFY))  # both, in order
    assert SECTION_METHODS == SECTIONS and ROBOTS == ("twin", "bench")


def test_planner_choices_are_the_registries():
    from bendmap._cli.plan import PLANNER_NAMES, SECTIONS_PLANNER_NAMES
    from bendmap.planning.registry import planner_names
    from bendmap.planning.sections_registry import SECTIONS_PLANNERS

    assert PLANNER_NAMES == planner_names()
    assert SECTIONS_PLANNER_NAMES == tuple(SECTIONS_PLANNERS)
    parsers = dict(PARSERS)
    assert tuple(parsers["plan"]._option_string_actions["--planner"].choices) == (
        PLANNER_NAMES + SECTIONS_PLANNER_NAMES)
    assert tuple(parsers["plot"]._option_string_actions["--planner"].choices) == PLANNER_NAMES


def test_building_the_parser_imports_no_planning():
    import os
    import subprocess
    import sys

    import bendmap

    code = ("import sys; from bendmap.cli import build_parser; build_parser(); "
            "print(sorted(m for m in sys.modules if m.startswith('bendmap.planning')))")
    env = {**os.environ, "PYTHONPATH": os.path.dirname(bendmap.__path__[0])}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env=env).stdout
    assert out.strip() == "[]"


@pytest.mark.parametrize("argv, option", [
    (["plan", "--arc-radius", "40", "--planner", "magic"], "--planner"),
    (["plot", "plan", "-o", "x.png", "--planner", "magic"], "--planner"),
    (["validate", "--units", "1", "--approach", "sideways"], "--approach"),
    (["validate", "--units", "1", "--method", "magic"], "--method"),
    (["validate", "--units", "1", "--robot", "lab"], "--robot"),
])
def test_bad_choice_is_refused_by_argparse(capsys, argv, option):
    with pytest.raises(SystemExit) as info:
        main(argv)
    err = capsys.readouterr().err
    assert info.value.code == 2 and f"argument {option}: invalid choice" in err
    assert err.count("\n") == 1


@pytest.mark.parametrize("text, match", [
    ("two", r"expected one robot size, an integer in 1\.\.12, got 'two'"),
    ("2,3", r"got '2,3' \(this command takes one robot size\)"),
    ("1.5", r"got '1\.5'"),
])
def test_units_type_is_the_same_everywhere(capsys, text, match):
    for cmd in (["twin"], ["validate"], ["inverse"], ["plan", "--arc-radius", "40"]):
        with pytest.raises(SystemExit):
            main([*cmd, "--units", text])
        err = capsys.readouterr().err
        assert re.search(r"argument --units: .*" + match, err), err


def test_old_spellings_still_work(tmp_path, capsys):
    from importlib import resources

    table7 = str(resources.files("bendmap").joinpath("data", "paper",
                                                     "table7_path_plan_arc.csv"))
    assert main(["plan", "evaluate", table7, "--arc-radius", "40",
                 "--output", str(tmp_path / "a.csv")]) == 0
    assert main(["plan", "evaluate", table7, "--arc-radius", "40",
                 "-o", str(tmp_path / "b.csv")]) == 0
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()
    assert main(["export", "--c", str(tmp_path / "c")]) == 0
    assert (tmp_path / "c" / "bendmap_map.c").is_file()
    with pytest.raises(SystemExit):
        main(["export", "--c", str(tmp_path / "c"), "-o", str(tmp_path / "d")])
    assert "-o/--out: not allowed with argument --c" in capsys.readouterr().err


def test_plan_evaluate_has_its_own_help(capsys):
    with pytest.raises(SystemExit) as info:
        main(["plan", "evaluate", "--help"])
    out = capsys.readouterr().out
    assert info.value.code == 0 and out.startswith("usage: bendmap plan evaluate CONFIG.csv")
    assert "--planner" not in out and "--list-planners" not in out
    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    assert "--list-planners" in capsys.readouterr().out


@pytest.mark.parametrize("name, parser", PARSERS, ids=IDS)
def test_every_value_says_its_kind_and_every_command_what_it_does(name, parser):
    assert parser.description, f"{name}: no description in its --help"
    for action in _visible(parser):
        if action.option_strings and action.nargs != 0 and not action.choices:
            # argparse would show the option's name in capitals (SEED, NOISE_SCALE)
            assert action.metavar, f"{name} {'/'.join(action.option_strings)}: no metavar"
    seeds = [a for a in parser._actions if "--seed" in a.option_strings]
    assert all(a.metavar == "N" for a in seeds), name
