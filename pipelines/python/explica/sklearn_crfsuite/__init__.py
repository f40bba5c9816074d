"""sklearn-crfsuite's estimator on explica's CRF: `from explica import sklearn_crfsuite` runs a
sklearn-crfsuite script unchanged, with scikit-learn's model selection (GridSearchCV,
RandomizedSearchCV, cross_val_score) on it (docs/python.md).

    crf = sklearn_crfsuite.CRF(algorithm="lbfgs", c1=0.1, c2=0.1, max_iterations=100)
    crf.fit(X_train, y_train)                      # X: lists of feature dicts, y: lists of labels
    y_pred = crf.predict(X_test)
    metrics.flat_f1_score(y_test, y_pred, average="weighted", labels=labels)

The model lives in memory (its file's bytes), so a CRF pickles and unpickles without temporary
files; model_filename keeps a copy on disk, as sklearn-crfsuite's does.
"""
import os
import tempfile

from .. import pycrfsuite
from . import metrics  # noqa: F401  (sklearn_crfsuite.metrics)

try:  # scikit-learn's BaseEstimator gives get_params/set_params/clone; without it, the same by hand
    from sklearn.base import BaseEstimator
except ImportError:  # pragma: no cover - scikit-learn is in the tests' packages
    import inspect

    class BaseEstimator:
        @classmethod
        def _get_param_names(cls):
            return sorted(p for p in inspect.signature(cls.__init__).parameters if p != "self")

        def get_params(self, deep=True):
            return {name: getattr(self, name) for name in self._get_param_names()}

        def set_params(self, **params):
            for name, value in params.items():
                if name not in self._get_param_names():
                    raise ValueError(f"Invalid parameter {name!r} for estimator {type(self).__name__}")
                setattr(self, name, value)
            return self


class LinePerIterationTrainer(pycrfsuite.Trainer):
    """Prints one line per iteration (sklearn-crfsuite's verbose trainer)."""

    def on_iteration(self, log, info):
        parts = [f"Iter {info['num']:<3} ", f"time={info.get('time', 0):<5.2f} ", f"loss={info.get('loss', 0):<8.2f} "]
        if "active_features" in info:
            parts.append(f"active={info['active_features']:<5} ")
        if "avg_precision" in info:
            parts.append(f"precision={info['avg_precision']:0.3f}  recall={info['avg_recall']:0.3f}  "
                         f"F1={info['avg_f1']:0.3f}  Acc(item/seq)={info['item_accuracy_float']:0.3f} "
                         f"{info['instance_accuracy_float']:0.3f}  ")
        if "feature_norm" in info:
            parts.append(f"feature_norm={info['feature_norm']:<8.2f}")
        print("".join(parts).strip())

    def on_optimization_end(self, log):
        last = self.logparser.last_iteration or {}
        scores = last.get("scores")
        if scores:
            rows = [(label, s.precision, s.recall, s.f1 or 0, s.ref) for label, s in sorted(scores.items())]
            try:
                from tabulate import tabulate
                table = tabulate(rows, headers=["Label", "Precision", "Recall", "F1", "Support"], floatfmt="0.3f")
            except ImportError:  # pragma: no cover
                table = "\n".join(" ".join(str(x) for x in row) for row in rows)
            width = len(table.splitlines()[0])
            print("=" * width)
            print(table)
            print("-" * width)
        super().on_optimization_end(log)

    def on_start(self, log):
        pass

    def on_featgen_progress(self, log, percent):
        pass

    def on_featgen_end(self, log):
        pass

    def on_prepared(self, log):
        pass

    def on_end(self, log):
        pass


# Constructor argument -> CRFsuite parameter name.
_PARAMETERS = {
    "min_freq": "feature.minfreq", "all_possible_states": "feature.possible_states",
    "all_possible_transitions": "feature.possible_transitions", "c1": "c1", "c2": "c2",
    "max_iterations": "max_iterations", "num_memories": "num_memories", "epsilon": "epsilon", "period": "period",
    "delta": "delta", "linesearch": "linesearch", "max_linesearch": "max_linesearch",
    "calibration_eta": "calibration.eta", "calibration_rate": "calibration.rate",
    "calibration_samples": "calibration.samples", "calibration_candidates": "calibration.candidates",
    "calibration_max_trials": "calibration.max_trials", "pa_type": "type", "c": "c",
    "error_sensitive": "error_sensitive", "averaging": "averaging", "variance": "variance", "gamma": "gamma",
}


