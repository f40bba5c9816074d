"""The CRF from Python: a model trained by explica.Trainer is the same file as `explica train`'s on
the same data; the Tagger agrees with `explica tag`; bad options raise as the CLI refuses them."""
import math

import pytest

import explica
from conftest import cli, records_cat


def sequences(path, limit=None):
    for r in records_cat(path)[:limit]:
        yield [[(a["name"], a["value"]) for a in item["attributes"]] for item in r["items"]], \
              [item["label"] for item in r["items"]]


def test_trained_model_is_explica_trains_bytes(runs, tmp_path):
    features = runs["quickstart"] / "train_features.rec"
    cli("train", "--format", "records", features, "-o", tmp_path / "cli.rec", "-p", "max_iterations=25", "-p", "c2=0.5")
    trainer = explica.Trainer()
    for xseq, yseq in sequences(features):
        trainer.append(xseq, yseq)
    trainer.set_params({"max_iterations": 25, "c2": 0.5})
    report = trainer.train(str(tmp_path / "py.rec"))
    assert report["iterations"] == 25
    assert (tmp_path / "py.rec").read_bytes() == (tmp_path / "cli.rec").read_bytes()


def test_crfsuite_text_and_attribute_dicts_give_explica_trains_bytes(tmp_path):
    data = [([{"w": "the", "pos": {"DT": 1.0}}, {"w": "cat", "len": 3.0}, ["upper", "end"]], ["B", "I", "O"]),
            ([{"w": "a"}, {"w": "dog", "len": 3.0}], ["B", "I"])]
    lines = []
    for xseq, yseq in data:
        for item, label in zip(xseq, yseq):
            attrs = []
            if isinstance(item, dict):
                for k, v in item.items():
                    if isinstance(v, str):  # python-crfsuite's spelling name:value (':' escaped in CRFsuite text)
                        attrs.append(f"{k}\\:{v}")
                    elif isinstance(v, dict):
                        attrs += [f"{k}\\:{kk}:{vv}" if vv != 1.0 else f"{k}\\:{kk}" for kk, vv in v.items()]
                    else:
                        attrs.append(f"{k}:{v}")
            else:
                attrs = list(item)
            lines.append("\t".join([label] + attrs))
        lines.append("")
    text = tmp_path / "train.txt"
    text.write_text("\n".join(lines) + "\n")
    cli("train", "--format", "crfsuite", text, "-o", tmp_path / "cli.rec")
    trainer = explica.Trainer()
    for xseq, yseq in data:
        trainer.append(xseq, yseq)
    trainer.train(str(tmp_path / "py.rec"))
    assert (tmp_path / "py.rec").read_bytes() == (tmp_path / "cli.rec").read_bytes()


def test_tagger_agrees_with_explica_tag(runs):
    q = runs["quickstart"]
    tagged = cli("tag", "--format", "records", q / "train_features.rec", "--model", q / "model.rec").stdout
    expected = [block.split("\n") for block in tagged.strip("\n").split("\n\n")]
    tagger = explica.Tagger()
    tagger.open(str(q / "model.rec"))
    assert set(tagger.info()["labels"]) == set(tagger.labels())
    for (xseq, _), labels in zip(sequences(q / "train_features.rec", 30), expected):
        got = tagger.tag(xseq)
        assert got == labels
        for t in range(len(got)):
            assert sum(tagger.marginal(y, t) for y in tagger.labels()) == pytest.approx(1.0)
        best = tagger.probability(got)
        assert 0 < best <= 1
        other = list(got)
        other[-1] = next(y for y in tagger.labels() if y != got[-1])
        assert tagger.probability(other) <= best
    with pytest.raises(ValueError, match="unknown label"):
        tagger.marginal("NOPE", 0)


def test_bad_options_and_data_raise_as_the_cli_does(tmp_path):
    r = cli("train", "--format", "crfsuite", "x.txt", "-o", tmp_path / "m.rec", "-p", "c2=-1", check=False)
    assert r.returncode == 2
    with pytest.raises(explica.InputError) as e:
        explica.Trainer().set("c2", -1)
    assert str(e.value).split("parameter", 1)[1] == r.stderr.strip().split("parameter", 1)[1]
    with pytest.raises(explica.InputError, match="unknown"):
        explica.Trainer().set("c3", 1)
    with pytest.raises(explica.InputError, match="no items"):
        explica.Trainer().train(str(tmp_path / "m.rec"))
    with pytest.raises(ValueError, match="2 items, yseq 1"):
        explica.Trainer().append([["a"], ["b"]], ["X"])
    with pytest.raises(explica.InputError):
        explica.Tagger().open(str(tmp_path / "missing.rec"))
