"""Type errors are Python's (issue 35, item 4): a wrong argument raises TypeError or ValueError
naming the function, the argument and what it expected -- the issue's six cases and one per
public function -- and pybind11's generic messages never reach a user."""
import pytest

import explica
import explica.pycrfsuite as pycrfsuite
from explica import sklearn_crfsuite
from conftest import REPO

GENERIC = ("Unable to cast", "incompatible function arguments", "PYBIND11", "pybind11")
GRIPPER = REPO / "datasets" / "ipc" / "gripper"


def raises(call, kinds=(TypeError, ValueError), names=()):
    with pytest.raises(kinds) as e:
        call()
    text = str(e.value)
    assert not any(g in text for g in GENERIC), text
    for name in names:
        assert name in text, (name, text)
    return text


@pytest.fixture(scope="module")
def task():
    return explica.load_task(GRIPPER / "domain.pddl", GRIPPER / "prob01.pddl")


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    path = tmp_path_factory.mktemp("types") / "m.rec"
    trainer = explica.Trainer()
    trainer.append([{"w": "a"}, {"w": "b"}], ["A", "B"])
    trainer.train(str(path))
    return str(path)


def test_the_issues_cases(task, tmp_path, model):
    raises(lambda: explica.validate(task, 42), TypeError, ["validate()", "'plan'", "int"])
    raises(lambda: explica.validate(task, [1, 2]), TypeError, ["'plan'", "step 0"])
    tagger = explica.Tagger()
    tagger.open(model)
    raises(lambda: tagger.tag([{"w": None}]), TypeError, ["tag()", "'xseq', item 0", "'w'", "NoneType"])
    raises(lambda: explica.Trainer().append([{"w": None}], ["A"]), TypeError, ["append()", "'w'"])
    raises(lambda: explica.Trainer().set_params({"threads": -1}), ValueError, ["threads", "-1"])
    trainer = explica.Trainer()
    trainer.append([{"w": "a"}], ["A"])
    trainer.train("")  # python-crfsuite: train without writing a file
    assert not any(tmp_path.iterdir())


def test_one_wrong_call_per_public_function(task, model, tmp_path):
    plan = explica.plan(task)["actions"]
    cases = [
        (lambda: list(explica.read(42)), ["read()", "'path'"]),
        (lambda: explica.header(None), ["header()", "'path'"]),
        (lambda: explica.to_dataframe(3.5), ["'path'"]),
        (lambda: explica.write(tmp_path / "x.rec", 7, []), ["'record_type'"]),
        (lambda: explica.RecordWriter(tmp_path / "y.rec", "Problem", parameters=[1]), ["'parameters'"]),
        (lambda: explica.load_task(1, "p.pddl"), ["load_task()", "'domain'"]),
        (lambda: explica.parse_task(b"\xff", "x"), ["parse_task()", "'domain_text'"]),
        (lambda: explica.plan("task"), ["plan()", "'task'"]),
        (lambda: explica.plan(task, search=3), ["plan()", "'search'"]),
        (lambda: explica.plan(task, alpha="x"), ["plan()", "'alpha'"]),
        (lambda: explica.validate(None, plan), ["validate()", "'task'"]),
        (lambda: explica.score(task, plan, 5), ["score()", "'model'"]),
        (lambda: explica.score(task, plan, model, public_goal=3), ["'public_goal'"]),
        (lambda: explica.theta(5), ["theta()", "'labels'"]),
        (lambda: explica.theta([(1, 2)]), ["theta()", "'labels'"]),
        (lambda: explica.beta([], measure=7), ["beta()", "'measure'"]),
        (lambda: explica.run_stage(3, {}, "out.rec"), ["run_stage()", "'kind'"]),
        (lambda: explica.run_stage("score", [], "out.rec"), ["run_stage()", "'inputs'"]),
        (lambda: explica.Trainer(threads="2"), ["'threads'"]),
        (lambda: explica.Trainer().append("abc", ["A"]), ["append()", "'xseq'"]),
        (lambda: explica.Trainer().append([["a"]], "A"), ["append()", "'yseq'"]),
        (lambda: explica.Trainer().append([["a"]], ["A"], group=1.5), ["append()", "'group'"]),
        (lambda: explica.Trainer().set(1, 2), ["set()", "'name'"]),
        (lambda: explica.Trainer().set("c2", None), ["c2"]),
        (lambda: explica.Trainer().get(3), ["get()", "'name'"]),
        (lambda: explica.Trainer().set_params([1]), ["set_params()", "'params'"]),
        (lambda: explica.Trainer().help(None), ["help()", "'name'"]),
        (lambda: explica.Trainer().select(5), ["select()", "'algorithm'"]),
        (lambda: explica.Trainer().train(5), ["train()", "'model'"]),
        (lambda: explica.Trainer().train("m", holdout="1"), ["train()", "'holdout'"]),
        (lambda: explica.Tagger().open(5), ["open()", "'name'"]),
        (lambda: explica.Tagger().open_inmemory("text"), ["open_inmemory()", "'value'"]),
        (lambda: explica.Tagger().open(model).thing.set(5), ["set()", "'xseq'"]),
        (lambda: explica.Tagger().open(model).thing.tag([{"w": float("nan")}]), ["'w'", "finite"]),
        (lambda: tagged(model).probability("A"), ["probability()", "'yseq'"]),
        (lambda: tagged(model).marginal(1, 0), ["marginal()", "'y'"]),
        (lambda: tagged(model).marginal("A", "0"), ["marginal()", "'pos'"]),
        (lambda: explica.Tagger().open(model).thing.dump(5), ["dump()", "'filename'"]),
        (lambda: explica.ItemSequence(5), ["ItemSequence()", "'xseq'"]),
        (lambda: explica.ItemSequence([{1: 2}]), ["attribute name"]),
        (lambda: explica.Attribute(5), ["Attribute()", "'attr'"]),
        (lambda: explica.Attribute("a", "b"), ["Attribute()", "'value'"]),
        (lambda: pycrfsuite.Trainer().append([["a"]], [5]), ["append()", "'yseq'"]),
        (lambda: sklearn_crfsuite.CRF().predict([[{"w": "a"}]]), ["not fitted"]),
        (lambda: sklearn_crfsuite.CRF(c2="x").fit([[{"w": "a"}]], [["A"]]), ["c2"]),
    ]
    for call, names in cases:
        raises(call, names=names)


def tagged(model):
    tagger = explica.Tagger()
    tagger.open(model)
    tagger.set([{"w": "a"}])
    return tagger
