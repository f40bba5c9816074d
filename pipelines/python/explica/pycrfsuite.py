"""python-crfsuite's API on explica's CRF: `import explica.pycrfsuite as pycrfsuite` runs a
python-crfsuite script unchanged (docs/python.md).

Trainer, BaseTrainer, Tagger, ItemSequence, Attribute, CRFSuiteError, TrainLogParser and
ParsedDump behave as python-crfsuite's: its algorithms (lbfgs, l2sgd, ap / averaged-perceptron,
pa / passive-aggressive, arow) with CRFsuite's parameter names, defaults and value types, its
feature set (no START/END features, only transitions seen in training), its feature spelling
({"postag": "DT"} is the attribute "postag:DT"), its training log, logparser and callbacks.
Model files are explica's CrfModel record files (Tagger.open reads those, not CRFsuite's binary
format).  Where explica differs, docs/python.md says so.
"""
from . import _crf
from ._crf import Attribute, CRFSuiteError, ItemSequence, ParsedDump, Tagger, TrainLogParser

CRFSUITE_VERSION = "0.12 (explica)"


class BaseTrainer(_crf.BaseTrainer):
    __doc__ = _crf.BaseTrainer.__doc__
    _crfsuite_features = True
    _all_parameters = False
    train = _crf._train_or_crfsuite_error(_crf.BaseTrainer.train)


class Trainer(BaseTrainer, _crf.Trainer):
    __doc__ = _crf.Trainer.__doc__


__all__ = ["Attribute", "BaseTrainer", "CRFSuiteError", "CRFSUITE_VERSION", "ItemSequence", "ParsedDump", "Tagger",
           "Trainer", "TrainLogParser"]
