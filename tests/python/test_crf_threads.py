"""Objects shared by threads (issue 35, item 3): one Tagger and one model used by 8 threads at
once give exactly the answers of single calls; a Trainer refuses calls from another thread
while it trains instead of racing."""
import threading

import pytest

import explica.pycrfsuite as pycrfsuite
from crf_data import X_TEST, X_TRAIN, Y_TRAIN


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    path = str(tmp_path_factory.mktemp("threads") / "model")
    trainer = pycrfsuite.Trainer(verbose=False, params={"max_iterations": 30})
    for xseq, yseq in zip(X_TRAIN, Y_TRAIN):
        trainer.append(xseq, yseq)
    trainer.train(path)
    return path


def test_eight_threads_on_one_tagger_get_the_single_calls_answers(model):
    tagger = pycrfsuite.Tagger()
    tagger.open(model)
    expected = []
    for xseq in X_TEST:
        labels = tagger.tag(xseq)
        expected.append((labels, tagger.probability(labels), [tagger.marginal(y, 0) for y in labels[:1]]))
    wrong, calls = [], []

    def work(offset):
        n = 0
        for round_ in range(3):
            for k in range(len(X_TEST)):
                i = (k + offset * 13 + round_) % len(X_TEST)
                if (i + offset) % 2:
                    got = tagger.tag(X_TEST[i])
                else:
                    tagger.set(X_TEST[i])
                    got = tagger.tag()
                labels, probability, marginal = expected[i]
                if got != labels or tagger.probability(got) != probability or \
                        [tagger.marginal(y, 0) for y in got[:1]] != marginal:
                    wrong.append(i)
                n += 1
        calls.append(n)

    threads = [threading.Thread(target=work, args=(t,)) for t in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sum(calls) == 8 * 3 * len(X_TEST)
    assert wrong == []


def test_a_trainer_refuses_another_thread_while_it_trains(tmp_path):
    inside, release = threading.Event(), threading.Event()

    class Pausing(pycrfsuite.Trainer):
        def on_iteration(self, log, info):
            if info["num"] == 1:
                inside.set()
                release.wait(30)

    trainer = Pausing("ap", params={"max_iterations": 2}, verbose=True)
    for xseq, yseq in zip(X_TRAIN[:30], Y_TRAIN[:30]):
        trainer.append(xseq, yseq)
    errors = []
    worker = threading.Thread(target=lambda: trainer.train(str(tmp_path / "m")))
    worker.start()
    assert inside.wait(30)
    for call in (lambda: trainer.append(X_TRAIN[0], Y_TRAIN[0]), lambda: trainer.set("max_iterations", 5),
                 lambda: trainer.train(str(tmp_path / "other")), trainer.clear):
        try:
            call()
        except RuntimeError as e:
            errors.append(str(e))
    release.set()
    worker.join()
    assert len(errors) == 4 and all("another thread" in e for e in errors)
    assert (tmp_path / "m").exists()
