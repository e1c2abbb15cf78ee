"""Bad input to the morphology wrappers and to ``ais5000 morph``: one-line UserErrors, exit
status 2, no traceback and no output file."""

from __future__ import annotations

import numpy as np
import pytest

from host import morphology
from host.cli import main
from host.errors import UserError
from host.morphology.footprints import as_footprint


@pytest.mark.parametrize("image, message", [
    (np.array([[0, 2], [1, 0]]), "threshold it first, e.g. image > 127"),
    (np.zeros((0, 5), bool), "empty"),
    (np.zeros((3, 0), bool), "empty"),
    (np.zeros((2, 2, 3, 3), bool), "2-D"),   # 3-D is a stack (host.morphology.stacks)
    (np.array([["a", "b"]]), "dtype"),
])
def test_bad_binary_images_are_user_errors(image, message):
    with pytest.raises(UserError, match=message):
        morphology.erode(image, "square:3", pes=8)


@pytest.mark.parametrize("footprint, message", [
    ("square:4", "even size has no centre"), (np.ones((2, 3)), "even size"),
    (np.zeros((3, 3)), "empty"), ("disk:50", "larger than the supported 99x99"),
    (np.ones((101, 1)), "larger than"), ("blob:3", "unknown shape"), ("square:", "integers"),
    ([[0, 2, 0]], "only 0 and 1"), ("/no/such/file.npy", "no such file"),
])
def test_bad_footprints_are_user_errors(footprint, message):
    with pytest.raises(UserError, match=message):
        morphology.dilate(np.ones((4, 4), bool), footprint, pes=8)


def test_grey_operations_refuse_images_that_are_not_uint8():
    with pytest.raises(UserError, match="uint8"):
        morphology.grey_erode(np.zeros((4, 4), np.int32), pes=8)


def test_the_marker_must_lie_under_the_mask():
    with pytest.raises(UserError, match="marker <= mask"):
        morphology.reconstruct(np.ones((3, 3), bool), np.zeros((3, 3), bool), pes=8)


def test_a_bad_machine_size_is_a_user_error():
    with pytest.raises(UserError, match="multiple of 8"):
        morphology.erode(np.ones((3, 3), bool), pes=12)


def test_a_footprint_file_of_rows_is_read(tmp_path):
    f = tmp_path / "fp.txt"
    f.write_text(".#.\n###\n.#.\n")
    assert (as_footprint(str(f)).array == as_footprint("cross:3").array).all()


@pytest.mark.parametrize("argv, message", [
    (["erode", "{png}", "{out}", "--footprint", "square:4"], "even size"),
    (["erode", "{grey}", "{out}"], "threshold it first"),
    (["frobnicate", "{png}", "{out}"], "unknown operation"),
    (["erode", "{missing}", "{out}"], "no such file"),
    (["reconstruct", "{png}", "{out}"], "--mask"),
    (["grey_erode", "{png_bool}", "{out}"], "8-bit"),
    (["thin", "{png}", "{out}", "--footprint", "disk:2"], "takes no --footprint"),
    (["erode", "{png}", "{out}", "--pes", "12"], "multiple of 8"),
])
def test_bad_command_lines_exit_2_with_one_line_and_no_output(tmp_path, capsys, argv, message):
    import cv2

    png = tmp_path / "in.png"
    cv2.imwrite(str(png), (np.eye(8, dtype=np.uint8) * 255))
    grey = tmp_path / "grey.png"
    cv2.imwrite(str(grey), np.arange(64, dtype=np.uint8).reshape(8, 8))
    np.save(tmp_path / "bool.npy", np.eye(8, dtype=bool))
    out = tmp_path / "out.png"
    subs = {"{png}": str(png), "{grey}": str(grey), "{out}": str(out),
            "{missing}": str(tmp_path / "missing.png"), "{png_bool}": str(tmp_path / "bool.npy")}
    code = main(["morph"] + [subs.get(a, a) for a in argv])
    err = capsys.readouterr().err
    assert code == 2
    assert message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_the_command_line_writes_the_result_and_prints_json(tmp_path, capsys):
    import json

    import cv2

    image = np.zeros((12, 20), np.uint8)
    image[2:10, 3:17] = 255
    src = tmp_path / "in.png"
    cv2.imwrite(str(src), image)
    out = tmp_path / "out.png"
    assert main(["morph", "erode", str(src), str(out), "--footprint", "square:3",
                 "--pes", "32", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    got = cv2.imread(str(out), cv2.IMREAD_UNCHANGED) == 255
    expected = np.zeros((12, 20), bool)
    expected[3:9, 4:16] = True
    np.testing.assert_array_equal(got, expected)
    assert record["cycles"] == 5 * 12 + 7 and record["shape"] == [12, 20]
