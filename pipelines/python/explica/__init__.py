"""explica from Python: records as dicts and pandas DataFrames, the planner, the CRF and the
measures theta and beta in-process, on the code the `explica` command runs (docs/python.md).

The compiled part is explica._explica (pipelines/python/*.cpp); this file adds what needs pandas,
explica/_crf.py the CRF's python-crfsuite shape; explica.pycrfsuite and explica.sklearn_crfsuite
are drop-ins for python-crfsuite and sklearn-crfsuite scripts.

    import explica
    df = explica.to_dataframe("out/quickstart/scores.rec")           # one row per plan
    steps = explica.to_dataframe("out/quickstart/scores.rec", per="action")
    task = explica.load_task("domain.pddl", "problem.pddl")
    result = explica.plan(task, search="ff")                          # or "gbfs", "astar", "ff-expd"
    explica.score(task, result["actions"], "out/quickstart/model.rec")
"""
from ._explica import *  # noqa: F401,F403  (read, header, RecordWriter, Task, plan, ..., Trainer, Tagger)
from ._explica import __version__, _columns  # noqa: F401
from ._crf import Attribute, CRFSuiteError, ItemSequence, ParsedDump, Tagger  # noqa: F401
from ._crf import ExplicaTrainer as Trainer  # noqa: F401

__all__ = [
    "read", "header", "to_dataframe", "write", "RecordWriter", "load_task", "parse_task", "Task", "plan",
    "validate", "score", "score_file", "theta", "beta", "run_stage", "stages", "Trainer", "Tagger",
    "ItemSequence", "Attribute", "CRFSuiteError", "ParsedDump",
    "InputError", "RecordFileError", "PddlError", "LimitError", "TrainingError",
]


def to_dataframe(path, per="record", columns=None):
    """The records of one file as a pandas DataFrame.

    per="record" (any record type): one row per record; nested objects become "a.b" columns (as
    pandas.json_normalize makes of `explica records cat`), arrays stay lists, undefined reals
    (null in JSON) are NaN.  per="action" (LabeledPlan, Score, Plan): one row per action, the
    record's non-array columns repeated on each row, then `step` (0 is a_0, START; plans without
    labels start at 1), `action` (the ground action, None for a_0; LabeledPlan and Plan only) and
    `current`, `next` (a label set as its tasks sorted and joined by '+', '' for the empty set).
    columns: keep only these columns, in this order.
    """
    import pandas as pd

    _, data = _columns(path, per)
    frame = pd.DataFrame(data)
    if columns is not None:
        frame = frame[list(columns)]
    return frame


def write(path, record_type, records, parameters=None):
    """Writes Problem, Plan or LabeledPlan records (an iterable of dicts with the fields of
    `explica records cat`) to a record file, atomically; returns its header (explica.header)."""
    with RecordWriter(path, record_type, parameters) as writer:  # noqa: F405
        writer.extend(records)
    return header(path)  # noqa: F405


def score_file(plans, model, output, **parameters):
    """The score stage over a file of LabeledPlan records (`explica stage score --in plans=PLANS
    --in model=MODEL -o OUTPUT`); parameters as its table (explica stages) says.  Returns the
    Score records as a DataFrame (one row per plan)."""
    run_stage("score", {"plans": str(plans), "model": str(model)}, str(output), parameters)  # noqa: F405
    return to_dataframe(output)
