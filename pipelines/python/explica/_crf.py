"""The CRF from Python in python-crfsuite's shape, around the compiled core (explica._explica's
_Trainer, _Model, _Sequence; pipelines/python/crf_bindings.cpp).

    trainer = explica.Trainer()              # explica's flavour; explica.pycrfsuite.Trainer is python-crfsuite's
    trainer.append(xseq, yseq)               # items: {"w": 1.0}, {"w": "the"} (= "w:the"), ["a", "b"], ...
    trainer.set_params({"c2": 1.0, "max_iterations": 50})
    trainer.train("model.rec")               # the CrfModel file `explica train` writes
    tagger = explica.Tagger()
    with tagger.open("model.rec"):
        tagger.tag(xseq); tagger.marginal("B-NP", 3); tagger.probability(yseq)

Training speaks CRFsuite's log (the lines its trainers print), so that message(), logparser
(last_iteration, iterations) and the on_* callbacks of a subclass behave as python-crfsuite's.

Threads: a Tagger keeps "the sequence set last" (set, then probability / marginal) per thread
(threading.local), and its model is an immutable _Model, so one Tagger may be shared by any
number of threads: each call works on its own state, with the GIL released for Viterbi and
forward-backward.  A Trainer raises RuntimeError when called from another thread while it trains.
"""
import contextlib
import fractions
import os
import re
import sys
import tempfile
import threading
import time
from collections import namedtuple

from ._explica import InputError, ItemSequence, TrainingError, _load_model, _Trainer

LabelScore = namedtuple("LabelScore", "match model ref precision recall f1")


class CRFSuiteError(Exception):
    """python-crfsuite's training error, with its code (explica raises it where training fails)."""

    _messages = {-1: "Unknown error occurred", -2: "Insufficient memory", -3: "Unsupported operation",
                 -4: "Incompatible data", -5: "Internal error", -6: "Overflow", -7: "Not implemented"}

    def __init__(self, code, detail=None):
        self.code = code
        message = self._messages.get(code, "Unexpected error")
        Exception.__init__(self, message if detail is None else f"{message}: {detail}")


class Attribute:
    """One weighted attribute of an item, (attr, value); lists of them are items."""

    __slots__ = ("attr", "value")

    def __init__(self, attr, value=1.0):
        if not isinstance(attr, (str, bytes)):
            raise TypeError(f"Attribute(): argument 'attr' must be a str, not {type(attr).__name__}")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise TypeError(f"Attribute(): argument 'value' must be a number, not {type(value).__name__}")
        self.attr = attr
        self.value = float(value)

    def __repr__(self):
        return f"Attribute({self.attr!r}, {self.value!r})"

    def __eq__(self, other):
        return isinstance(other, Attribute) and (self.attr, self.value) == (other.attr, other.value)


