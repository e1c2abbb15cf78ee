"""The match picture: the model drawn along its graph links (else its convex hull), the
matched pairs as lines with a legend entry, and the sizes and transform in the title."""

import numpy as np

from host.matching.features import skeleton_features
from host.matching.mrm import FeatureSet, match
from host.plots import _model_outline, match_picture


def test_without_links_the_outline_is_the_convex_hull():
    fs = FeatureSet([[0, 0], [10, 0], [10, 10], [0, 10], [5, 5]])
    edges = _model_outline(fs)
    assert len(edges) == 4
    assert {v for e in edges for v in e} == {0, 1, 2, 3}           # the centre is inside


def test_skeleton_features_carry_their_graph_links_and_the_outline_uses_them():
    img = np.full((40, 40), 255, np.uint8)
    img[5:35, 18:22] = 0
    img[18:22, 5:35] = 0
    fs = skeleton_features(img)
    assert fs.links is not None and len(fs.links) >= 4
    kinds = np.array(fs.kinds)
    for a, b in fs.links:                       # every link joins a node and a branch
        assert {kinds[a], kinds[b]} == {"node", "branch"}
    assert sorted(_model_outline(fs)) == sorted(map(tuple, fs.links.tolist()))
    # links survive the attribute selection and a subset, renumbered
    assert np.array_equal(fs.without_attributes().links, fs.links)
    keep = np.flatnonzero(kinds == "branch")
    sub = fs.subset(np.concatenate([[fs.links[0, 0]], keep]))
    assert sub.links.max() < len(sub)


def test_links_round_trip_through_json():
    fs = FeatureSet([[0, 0], [1, 0], [2, 0]]).with_links([[0, 1], [1, 2]])
    assert FeatureSet.from_json(fs.to_json()).links.tolist() == [[0, 1], [1, 2]]


def test_the_picture_has_a_matched_pair_legend_and_the_bits_in_the_title(tmp_path,
                                                                       monkeypatch):
    import host.plots as plots

    captured = {}
    real_save = plots.save_figure

    def spy(fig, path, **kw):
        ax = fig.axes[0]
        captured["title"] = ax.get_title()
        captured["labels"] = [t.get_text() for t in ax.get_legend().get_texts()]
        captured["widths"] = [ln.get_linewidth() for ln in ax.get_lines()]
        captured["xlabel"], captured["ylabel"] = ax.get_xlabel(), ax.get_ylabel()
        real_save(fig, path, **kw)

    monkeypatch.setattr(plots, "save_figure", spy)
    model = FeatureSet([[0, 0], [10, 0], [10, 5], [0, 5]])
    m = match(model, FeatureSet(model.xy * 2 + 3))
    out = tmp_path / "m.png"
    match_picture(out, model, FeatureSet(model.xy * 2 + 3), [m])
    assert out.read_bytes()[:4] == b"\x89PNG"
    assert "matched pair" in captured["labels"]
    assert f"{m.bits:.1f} bits" in captured["title"] and "s=0.500" in captured["title"]
    assert max(captured["widths"]) >= 3                         # pair links are thick
    assert captured["xlabel"] and captured["ylabel"]