class CRF(BaseEstimator):
    """A linear-chain CRF with scikit-learn's estimator interface (sklearn-crfsuite's CRF).

    Parameters left None take the algorithm's defaults (CRFsuite's).  algorithm: lbfgs, l2sgd,
    ap, pa, arow.  verbose prints a line per iteration; trainer_cls replaces the trainer class.
    """

    def __init__(self, algorithm=None, min_freq=None, all_possible_states=None, all_possible_transitions=None,
                 c1=None, c2=None, max_iterations=None, num_memories=None, epsilon=None, period=None, delta=None,
                 linesearch=None, max_linesearch=None, calibration_eta=None, calibration_rate=None,
                 calibration_samples=None, calibration_candidates=None, calibration_max_trials=None, pa_type=None,
                 c=None, error_sensitive=None, averaging=None, variance=None, gamma=None, verbose=False,
                 model_filename=None, keep_tempfiles=False, trainer_cls=None):
        self.algorithm = algorithm
        self.min_freq = min_freq
        self.all_possible_states = all_possible_states
        self.all_possible_transitions = all_possible_transitions
        self.c1 = c1
        self.c2 = c2
        self.max_iterations = max_iterations
        self.num_memories = num_memories
        self.epsilon = epsilon
        self.period = period
        self.delta = delta
        self.linesearch = linesearch
        self.max_linesearch = max_linesearch
        self.calibration_eta = calibration_eta
        self.calibration_rate = calibration_rate
        self.calibration_samples = calibration_samples
        self.calibration_candidates = calibration_candidates
        self.calibration_max_trials = calibration_max_trials
        self.pa_type = pa_type
        self.c = c
        self.error_sensitive = error_sensitive
        self.averaging = averaging
        self.variance = variance
        self.gamma = gamma
        self.verbose = verbose
        self.model_filename = model_filename
        self.keep_tempfiles = keep_tempfiles
        self.trainer_cls = trainer_cls
        self.training_log_ = None
        self._model_bytes = None
        self._tagger = None
        self._info_cached = None
        if model_filename is not None and os.path.exists(model_filename):
            with open(model_filename, "rb") as f:
                self._model_bytes = f.read()

    def _trainer(self):
        params = {}
        for argument, name in _PARAMETERS.items():
            value = getattr(self, argument)
            if value is not None:
                params[name] = value
        cls = self.trainer_cls or LinePerIterationTrainer
        return cls(algorithm=self.algorithm or "lbfgs", params=params, verbose=self.verbose)

    def fit(self, X, y, X_dev=None, y_dev=None):
        """Trains on X (lists of feature dicts) and y (lists of labels); X_dev, y_dev are scored
        after every iteration (the training log's holdout figures)."""
        if (X_dev is None) != (y_dev is None):
            raise ValueError("Pass both X_dev and y_dev to use the holdout data")
        trainer = self._trainer()
        for xseq, yseq in zip(X, y):
            trainer.append(xseq, yseq)
        if X_dev is not None:
            for xseq, yseq in zip(X_dev, y_dev):
                trainer.append(xseq, yseq, 1)
        if self.model_filename is not None:
            path, temporary = self.model_filename, False
        else:
            fd, path = tempfile.mkstemp(suffix=".rec", prefix="explica-crf-")
            os.close(fd)
            temporary = not self.keep_tempfiles
        try:
            trainer.train(path, holdout=-1 if X_dev is None else 1)
            with open(path, "rb") as f:
                self._model_bytes = f.read()
        finally:
            if temporary:
                os.unlink(path)
        self.training_log_ = trainer.logparser
        self._tagger = None
        self._info_cached = None
        return self

    @property
    def tagger_(self):
        """The explica.pycrfsuite.Tagger of the trained model (None before fit)."""
        if self._tagger is None and self._model_bytes is not None:
            tagger = pycrfsuite.Tagger()
            tagger.open_inmemory(self._model_bytes)
            self._tagger = tagger
        return self._tagger

    def _require_tagger(self):
        tagger = self.tagger_
        if tagger is None:
            raise ValueError("This CRF is not fitted yet: call fit(X, y) first")
        return tagger

    def predict_single(self, xseq):
        return self._require_tagger().tag(xseq)

    def predict(self, X):
        tagger = self._require_tagger()
        return [tagger.tag(xseq) for xseq in X]

    def predict_marginals_single(self, xseq):
        return self._require_tagger().marginals(xseq)

    def predict_marginals(self, X):
        tagger = self._require_tagger()
        return [tagger.marginals(xseq) for xseq in X]

    def score(self, X, y):
        """Token accuracy on X, y (metrics.flat_accuracy_score)."""
        return metrics.flat_accuracy_score(y, self.predict(X))

    @property
    def classes_(self):
        tagger = self.tagger_
        return None if tagger is None else tagger.labels()

    @property
    def _info(self):
        if self.tagger_ is None:
            return None
        if self._info_cached is None:
            self._info_cached = self.tagger_.info()
        return self._info_cached

    @property
    def size_(self):
        """The model file's size in bytes."""
        return None if self._info is None else int(self._info.header["size"])

    @property
    def num_attributes_(self):
        """Attributes with a non-zero weight."""
        return None if self._info is None else int(self._info.header["num_attrs"])

    @property
    def attributes_(self):
        if self._info is None:
            return None
        names = [None] * self.num_attributes_
        for name, index in self._info.attributes.items():
            names[int(index)] = name
        return names

    @property
    def state_features_(self):
        """{(attribute, label): weight} of the non-zero state features."""
        return None if self._info is None else self._info.state_features

    @property
    def transition_features_(self):
        """{(label_from, label_to): weight} of the non-zero transitions."""
        return None if self._info is None else self._info.transitions

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_tagger"] = None
        state["_info_cached"] = None
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)


__all__ = ["CRF", "LinePerIterationTrainer", "metrics"]
