"""explica.pycrfsuite as python-crfsuite: its documented example (the CoNLL 2002 notebook,
rewritten for the committed CoNLL-2000 sample), every algorithm, and the behaviours its API
documents (parameters and their types, the training log, callbacks, holdout, the Tagger)."""
import os
from collections import Counter

import pytest

import explica
import explica.pycrfsuite as pycrfsuite
from crf_data import X_TEST, X_TRAIN, Y_TEST, Y_TRAIN, chunk_f1


def trained(tmp_path, algorithm="lbfgs", params=None, name="model.crfsuite", **kwargs):
    trainer = pycrfsuite.Trainer(algorithm, verbose=False, **kwargs)
    for xseq, yseq in zip(X_TRAIN, Y_TRAIN):
        trainer.append(xseq, yseq)
    if params:
        trainer.set_params(params)
    path = str(tmp_path / name)
    trainer.train(path)
    return trainer, path


def test_the_documented_example_runs_and_chunks(tmp_path):
    trainer = pycrfsuite.Trainer(verbose=False)
    for xseq, yseq in zip(X_TRAIN, Y_TRAIN):
        trainer.append(xseq, yseq)
    trainer.set_params({"c1": 1.0, "c2": 1e-3, "max_iterations": 50, "feature.possible_transitions": True})
    assert trainer.params() == ["feature.minfreq", "feature.possible_states", "feature.possible_transitions", "c1",
                                "c2", "max_iterations", "num_memories", "epsilon", "period", "delta", "linesearch",
                                "max_linesearch"]
    assert trainer.train(str(tmp_path / "conll.crfsuite")) is None
    last = trainer.logparser.last_iteration
    assert last["num"] == len(trainer.logparser.iterations) <= 50
    assert {"loss", "feature_norm", "error_norm", "active_features", "linesearch_trials", "time"} <= set(last)
    tagger = pycrfsuite.Tagger()
    tagger.open(str(tmp_path / "conll.crfsuite"))
    predicted = [tagger.tag(xseq) for xseq in X_TEST]
    assert chunk_f1(Y_TEST, predicted) > 0.75
    info = tagger.info()
    (top_from, top_to), _ = Counter(info.transitions).most_common(1)[0]
    assert top_from in info.labels and top_to in info.labels
    (attribute, label), _ = Counter(info.state_features).most_common(1)[0]
    assert attribute in info.attributes and label in info.labels
    assert all(isinstance(v, str) for v in info.labels.values())  # python-crfsuite's ids are strings


@pytest.mark.parametrize("algorithm,floor", [("lbfgs", 0.8), ("l2sgd", 0.8), ("ap", 0.8), ("pa", 0.8), ("arow", 0.75)])
def test_every_algorithm_learns_and_is_deterministic(tmp_path, algorithm, floor):
    params = {"max_iterations": 30} if algorithm != "lbfgs" else {"c1": 0.1, "c2": 0.1, "max_iterations": 60}
    _, first = trained(tmp_path, algorithm, params, "a.model")
    _, second = trained(tmp_path, algorithm, params, "b.model")
    assert open(first, "rb").read() == open(second, "rb").read()
    tagger = pycrfsuite.Tagger()
    with tagger.open(first):
        f1 = chunk_f1(Y_TEST, [tagger.tag(x) for x in X_TEST])
    assert f1 > floor, (algorithm, f1)


@pytest.mark.parametrize("algorithm", ["lbfgs", "l2sgd", "ap", "averaged-perceptron", "pa", "passive-aggressive",
                                       "arow"])
def test_parameters_round_trip_with_python_crfsuites_types(algorithm):
    trainer = pycrfsuite.Trainer(algorithm)
    params = trainer.get_params()
    assert params and all(v is not None for v in params.values())
    trainer.set_params(params)
    assert trainer.get_params() == params
    trainer.set("feature.possible_states", True)
    assert trainer.get_params()["feature.possible_states"] is True
    trainer.set("feature.possible_states", False)
    assert trainer.get_params()["feature.possible_states"] is False
    with pytest.raises(ValueError):
        trainer.set_params({**params, "foo": 5})


def test_values_names_and_help_per_algorithm():
    trainer = pycrfsuite.Trainer()
    assert isinstance(trainer.get("c2"), float) and trainer.get("c2") == 1.0
    assert trainer.get("epsilon") == 1e-5  # an unset option has its default
    assert trainer.get("linesearch") == "MoreThuente" and isinstance(trainer.get("max_linesearch"), int)
    assert "L1" in trainer.help("c1")
    trainer.select("l2sgd")
    assert "c2" in trainer.params() and "c1" not in trainer.params()
    assert "L2" in trainer.help("c2")
    assert trainer.get("max_iterations") == 1000 and trainer.get("delta") == 1e-6
    assert isinstance(trainer.get("calibration.samples"), float)  # python-crfsuite casts it to float
    with pytest.raises(ValueError):
        trainer.help("c1")
    trainer.select("pa")
    assert trainer.get("type") == 1 and trainer.get("error_sensitive") is True and trainer.get("averaging") is True
    trainer.select("arow")
    assert (trainer.get("variance"), trainer.get("gamma"), trainer.get("max_iterations")) == (1.0, 1.0, 100)
    with pytest.raises(ValueError):
        trainer.select("foo")
    assert abs(pycrfsuite.Trainer(params={"c2": 100}).get("c2") - 100) < 1e-6