class TrainLogParser:
    """Reads CRFsuite's training log a line at a time, as python-crfsuite's does: events "start",
    "featgen_progress", "featgen_end", "prepared", "prepare_error", "iteration",
    "optimization_end", "end"; iterations (one dict per iteration: num, loss, feature_norm,
    error_norm, active_features, linesearch_trials, linesearch_step, time, scores and, with a
    holdout, avg_precision, avg_recall, avg_f1, item_accuracy(_float), instance_accuracy(_float))
    and last_iteration."""

    _ITERATION = re.compile(r"\*{5} (?:Iteration|Epoch) #(\d+) \*{5}\n")
    _FIELDS = [("loss", re.compile(r"Loss: (\d+\.\d+)"), float),
               ("feature_norm", re.compile(r"Feature norm: (\d+\.\d+)"), float),
               ("error_norm", re.compile(r"Error norm: (\d+\.\d+)"), float),
               ("active_features", re.compile(r"Active features: (\d+)"), int),
               ("linesearch_trials", re.compile(r"Line search trials: (\d+)"), int),
               ("linesearch_step", re.compile(r"Line search step: (\d+\.\d+)"), float),
               ("time", re.compile(r"Seconds required for this iteration: (\d+\.\d+)"), float)]
    _MACRO = re.compile(r"Macro-average precision, recall, F1: \((\d\.\d+), (\d\.\d+), (\d\.\d+)\)")
    _ITEMS = re.compile(r"Item accuracy: (\d+) / (\d+)")
    _INSTANCES = re.compile(r"Instance accuracy: (\d+) / (\d+)")
    _LABEL = re.compile(r"\s{4}(.+): \((\d+), (\d+), (\d+)\) \((\d\.\d+), (\d\.\d+), (\d\.\d+)\)")
    _UNSEEN = re.compile(r"\s{4}(.+): \((\d+), (\d+), (\d+)\) \(\*{6}, \*{6}, \*{6}\)")
    _SECONDS = re.compile(r"Seconds required: (\d+\.\d+)")

    def __init__(self):
        self.state = None
        self.featgen_percent = -2
        self.featgen_num_features = None
        self.featgen_seconds = None
        self.training_seconds = None
        self.storing_seconds = None
        self.iterations = []
        self.last_iteration = None
        self.log = []
        self.events = []

    @property
    def last_log(self):
        _, start, end = self.events[-1]
        return "".join(self.log[start:end])

    def feed(self, line):
        self.log.append(line)
        if self.state is None:
            self.state = "STARTING"
            self._starting(line)
            self.events.append(("start", 0, len(self.log)))
            return "start"
        event = getattr(self, "_" + self.state.lower())(line)
        if event is not None:
            start, end = self.events[-1][2], len(self.log)
            if event in ("prepared", "optimization_end"):
                end -= 1
            self.events.append((event, start, end))
        return event

    def _seconds(self, line):
        m = self._SECONDS.match(line)
        return float(m.group(1)) if m else None

    def _starting(self, line):
        if line.startswith("Feature generation"):
            self.state = "FEATGEN"

    def _featgen(self, line):
        if line and line in "0123456789.10":
            self.featgen_percent += 2
            return "featgen_progress"
        m = re.match(r"Number of features: (\d+)", line)
        if m:
            self.featgen_num_features = int(m.group(1))
            return None
        if self._seconds(line) is not None:
            self.featgen_seconds = self._seconds(line)
            self.state = "AFTER_FEATGEN"
            return "featgen_end"
        return None

    def _after_featgen(self, line):
        if self._ITERATION.match(line):
            self.state = "ITERATION"
            self._iteration(line)
            return "prepared"
        if "terminated with error" in line:
            self.state = "AFTER_ITERATION"
            return "prepare_error"
        return None

    def _iteration(self, line):
        m = self._ITERATION.match(line)
        if m:
            self.last_iteration = {"num": int(m.group(1)), "scores": {}}
            self.iterations.append(self.last_iteration)
            return None
        if line == "\n":
            self.state = "AFTER_ITERATION"
            return "iteration"
        it = self.last_iteration
        for key, pattern, kind in self._FIELDS:
            m = pattern.match(line)
            if m:
                it[key] = kind(m.group(1))
        m = self._MACRO.match(line)
        if m:
            it["avg_precision"], it["avg_recall"], it["avg_f1"] = map(float, m.groups())
        for key, pattern in (("item_accuracy", self._ITEMS), ("instance_accuracy", self._INSTANCES)):
            m = pattern.match(line)
            if m:
                it[key] = fractions.Fraction(int(m.group(1)), int(m.group(2)))
                it[key + "_float"] = float(it[key])
        m = self._LABEL.match(line)
        if m:
            it["scores"][m.group(1)] = LabelScore(int(m.group(2)), int(m.group(3)), int(m.group(4)),
                                                  float(m.group(5)), float(m.group(6)), float(m.group(7)))
        m = self._UNSEEN.match(line)
        if m:
            it["scores"][m.group(1)] = LabelScore(int(m.group(2)), int(m.group(3)), int(m.group(4)), None, None, None)
        return None

    def _after_iteration(self, line):
        if self._ITERATION.match(line):
            self.state = "ITERATION"
            return self._iteration(line)
        m = re.match(r"Total seconds required for training: (\d+\.\d+)", line)
        if m:
            self.training_seconds = float(m.group(1))
        if line.startswith("Storing the model"):
            self.state = "STORING"
            return "optimization_end"
        return None

    def _storing(self, line):
        if line == "\n":
            return "end"
        if self._seconds(line):
            self.storing_seconds = self._seconds(line)
        return None


