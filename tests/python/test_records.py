"""Records from Python: explica.read and explica.header against `explica records cat|stat`,
to_dataframe against pandas.json_normalize of `records cat`, RecordWriter files entering a
pipeline, and damaged files raising the CLI's message."""
import json
import math
import shutil

import pandas as pd
import pytest

import explica
from conftest import cli, records_cat

PIPELINE_TYPES = {"Problem", "Plan", "LabeledPlan", "FeatureSequence", "CrfModel", "Score", "Selection"}


def record_files(runs):
    return sorted(p for name in ("quickstart", "blocks", "fig4") for p in runs[name].glob("*.rec"))


def test_reads_every_record_type_the_pipelines_write_as_records_cat_does(runs):
    seen = set()
    for path in record_files(runs):
        got = list(explica.read(path))
        assert got == records_cat(path), path
        seen.add(explica.header(path)["record_type"])
    assert PIPELINE_TYPES <= seen


def test_reads_cv_results(runs, tmp_path):
    out = tmp_path / "cv.rec"
    cli("stage", "cv", "--in", f"sequences={runs['quickstart'] / 'train_features.rec'}", "-o", out,
        "-p", "c2_grid=0.5,1", "-p", "folds=2", "-p", "max_iterations=10")
    got = list(explica.read(out))
    assert got == records_cat(out) and sum(r["selected"] for r in got) == 1


def test_header_is_records_stat_json(runs):
    for path in record_files(runs)[:5]:
        assert explica.header(path) == json.loads(cli("records", "stat", "--json", path).stdout)
    made = explica.header(runs["quickstart"] / "scores.rec")["made_by"]
    assert made["pipeline"] == "quickstart" and made["step"] == "scores" and set(made["inputs"]) == {"plans", "model"}


def frames_equal(ours, theirs):
    # The same columns; ours in the schema's field order (json_normalize puts nested ones last).
    assert sorted(ours.columns) == sorted(theirs.columns)
    theirs = theirs[list(ours.columns)]
    assert len(ours) == len(theirs)
    for column in ours.columns:
        for a, b in zip(ours[column], theirs[column]):
            if isinstance(a, float) and math.isnan(a):
                assert b is None or (isinstance(b, float) and math.isnan(b)), column
            else:
                assert a == b, column


@pytest.mark.parametrize("name", ["train_plans", "train_labeled", "scores", "train_features"])
def test_dataframe_per_record_is_json_normalize_of_records_cat(runs, name):
    path = runs["quickstart"] / f"{name}.rec"
    frames_equal(explica.to_dataframe(path), pd.json_normalize(records_cat(path)))


def label_text(tasks):
    return "+".join(sorted(tasks))


def test_dataframe_per_action_rows_are_the_actions_of_records_cat(runs):
    scores = runs["quickstart"] / "scores.rec"
    df = explica.to_dataframe(scores, per="action")
    expected = [(r["plan_id"], i, label_text(l["current"]), label_text(l["next"]), r["theta"])
                for r in records_cat(scores) for i, l in enumerate(r["predicted"])]
    assert list(zip(df.plan_id, df.step, df.current, df.next, df.theta)) == expected
    assert "predicted" not in df.columns

    labeled = runs["quickstart"] / "test_labeled.rec"
    df = explica.to_dataframe(labeled, per="action")
    expected = [(r["plan"]["plan_id"], i, None if i == 0 else r["plan"]["actions"][i - 1], label_text(l["current"]))
                for r in records_cat(labeled) for i, l in enumerate(r["labels"])]
    assert list(zip(df["plan.plan_id"], df.step, df.action, df.current)) == expected

    with pytest.raises(ValueError, match="per='action' reads"):
        explica.to_dataframe(runs["quickstart"] / "model.rec", per="action")


