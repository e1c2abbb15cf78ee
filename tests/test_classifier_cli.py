"""The ``ais5000 classify`` subcommand."""

import json

import pytest

from host.classifiers import ga as clf
from host.cli import main


def test_train_writes_a_json_record_and_a_png_and_test_reads_it_back(tmp_path, capsys):
    out, png = tmp_path / "run.json", tmp_path / "fitness.png"
    code = main(["classify", "train", "--classes", "a-or-b", "--images", "30", "--order", "1",
                 "--generations", "60", "--crowding", "--target-class", "1", "--covering", "2",
                 "--dont-care-rate", "0.85", "--record-every", "10", "--out", str(out),
                 "--source", "reference",
                 "--plot", str(png), "--json", "--quiet"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    record = json.loads(out.read_text())
    assert summary["orders"] == [1] and record["data"]["source"] == "reference"
    best = record["best"][0]
    assert clf.fitness(best["classifier"], _order1_of(record)) == pytest.approx(best["fitness"])
    assert set(record["best"][0]["species_at_end"]) == {"other", "A", "B"}
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # held-out images through Pebble_Pond on the emulated array
    code = main(["classify", "test", str(out), "--images", "20", "--json", "--quiet",
                 "--source", "array"])
    assert code == 0
    tested = json.loads(capsys.readouterr().out)
    assert tested["images"] == 40 and tested["data"]["image_seed"] == 1
    assert tested["data"]["source"] == "array"
    assert 0.0 <= tested["accuracy"] <= 1.0


def _order1_of(record):
    from host.classifiers import point_classes as pc

    data = record["data"]
    images = pc.messages_for_images(pc.a_or_b(data["images_per_class"],
                                              seed=data["image_seed"]), source="reference")
    return [m[0] for m in images]


def test_a_messages_file_trains_one_image_per_line(tmp_path, capsys):
    f = tmp_path / "seed.txt"
    f.write_text("# the seed's six order-1 messages\n" + "\n".join(clf.SEED_ORDER1_MESSAGES) + "\n")
    code = main(["classify", "train", "--messages", str(f), "--generations", "30",
                 "--population", "40", "--json", "--quiet"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["orders"] == [1] and summary["data"] == {"messages_file": str(f)}


def test_the_progress_bar_goes_to_stderr(tmp_path, capsys):
    f = tmp_path / "seed.txt"
    f.write_text("\n".join(clf.SEED_ORDER1_MESSAGES) + "\n")
    assert main(["classify", "train", "--messages", str(f), "--generations", "20",
                 "--population", "20"]) == 0
    captured = capsys.readouterr()
    assert "classify train" in captured.err and "20/20" in captured.err
    assert "classify train" not in captured.out


@pytest.mark.parametrize("content, text", [
    ("0101\n", "seed.txt:1: message 0 has 4 bits"),
    ("# nothing\n", "holds no message"),
])
def test_a_bad_messages_file_is_exit_2_with_one_line(tmp_path, capsys, content, text):
    f = tmp_path / "seed.txt"
    f.write_text(content)
    assert main(["classify", "train", "--messages", str(f), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ais5000: error: ") and text in err


def test_testing_with_a_missing_or_foreign_record_is_exit_2(tmp_path, capsys):
    assert main(["classify", "test", str(tmp_path / "nope.json")]) == 2
    assert "no such file" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"hello": 1}))
    assert main(["classify", "test", str(bad)]) == 2
    assert "not a record" in capsys.readouterr().err


def test_a_too_small_population_is_exit_2(tmp_path, capsys):
    f = tmp_path / "seed.txt"
    f.write_text("\n".join(clf.SEED_ORDER1_MESSAGES) + "\n")
    assert main(["classify", "train", "--messages", str(f), "--population", "1", "-q"]) == 2
    assert "too small" in capsys.readouterr().err


def test_classify_has_help(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["classify", "train", "--help"])
    assert exc.value.code == 0
    assert "--crowding" in capsys.readouterr().out


def test_classify_lcs_trains_the_classifier_system_and_reports_held_out_accuracy(tmp_path,
                                                                                 capsys):
    out = tmp_path / "lcs.json"
    code = main(["classify", "lcs", "--images", "10", "--episodes", "400",
                 "--restart-every", "200", "--population", "60", "--source", "reference",
                 "--out", str(out), "--json", "-q"])
    assert code == 0
    printed = json.loads(capsys.readouterr().out)
    record = json.loads(out.read_text())
    assert printed == record
    assert record["data"]["classes"] == "conjunction" and record["held_out"]["image_seed"] == 1
    assert record["episodes"] == 400 and 0.0 <= record["held_out_accuracy"] <= 1.0
