"""FeatureSet: validation, attribute metadata, JSON load and save."""

import json
import math

import numpy as np
import pytest
from hypothesis import given

from host.errors import UserError
from host.matching.mrm import Attribute, FeatureSet, Transform
from tests.strategies import mrm_instances


def test_a_feature_set_keeps_positions_attributes_and_kinds():
    fs = FeatureSet([[0, 0], [1, 2]], attributes=[[1.0, np.nan], [2.0, 3.0]],
                    kinds=["vertex", "segment"],
                    attribute_info=[Attribute("length", "length", 0.5),
                                    {"name": "slope", "role": "slope"}])
    assert len(fs) == 2
    assert fs.kinds == ("vertex", "segment")
    assert fs.attribute_names == ("length", "slope")
    assert fs.attribute_info[1].role == "slope"
    assert np.isnan(fs.attributes[0, 1])


@pytest.mark.parametrize("xy, text", [
    ([[0, 0], [np.nan, 1]], "not finite"),
    ([[0, 0], [np.inf, 1]], "not finite"),
    ([[0, 0, 0]], r"\(N, 2\)"),
    ("abc", "not numbers"),
])
def test_bad_positions_are_a_user_error(xy, text):
    with pytest.raises(UserError, match=text):
        FeatureSet(xy)


def test_infinite_attributes_are_rejected_but_nan_means_lacks_it():
    FeatureSet([[0, 0], [1, 1]], attributes=[[np.nan], [1.0]])
    with pytest.raises(UserError, match="infinite"):
        FeatureSet([[0, 0], [1, 1]], attributes=[[np.inf], [1.0]])


def test_an_attribute_column_without_any_value_is_rejected():
    with pytest.raises(UserError, match="no values"):
        FeatureSet([[0, 0], [1, 1]], attributes=[[np.nan], [np.nan]])


def test_kinds_and_attribute_descriptions_must_match_the_feature_count():
    with pytest.raises(UserError, match="kinds"):
        FeatureSet([[0, 0], [1, 1]], kinds=["a"])
    with pytest.raises(UserError, match="descriptions"):
        FeatureSet([[0, 0], [1, 1]], attributes=[[1.0], [2.0]],
                   attribute_info=[Attribute("a"), Attribute("b")])


def test_an_unknown_attribute_role_is_rejected():
    with pytest.raises(UserError, match="role"):
        Attribute("x", "colour")
    with pytest.raises(UserError, match="weight"):
        Attribute("x", "plain", -1.0)


def test_transformed_features_scale_lengths_and_turn_angles():
    fs = FeatureSet([[1, 0], [0, 1]], attributes=[[2.0, 0.1, 3.0], [4.0, 3.0, 6.2]],
                    attribute_info=[Attribute("length", "length"), Attribute("slope", "slope"),
                                    Attribute("angle", "angle")])
    T = Transform(5.0, 0.0, math.pi / 2, 3.0)
    out = fs.transformed(T)
    np.testing.assert_allclose(out.xy, [[5, 3], [2, 0]], atol=1e-12)
    np.testing.assert_allclose(out.attributes[:, 0], [6.0, 12.0])
    np.testing.assert_allclose(out.attributes[:, 1], [0.1 + math.pi / 2,
                                                      3.0 + math.pi / 2 - math.pi])
    np.testing.assert_allclose(out.attributes[:, 2], [3.0 + math.pi / 2,
                                                      6.2 + math.pi / 2 - 2 * math.pi])


@given(mrm_instances(attributes=True, kinds=True))
def test_json_round_trip_is_the_identity(instance):
    model, _ = instance
    text = json.dumps(model.to_json())          # NaN must not leak into the JSON
    assert "NaN" not in text
    assert FeatureSet.from_json(json.loads(text)) == model


def test_save_and_load_through_a_file(tmp_path):
    fs = FeatureSet([[0, 0], [3, 4]], attributes=[[1.0], [np.nan]], kinds=["v", "s"])
    path = tmp_path / "f.json"
    fs.save(path)
    assert FeatureSet.load(path) == fs
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("content, text", [
    ("{", "JSON"),
    ('{"format": "other"}', "not an ais5000-features"),
    ('{"format": "ais5000-features", "version": 9}', "version"),
    ('{"format": "ais5000-features", "version": 1, "xy": [[0, "x"]]}', "not numbers"),
])
def test_malformed_feature_files_are_user_errors(tmp_path, content, text):
    path = tmp_path / "bad.json"
    path.write_text(content)
    with pytest.raises(UserError, match=text):
        FeatureSet.load(path)


def test_a_missing_feature_file_is_a_user_error(tmp_path):
    with pytest.raises(UserError, match="no such file"):
        FeatureSet.load(tmp_path / "nope.json")