# What CRFsuite prints before the first iteration, per algorithm (its train_*.c headers).
_HEADERS = {
    "lbfgs": ("L-BFGS optimization", ["c1", "c2", "num_memories", "max_iterations", "epsilon", ("stop", "period"),
                                      "delta", "linesearch", ("linesearch.max_iterations", "max_linesearch")]),
    "newton": ("Trust-region Newton optimization (explica)", ["c2", "max_iterations", "epsilon", "period", "delta",
                                                              "cg_tolerance", "preconditioner"]),
    "l2sgd": ("Stochastic Gradient Descent (SGD)", ["c2", "max_iterations", "period", "delta"]),
    "ap": ("Averaged perceptron", ["max_iterations", "epsilon"]),
    "pa": ("Passive Aggressive", ["type", "c", "error_sensitive", "averaging", "max_iterations", "epsilon"]),
    "arow": ("Adaptive Regularization of Weights (AROW)", ["variance", "gamma", "max_iterations", "epsilon"]),
}
_ENDINGS = {"lbfgs": "L-BFGS", "newton": "Newton", "l2sgd": "SGD"}


def _number(value):
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, float):
        return f"{value:f}"
    return str(value)


class _CrfsuiteLog:
    """Writes CRFsuite's training log for one train() call, a line per message()."""

    def __init__(self, trainer, holdout):
        self.trainer = trainer
        self.holdout = holdout
        self.started = time.monotonic()
        self.first = True

    def emit(self, line):
        self.trainer.message(line)

    def start(self):
        if self.holdout >= 0:
            self.emit(f"Holdout group: {self.holdout + 1}\n")
            self.emit("\n")
        get = self.trainer.get
        self.emit("Feature generation\n")
        self.emit("type: CRF1d\n")
        self.emit(f"feature.minfreq: {get('feature.minfreq'):f}\n")
        self.emit(f"feature.possible_states: {int(get('feature.possible_states'))}\n")
        self.emit(f"feature.possible_transitions: {int(get('feature.possible_transitions'))}\n")
        self.emit("0")

    def iteration(self, info):
        if self.first:
            self.first = False
            self._prepared(info)
        name = self.trainer._core.algorithm
        head = "Epoch" if name == "l2sgd" else "Iteration"
        self.emit(f"***** {head} #{info['iteration']} *****\n")
        self.emit(f"Loss: {info['loss']:f}\n")
        if name == "l2sgd":
            if info["improvement"] == info["improvement"]:  # not NaN: the window is full
                self.emit(f"Improvement ratio: {info['improvement']:f}\n")
            self.emit(f"Feature L2-norm: {info['feature_norm']:f}\n")
            self.emit(f"Learning rate (eta): {info['learning_rate']:f}\n")
            self.emit(f"Total number of feature updates: {info['updates']}\n")
        else:
            self.emit(f"Feature norm: {info['feature_norm']:f}\n")
        if name in ("lbfgs", "newton"):
            self.emit(f"Error norm: {info['error_norm']:f}\n")
            self.emit(f"Active features: {info['active_features']}\n")
            if name == "lbfgs":
                self.emit(f"Line search trials: {info['linesearch_trials']}\n")
                self.emit(f"Line search step: {info['linesearch_step']:f}\n")
        self.emit(f"Seconds required for this iteration: {info['seconds']:.3f}\n")
        if "holdout" in info:
            self._holdout(info["holdout"])
        self.emit("\n")

    def _prepared(self, info):
        for percent in range(2, 101, 2):
            self.emit(str(percent // 10) if percent % 10 == 0 else ".")
        self.emit("\n")
        self.emit(f"Number of features: {info['features']}\n")
        self.emit(f"Seconds required: {info['seconds']:.3f}\n")
        self.emit("\n")
        title, names = _HEADERS.get(self.trainer._core.algorithm, (self.trainer._core.algorithm, []))
        self.emit(title + "\n")
        for entry in names:
            shown, name = entry if isinstance(entry, tuple) else (entry, entry)
            self.emit(f"{shown}: {_number(self.trainer.get(name))}\n")
        self.emit("\n")
        # The seconds of the first iteration are not known apart from feature generation's.
        info["seconds"] = 0.0

    def _holdout(self, h):
        self.emit("Performance by label (#match, #model, #ref) (precision, recall, F1):\n")
        macro = [0.0, 0.0, 0.0]
        labels = h["labels"]
        for name, match, model, ref in labels:
            if ref == 0:
                self.emit(f"    {name}: ({match}, {model}, {ref}) (******, ******, ******)\n")
                continue
            p = match / model if model else 0.0
            r = match / ref
            f = 2 * p * r / (p + r) if p + r > 0 else 0.0
            macro = [macro[0] + p, macro[1] + r, macro[2] + f]
            self.emit(f"    {name}: ({match}, {model}, {ref}) ({p:1.4f}, {r:1.4f}, {f:1.4f})\n")
        n = max(1, len(labels))
        self.emit(f"Macro-average precision, recall, F1: ({macro[0] / n:f}, {macro[1] / n:f}, {macro[2] / n:f})\n")
        items = h["items"]
        self.emit(f"Item accuracy: {h['items_correct']} / {items} ({h['items_correct'] / items if items else 0:1.4f})\n")
        seqs = h["sequences"]
        self.emit(f"Instance accuracy: {h['sequences_correct']} / {seqs} "
                  f"({h['sequences_correct'] / seqs if seqs else 0:1.4f})\n")

    def finish(self, report, model):
        name = _ENDINGS.get(self.trainer._core.algorithm)
        reason = report["stop_reason"]
        if name is None:
            if reason == "epsilon":
                self.emit("Terminated with the stopping criterion\n")
                self.emit("\n")
        elif reason == "max_iterations":
            self.emit(f"{name} terminated with the maximum number of iterations\n")
        else:
            self.emit(f"{name} terminated with the stopping criteria\n")
        self.emit(f"Total seconds required for training: {time.monotonic() - self.started:.3f}\n")
        self.emit("\n")
        if model:
            self.emit("Storing the model\n")
            self.emit(f"Number of active features: {report['active_features']} ({report['features']})\n")
            self.emit(f"Number of active attributes: {report['active_attributes']} ({report['attributes']})\n")
            self.emit(f"Number of active labels: {report['labels']} ({report['labels']})\n")
            self.emit("Writing labels\n")
            self.emit("Writing attributes\n")
            self.emit("Writing feature references for transitions\n")
            self.emit("Writing feature references for attributes\n")
            self.emit("Seconds required: 0.000\n")
            self.emit("\n")


class BaseTrainer:
    """A CRF trainer: appended sequences, an algorithm and its parameters, train().

    algorithm: lbfgs (default), l2sgd, ap (averaged-perceptron), pa (passive-aggressive), arow,
    or explica's newton; params: a dict for set_params; verbose: print the training log.
    """

    _crfsuite_features = False  # explica's features: START/END and all transitions
    _all_parameters = True      # params() lists explica's parameters too

    def __new__(cls, *args, **kwargs):
        self = super().__new__(cls)
        self._core = _Trainer(cls._crfsuite_features, 1)
        self.verbose = False
        self.logparser = None
        return self

    def __init__(self, algorithm=None, params=None, verbose=True, threads=None):
        if algorithm is not None:
            self.select(algorithm)
        if threads is not None:
            self._core.set("threads", threads)
        if params is not None:
            self.set_params(params)
        self.verbose = verbose

    # -- data ---------------------------------------------------------------------------------
    def append(self, xseq, yseq, group=0):
        """Adds one sequence: xseq its items (or an ItemSequence), yseq its labels, group a holdout group."""
        self._core.append(xseq, yseq, group)

    def clear(self):
        """Removes every appended sequence."""
        self._core.clear()

    # -- algorithm and parameters ---------------------------------------------------------------
    def select(self, algorithm, type="crf1d"):
        """Chooses the algorithm (with its default parameters): lbfgs, l2sgd, ap, pa, arow, newton."""
        self._core.select(algorithm, type)

    def params(self):
        """The parameter names of the selected algorithm."""
        return self._core.parameters(self._all_parameters)

    def set(self, name, value):
        """Sets one parameter; a bad name or value raises ValueError (explica.InputError)."""
        if not isinstance(name, str):
            raise TypeError(f"Trainer.set(): argument 'name' must be a str, not {type(name).__name__}")
        if name not in self.params():
            raise InputError(f"Parameter not found: {name} (unknown to the {self._core.algorithm} trainer, whose "
                             f"parameters are {', '.join(self.params())})")
        self._core.set(name, value)

    def get(self, name):
        """A parameter's value, typed as python-crfsuite gives it (bool, int, float or str)."""
        if not isinstance(name, str):
            raise TypeError(f"Trainer.get(): argument 'name' must be a str, not {type(name).__name__}")
        if name not in self.params():
            raise ValueError(f"Parameter not found: {name}")
        return self._core.get(name)

    def set_params(self, params):
        """Sets parameters from a {name: value} dict."""
        if not isinstance(params, dict):
            raise TypeError(f"Trainer.set_params(): argument 'params' must be a dict, not {type(params).__name__}")
        for key, value in params.items():
            self.set(key, value)

    def get_params(self):
        """Every parameter of the selected algorithm, {name: value}."""
        return {name: self.get(name) for name in self.params()}

    def help(self, name):
        """The description of a parameter."""
        if not isinstance(name, str):
            raise TypeError(f"Trainer.help(): argument 'name' must be a str, not {type(name).__name__}")
        if name not in self.params():
            raise ValueError(f"Parameter not found: {name}")
        return self._core.help(name)

    # -- training ------------------------------------------------------------------------------
    def train(self, model, holdout=-1):
        """Trains on the appended sequences (those of group `holdout` held out and scored after
        every iteration) and writes the model file; model '' trains without writing one.  Returns
        what the training did (algorithm, iterations, objective, features, ...)."""
        if not isinstance(model, (str, os.PathLike)):
            raise TypeError(f"Trainer.train(): argument 'model' must be a path (str), not {type(model).__name__}")
        if isinstance(holdout, bool) or not isinstance(holdout, int):
            raise TypeError(f"Trainer.train(): argument 'holdout' must be an int, not {type(holdout).__name__}")
        self._core.ensure_idle("train")
        self._before_train()
        log = _CrfsuiteLog(self, holdout)
        log.start()
        report = self._core.train(model, holdout, log.iteration)
        log.finish(report, os.fspath(model))
        return report

    def _before_train(self):
        pass

    def message(self, message):
        """Receives each line of the training log; prints it when verbose."""
        if self.verbose:
            print(message, end="")


class Trainer(BaseTrainer):
    """BaseTrainer with the training log parsed (logparser) and the on_* callbacks called when
    verbose, as python-crfsuite's Trainer."""

    def _before_train(self):
        self.logparser = TrainLogParser()

    def message(self, message):
        event = self.logparser.feed(message)
        if not self.verbose or event is None:
            return
        log = self.logparser.last_log
        if event == "start":
            self.on_start(log)
        elif event == "featgen_progress":
            self.on_featgen_progress(log, self.logparser.featgen_percent)
        elif event == "featgen_end":
            self.on_featgen_end(log)
        elif event == "prepared":
            self.on_prepared(log)
        elif event == "prepare_error":
            self.on_prepare_error(log)
        elif event == "iteration":
            self.on_iteration(log, self.logparser.last_iteration)
        elif event == "optimization_end":
            self.on_optimization_end(log)
        elif event == "end":
            self.on_end(log)

    def on_start(self, log):
        print(log, end="")

    def on_featgen_progress(self, log, percent):
        print(log, end="")

    def on_featgen_end(self, log):
        print(log, end="")

    def on_prepared(self, log):
        print(log, end="")

    def on_prepare_error(self, log):
        print(log, end="")

    def on_iteration(self, log, info):
        print(log, end="")

    def on_optimization_end(self, log):
        print(log, end="")

    def on_end(self, log):
        print(log, end="")


class ParsedDump:
    """Tagger.info(): header, labels and attributes ({name: "id"}), transitions
    ({(from, to): weight}) and state_features ({(attribute, label): weight}), the non-zero weights."""

    def __init__(self, info=None):
        info = info or {}
        self.header = info.get("header", {})
        self.labels = info.get("labels", {})
        self.attributes = info.get("attributes", {})
        self.transitions = info.get("transitions", {})
        self.state_features = info.get("state_features", {})
        self.start = info.get("start", {})
        self.end = info.get("end", {})
        self.training = info.get("training", {})

    # explica.Tagger.info() was a dict: its keys still read.
    def __getitem__(self, key):
        return {"labels": list(self.labels), "attributes": len(self.attributes),
                "active_features": int(self.header.get("num_features", 0)), "training": self.training}[key]


class Tagger:
    """Tags sequences with a model file.  open() returns a context manager that closes it.
    set(xseq) then probability()/marginal() work on "the sequence set last" of the calling
    thread, so a Tagger may be shared by threads."""

    def __new__(cls, *args, **kwargs):
        self = super().__new__(cls)
        self._model = None
        self._local = threading.local()
        return self

    def open(self, name):
        """Opens a model file (a CrfModel record file, what Trainer.train writes)."""
        self._model = _load_model(name)
        self._local = threading.local()
        return contextlib.closing(self)

    def open_inmemory(self, value):
        """Opens a model from the bytes of a model file."""
        if not isinstance(value, (bytes, bytearray, memoryview)):
            raise TypeError(f"Tagger.open_inmemory(): argument 'value' must be bytes, not {type(value).__name__}")
        fd, name = tempfile.mkstemp(suffix=".rec", prefix="explica-model-")
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(value)
            self._model = _load_model(name)
        finally:
            os.unlink(name)
        self._local = threading.local()
        return contextlib.closing(self)

    def close(self):
        self._model = None
        self._local = threading.local()

    def _opened(self):
        model = self._model
        if model is None:
            raise ValueError("The tagger is not opened: call open(name) first")
        return model

    def labels(self):
        return self._opened().labels()

    def set(self, xseq):
        """Sets the sequence that probability() and marginal() of this thread then use."""
        self._local.sequence = self._opened().encode(xseq, "Tagger.set")

    def _current(self, function):
        sequence = getattr(self._local, "sequence", None)
        if sequence is None:
            self._opened()
            raise ValueError(f"Tagger.{function}(): no sequence: call set(xseq) or tag(xseq) first")
        return sequence

    def tag(self, xseq=None):
        """Viterbi labels of xseq (or of the sequence set last)."""
        if xseq is not None:
            self._local.sequence = self._opened().encode(xseq, "Tagger.tag")
        return self._current("tag").tag()

    def probability(self, yseq):
        """P(yseq | x) of the sequence set last."""
        return self._current("probability").probability(yseq)

    def marginal(self, y, pos):
        """P(label y at position pos | x) of the sequence set last."""
        return self._current("marginal").marginal(y, pos)

    def marginals(self, xseq=None):
        """Every position's {label: P(label | x)} (explica's; what sklearn's predict_marginals needs)."""
        if xseq is not None:
            self._local.sequence = self._opened().encode(xseq, "Tagger.marginals")
        return self._current("marginals").marginals()

    def info(self):
        """The model's ParsedDump (header, labels, attributes, transitions, state_features)."""
        return ParsedDump(self._opened().info())

    def dump(self, filename=None):
        """Writes the model as CRFsuite's dump text to filename (default: stdout)."""
        text = self._opened().dump()
        if filename is None:
            sys.stdout.write(text)
            sys.stdout.flush()
            return
        if not isinstance(filename, (str, os.PathLike)):
            raise TypeError(f"Tagger.dump(): argument 'filename' must be a path (str), not {type(filename).__name__}")
        with open(filename, "w", encoding="utf-8") as f:
            f.write(text)


class ExplicaTrainer(Trainer):
    """explica.Trainer: explica's feature set (START/END, every transition), params() with
    explica's parameters too (feature.start_end, shuffle_seed, threads, newton's), quiet by default, and
    train() returning what the training did.  explica.pycrfsuite.Trainer is python-crfsuite's."""

    def __init__(self, algorithm="lbfgs", params=None, verbose=False, threads=1):
        super().__init__(algorithm, params, verbose, threads)


def _train_or_crfsuite_error(train):
    """Trainer.train of python-crfsuite's flavour: CRFSuiteError for a failed training, None returned."""
    def wrapped(self, model, holdout=-1):
        try:
            train(self, model, holdout)
        except TrainingError as e:
            raise CRFSuiteError(-6, str(e)) from e
    wrapped.__doc__ = train.__doc__
    return wrapped


__all__ = ["Attribute", "BaseTrainer", "ExplicaTrainer", "CRFSuiteError", "ItemSequence", "ParsedDump", "Tagger", "Trainer",
           "TrainLogParser"]