def test_training_messages_reach_a_subclass_that_skips_init(tmp_path):
    class CapturingTrainer(pycrfsuite.Trainer):
        def __init__(self):
            self.messages = []

        def message(self, message):
            self.messages.append(message)

    trainer = CapturingTrainer()
    trainer.append(X_TRAIN[0], Y_TRAIN[0])
    assert not trainer.messages
    trainer.train(str(tmp_path / "m"))
    assert "type: CRF1d\n" in trainer.messages and "Storing the model\n" in trainer.messages

    class Failing(Exception):
        pass

    class BadTrainer(pycrfsuite.Trainer):
        def message(self, message):
            raise Failing("from message()")

    bad = BadTrainer()
    bad.append(X_TRAIN[0], Y_TRAIN[0])
    with pytest.raises(Failing):
        bad.train(str(tmp_path / "n"))


def test_on_iteration_of_a_subclass_and_the_holdout_scores(tmp_path, capsys):
    seen = []

    class Recording(pycrfsuite.Trainer):
        def on_iteration(self, log, info):
            seen.append(info)

        def on_optimization_end(self, log):
            seen.append("end")

    trainer = Recording("ap", params={"max_iterations": 3}, verbose=True)
    for xseq, yseq in zip(X_TRAIN, Y_TRAIN):
        trainer.append(xseq, yseq)
    for xseq, yseq in zip(X_TEST, Y_TEST):
        trainer.append(xseq, yseq, 1)
    trainer.train(str(tmp_path / "m"), holdout=1)
    assert [i["num"] for i in seen[:-1]] == [1, 2, 3] and seen[-1] == "end"
    assert 0.5 < seen[-2]["item_accuracy_float"] <= 1 and 0 < seen[-2]["avg_f1"] <= 1
    assert seen[-2]["scores"]["B-NP"].ref > 0
    assert trainer.logparser.last_iteration is seen[-2]


def test_train_with_an_empty_name_writes_no_file(tmp_path):
    trainer = pycrfsuite.Trainer(verbose=False)
    trainer.append(X_TRAIN[0], Y_TRAIN[0])
    os.chdir(tmp_path)
    trainer.train("")
    assert list(tmp_path.iterdir()) == []
    assert trainer.logparser.last_iteration["num"] >= 1


def test_feature_spelling_item_sequences_and_the_tagger(tmp_path):
    assert pycrfsuite.ItemSequence([{"postag": "DT", "w": 2.0, "up": True}, ["a", "b"], {"p": {"x": 0.5}}]).items() == [
        {"postag:DT": 1.0, "w": 2.0, "up": 1.0}, {"a": 1.0, "b": 1.0}, {"p:x": 0.5}]
    assert repr(pycrfsuite.ItemSequence([{}, {}])) == "<ItemSequence of size 2>"
    _, path = trained(tmp_path, "lbfgs", {"max_iterations": 20})
    tagger = pycrfsuite.Tagger()
    with tagger.open(path) as opened:
        assert opened is not None
        assert "postag:DT" in tagger.info().attributes
        xseq = X_TEST[0]
        assert tagger.tag(pycrfsuite.ItemSequence(xseq)) == tagger.tag(xseq)
        labels = tagger.tag()
        for t in range(len(xseq)):
            assert sum(tagger.marginal(y, t) for y in tagger.labels()) == pytest.approx(1.0)
        assert 0 < tagger.probability(labels) <= 1
        with pytest.raises(ValueError):
            tagger.marginal("NOPE", 0)
        with pytest.raises(ValueError):
            tagger.marginal(labels[0], len(xseq))
        tagger.dump(str(tmp_path / "dump.txt"))
    text = (tmp_path / "dump.txt").read_text()
    for section in ("FILEHEADER", "LABELS", "ATTRIBUTES", "TRANSITIONS", "STATE_FEATURES"):
        assert section + " = {" in text
    with pytest.raises(ValueError, match="not opened"):
        tagger.tag(xseq)
    memory = pycrfsuite.Tagger()
    memory.open_inmemory(open(path, "rb").read())
    assert memory.tag(X_TEST[1]) == pycrfsuite.Tagger().open(path).thing.tag(X_TEST[1])


def test_explica_trainer_and_pycrfsuite_read_each_others_models(tmp_path):
    trainer = explica.Trainer()
    for xseq, yseq in zip(X_TRAIN[:50], Y_TRAIN[:50]):
        trainer.append(xseq, yseq)
    trainer.set("max_iterations", 10)
    report = trainer.train(str(tmp_path / "m.rec"))
    assert report["iterations"] == 10
    tagger = pycrfsuite.Tagger()
    tagger.open(str(tmp_path / "m.rec"))
    assert "postag:DT" in tagger.info().attributes
