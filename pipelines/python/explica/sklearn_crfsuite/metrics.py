"""sklearn-crfsuite's metrics: scikit-learn's, over the flattened label sequences (every item of
every sequence), and whole-sequence accuracy."""
from itertools import chain


def flatten(sequences):
    return list(chain.from_iterable(sequences))


def _flat(metric):
    def wrapped(y_true, y_pred, *args, **kwargs):
        return metric(flatten(y_true), flatten(y_pred), *args, **kwargs)
    wrapped.__name__ = "flat_" + metric.__name__
    wrapped.__doc__ = f"sklearn.metrics.{metric.__name__} of the flattened sequences."
    return wrapped


def flat_accuracy_score(y_true, y_pred):
    """Token accuracy."""
    from sklearn.metrics import accuracy_score
    return _flat(accuracy_score)(y_true, y_pred)


def flat_precision_score(y_true, y_pred, **kwargs):
    from sklearn.metrics import precision_score
    return _flat(precision_score)(y_true, y_pred, **kwargs)


def flat_recall_score(y_true, y_pred, **kwargs):
    from sklearn.metrics import recall_score
    return _flat(recall_score)(y_true, y_pred, **kwargs)


def flat_f1_score(y_true, y_pred, **kwargs):
    from sklearn.metrics import f1_score
    return _flat(f1_score)(y_true, y_pred, **kwargs)


def flat_fbeta_score(y_true, y_pred, beta, **kwargs):
    from sklearn.metrics import fbeta_score
    return _flat(fbeta_score)(y_true, y_pred, beta=beta, **kwargs)


def flat_classification_report(y_true, y_pred, labels=None, **kwargs):
    from sklearn.metrics import classification_report
    return _flat(classification_report)(y_true, y_pred, labels=labels, **kwargs)


def sequence_accuracy_score(y_true, y_pred):
    """The share of sequences whose every label is right."""
    pairs = list(zip(y_true, y_pred))
    if not pairs:
        return 0.0
    return sum(1 for t, p in pairs if list(t) == list(p)) / len(pairs)
