"""explica.sklearn_crfsuite as sklearn-crfsuite: its tutorial (rewritten for the committed
CoNLL-2000 sample), its estimator's attributes, pickling, and scikit-learn's model selection."""
import pickle

import pytest

sklearn = pytest.importorskip("sklearn")
import scipy.stats  # noqa: E402
from sklearn.metrics import make_scorer  # noqa: E402
from sklearn.model_selection import GridSearchCV, RandomizedSearchCV, cross_val_score  # noqa: E402

from explica import sklearn_crfsuite  # noqa: E402
from explica.sklearn_crfsuite import metrics  # noqa: E402
from crf_data import X_TEST, X_TRAIN, Y_TEST, Y_TRAIN, chunk_f1  # noqa: E402


@pytest.fixture(scope="module")
def crf():
    crf = sklearn_crfsuite.CRF(algorithm="lbfgs", c1=0.1, c2=0.1, max_iterations=100, all_possible_transitions=True)
    return crf.fit(X_TRAIN, Y_TRAIN)


def test_the_tutorial(crf):
    labels = [label for label in crf.classes_ if label != "O"]
    y_pred = crf.predict(X_TEST)
    f1 = metrics.flat_f1_score(Y_TEST, y_pred, average="weighted", labels=labels)
    assert 0.8 < f1 <= 1
    assert chunk_f1(Y_TEST, y_pred) > 0.8
    report = metrics.flat_classification_report(Y_TEST, y_pred, labels=sorted(labels), digits=3)
    assert "B-NP" in report
    assert crf.score(X_TEST, Y_TEST) == metrics.flat_accuracy_score(Y_TEST, y_pred)
    assert 0 <= metrics.sequence_accuracy_score(Y_TEST, y_pred) <= 1
    assert crf.predict_single(X_TEST[0]) == y_pred[0]
    marginals = crf.predict_marginals(X_TEST[:3])
    assert len(marginals[0]) == len(X_TEST[0]) and sum(marginals[0][0].values()) == pytest.approx(1)
    assert crf.training_log_.last_iteration["num"] <= 100
    assert crf.size_ > 0 and crf.num_attributes_ > 0 and len(crf.attributes_) == crf.num_attributes_
    assert all(a in crf.attributes_ for a, _ in crf.state_features_)
    assert all(a in crf.classes_ and b in crf.classes_ for a, b in crf.transition_features_)


def test_pickling_keeps_the_model(crf):
    copy = pickle.loads(pickle.dumps(crf))
    assert copy.predict(X_TEST[:20]) == crf.predict(X_TEST[:20])
    assert copy.get_params() == crf.get_params()


def test_dev_data_is_scored_every_iteration():
    crf = sklearn_crfsuite.CRF(algorithm="pa", max_iterations=3)
    crf.fit(X_TRAIN, Y_TRAIN, X_dev=X_TEST, y_dev=Y_TEST)
    assert [i["num"] for i in crf.training_log_.iterations] == [1, 2, 3]
    assert 0 < crf.training_log_.last_iteration["avg_f1"] <= 1
    with pytest.raises(ValueError):
        crf.fit(X_TRAIN, Y_TRAIN, X_dev=X_TEST)


def test_model_selection():
    labels = ["B-NP", "I-NP", "B-VP", "B-PP"]
    scorer = make_scorer(metrics.flat_f1_score, average="weighted", labels=labels)
    X, y = X_TRAIN[:120], Y_TRAIN[:120]
    scores = cross_val_score(sklearn_crfsuite.CRF(max_iterations=20), X, y, cv=3, scoring=scorer)
    assert len(scores) == 3 and all(0.5 < s <= 1 for s in scores)
    grid = GridSearchCV(sklearn_crfsuite.CRF(max_iterations=20), {"c2": [0.01, 1.0]}, cv=2, scoring=scorer)
    grid.fit(X, y)
    assert grid.best_params_["c2"] in (0.01, 1.0) and 0.5 < grid.best_score_ <= 1
    search = RandomizedSearchCV(sklearn_crfsuite.CRF(max_iterations=20, all_possible_transitions=True),
                                {"c1": scipy.stats.expon(scale=0.5), "c2": scipy.stats.expon(scale=0.05)},
                                cv=2, n_iter=2, scoring=scorer, random_state=0)
    search.fit(X, y)
    assert search.best_estimator_.predict(X_TEST[:5])