def test_written_records_have_the_same_content_and_enter_a_pipeline(runs, tmp_path):
    q = runs["quickstart"]
    # Problems made in Python (here: copies of the quickstart's) solve to the quickstart's plans.
    problems = tmp_path / "problems.rec"
    head = explica.write(problems, "Problem", explica.read(q / "test_problems.rec"), parameters={"study": "t"})
    assert head["content_hash"] == explica.header(q / "test_problems.rec")["content_hash"]
    assert head["parameters"] == {"source": "python", "study": "t"}
    assert cli("records", "verify", problems).returncode == 0
    cli("stage", "solve", "--in", f"problems={problems}", "-o", tmp_path / "plans.rec", "-p", "search=ff")
    assert explica.header(tmp_path / "plans.rec")["content_hash"] == explica.header(q / "test_plans.rec")["content_hash"]

    # Plans and labeled plans likewise: the featurize stage reads them.
    for name, kind in (("train_plans", "Plan"), ("train_labeled", "LabeledPlan")):
        out = tmp_path / f"{name}.rec"
        with explica.RecordWriter(out, kind) as w:
            for r in explica.read(q / f"{name}.rec"):
                w.append(r)
        assert explica.header(out)["content_hash"] == explica.header(q / f"{name}.rec")["content_hash"]
    cli("stage", "featurize", "--in", f"plans={tmp_path / 'train_labeled.rec'}", "-o", tmp_path / "f.rec",
        "-p", "templates=ours", "-p", "label_scheme=pair")
    assert explica.header(tmp_path / "f.rec")["content_hash"] == explica.header(q / "train_features.rec")["content_hash"]


def test_a_problem_written_from_scratch_is_solved_by_the_solve_stage(tmp_path):
    from conftest import REPO
    domain = (REPO / "datasets/ipc/gripper/domain.pddl").read_text()
    problem = (REPO / "datasets/ipc/gripper/prob01.pddl").read_text()
    path = tmp_path / "p.rec"
    explica.write(path, "Problem", [{"problem_id": "g1", "domain_name": "gripper", "domain_pddl": domain,
                                     "problem_pddl": problem}])
    cli("stage", "solve", "--in", f"problems={path}", "-o", tmp_path / "plans.rec")
    [plan] = explica.read(tmp_path / "plans.rec")
    assert plan["status"] == "solved" and plan["plan_id"] == "g1/ff" and len(plan["actions"]) == 11


def test_writer_refuses_unknown_fields_types_and_records(tmp_path):
    with pytest.raises(ValueError, match="unknown field 'plan_idd'"):
        explica.write(tmp_path / "a.rec", "Plan", [{"plan_idd": "x"}])
    with pytest.raises(ValueError, match="record 1 .*unknown field 'problem.seeed'"):
        explica.write(tmp_path / "a.rec", "Plan", [{"plan_id": "x"}, {"problem": {"seeed": 3}}])
    with pytest.raises(ValueError, match="field 'cost'"):
        explica.write(tmp_path / "a.rec", "Plan", [{"cost": "cheap"}])
    # exact types: a count is never truncated from a real or wrapped from a negative number
    with pytest.raises(ValueError, match="field 'expansions' must be .* found the real 2.5"):
        explica.write(tmp_path / "a.rec", "Plan", [{"statistics": {"expansions": 2.5}}])
    with pytest.raises(ValueError, match="field 'seed' .* found the integer -1"):
        explica.write(tmp_path / "a.rec", "Problem", [{"seed": -1}])
    with pytest.raises(ValueError, match="writes Problem, Plan and LabeledPlan"):
        explica.RecordWriter(tmp_path / "a.rec", "Score")
    assert not (tmp_path / "a.rec").exists()  # nothing half-written is left


def cli_error(*args):
    r = cli(*args, check=False)
    assert r.returncode == 2
    assert r.stderr.startswith("explica: ")
    return r.stderr[len("explica: "):].strip()


def test_a_damaged_file_raises_the_clis_message(runs, tmp_path):
    original = runs["quickstart"] / "train_labeled.rec"
    damaged = tmp_path / "damaged.rec"
    data = bytearray(original.read_bytes())
    data[len(data) // 2] ^= 0x40
    damaged.write_bytes(bytes(data))
    message = cli_error("records", "cat", damaged)
    assert "frame" in message and "file byte" in message
    with pytest.raises(explica.RecordFileError) as e:
        list(explica.read(damaged))
    assert str(e.value) == message
    with pytest.raises(explica.RecordFileError) as e:
        explica.to_dataframe(damaged)
    assert str(e.value) == message

    cut = tmp_path / "cut.rec"
    cut.write_bytes(bytes(data[: len(data) // 3]))
    with pytest.raises(explica.RecordFileError) as e:
        list(explica.read(cut))
    assert str(e.value) == cli_error("records", "cat", cut)
    assert "file ends at byte" in str(e.value)
    assert isinstance(e.value, explica.InputError) and isinstance(e.value, ValueError)
