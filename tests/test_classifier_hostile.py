"""Hostile input to the classifier system: every bad field is one clear error naming it."""

import json

import pytest

from host.classifiers import ga as clf
from host.classifiers.lcs import BucketBrigadeConfig as LCSConfig
from host.classifiers.lcs import BucketBrigadeSystem as ClassifierSystem
from host.cli import main
from host.errors import UserError

SEED = clf.SEED_ORDER1_MESSAGES


@pytest.fixture(scope="module")
def record(tmp_path_factory):
    """A small real run record on the built-in a-or-b images."""
    d = tmp_path_factory.mktemp("rec")
    out = d / "run.json"
    assert main(["classify", "train", "--classes", "a-or-b", "--images", "5", "--order", "1",
                 "--generations", "5", "--population", "40", "--source", "reference",
                 "--out", str(out), "-q"]) == 0
    return json.loads(out.read_text())


def _test_with(tmp_path, capsys, rec):
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(rec))
    code = main(["classify", "test", str(f), "--source", "reference", "-q"])
    err = capsys.readouterr().err
    return code, err, str(f)


def _edit(rec, path, value):
    rec = json.loads(json.dumps(rec))
    d = rec
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value
    return rec


@pytest.mark.parametrize("path, value, text", [
    (("data", "images_per_class"), 1e9, "images_per_class 1000000000.0 is not an integer"),
    (("data", "images_per_class"), 10 ** 9, "images_per_class 1000000000 is outside 1..20000"),
    (("data", "images_per_class"), "50", "images_per_class '50' is not an integer"),
    (("data", "image_seed"), -3, "image_seed -3 must be at least 0"),
    (("model", "orders", 0, "population"), [], "population: empty"),
    (("model", "default_class"), "q", "default_class 'q' is not 0 or 1"),
    (("model", "orders", 0, "default_class"), "q", "default_class 'q' is not 0 or 1"),
    (("orders",), [None], "orders[0] None is not an integer"),
    (("orders",), [0], "orders[0] 0 is outside 1..64"),
    (("orders",), [], "is not a list of 1..64 orders"),
    (("model", "weights"), ["x"], "weights[0] 'x' is not a number"),
])
def test_a_bad_record_field_is_one_line_naming_the_field_and_the_file(
        tmp_path, capsys, record, path, value, text):
    code, err, name = _test_with(tmp_path, capsys, _edit(record, path, value))
    assert code == 2
    assert err.startswith("ais5000: error: ") and err.count("\n") == 1
    assert text in err and name in err


def test_a_binary_record_is_refused(tmp_path, capsys):
    f = tmp_path / "run.json"
    f.write_bytes(b"\x89PNG\r\n\x1a\n\x00\xff\xfe")
    assert main(["classify", "test", str(f)]) == 2
    err = capsys.readouterr().err
    assert "not a text file" in err and str(f) in err


def test_a_good_record_still_tests(tmp_path, capsys, record):
    code, err, _ = _test_with(tmp_path, capsys, record)
    assert code == 0, err


@pytest.mark.parametrize("argv, text", [
    (["--order", "x"], "--order 'x'"),
    (["--order", "0"], "--order 0"),
    (["--seed", "-1"], "--seed -1 must be at least 0"),
    (["--images", "0"], "--images 0 is outside"),
    (["--images", "1000000"], "--images 1000000 is outside"),
    (["--image-seed", "-2"], "--image-seed -2 must be at least 0"),
    (["--mutation-rate", "nan"], "mutation_rate nan is not a finite number"),
    (["--shift", "nan"], "--shift nan is not a finite number"),
    (["--population", "abc"], "invalid int value"),
])
def test_bad_train_options_are_one_line(capsys, argv, text):
    assert main(["classify", "train", "--classes", "a-or-b", "--images", "3",
                 "--source", "reference", "-q", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ais5000: error: ") and err.count("\n") == 1 and text in err


@pytest.mark.parametrize("kwargs, text", [
    (dict(population=2.5), "population 2.5 is not an integer"),
    (dict(generations=1.5), "generations 1.5 is not an integer"),
    (dict(shift=float("nan")), "shift nan is not a finite number"),
    (dict(shift=float("inf")), "shift inf is not a finite number"),
    (dict(population=True), "population True is not an integer"),
    (dict(seed=-1), "seed -1 must be at least 0"),
    (dict(mutation_rate="0.1"), "mutation_rate '0.1' is not a number"),
    (dict(crowding=1), "crowding 1 is not true or false"),
    (dict(target_class=0.5), "target_class 0.5 is not 0 or 1"),
    (dict(crowding=True, crowding_pool="some"), "crowding_pool 'some'"),
])
def test_the_api_refuses_non_integral_counts_and_non_finite_numbers(kwargs, text):
    with pytest.raises(UserError, match=text.replace("(", r"\(")):
        clf.evolve(SEED, generations=kwargs.pop("generations", 2), **kwargs)


@pytest.mark.parametrize("field, value, text", [
    ("population", 2.5, "population 2.5 is not an integer"),
    ("bid", float("nan"), "bid nan"),
    ("episodes", None, None),
])
def test_the_classifier_system_refuses_bad_numbers(field, value, text):
    if field == "episodes":
        cs = ClassifierSystem(LCSConfig(population=20, ga_offspring=2))
        with pytest.raises(UserError, match=r"episodes 1\.5 is not an integer"):
            cs.train([[SEED[0]]], episodes=1.5)
        return
    with pytest.raises(UserError, match=text):
        ClassifierSystem(LCSConfig(**{field: value}))


def _option_help(text):
    """Help text of every option, by its first name."""
    blocks, name = {}, None
    for line in text.splitlines():
        if line.startswith("  -"):
            name = line.split()[0].rstrip(",")
            blocks[name] = line
        elif name and line.startswith("    "):
            blocks[name] += " " + line.strip()
        else:
            name = None
    return blocks


def test_every_option_of_train_and_lcs_says_its_default(capsys):
    flags = {"-h", "--help", "--json", "--quiet", "--out", "--plot", "--messages",
             "--crowding"}
    for sub in ("train", "lcs"):
        with pytest.raises(SystemExit):
            main(["classify", sub, "--help"])
        out = capsys.readouterr().out
        assert "``" not in out
        blocks = _option_help(out)
        assert {"--population", "--seed", "--images"} <= set(blocks)
        for name, text in blocks.items():
            if name not in flags:
                assert "default" in text, (sub, text)
    with pytest.raises(SystemExit):
        main(["classify", "--help"])
    assert "``" not in capsys.readouterr().out
