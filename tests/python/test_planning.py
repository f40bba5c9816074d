"""Planning, validation, scoring and the measures from Python agree with the CLI on the same inputs."""
import json

import pytest

import explica
from conftest import REPO, cli, records_cat

GRIPPER = REPO / "datasets/ipc/gripper"
BLOCKS = REPO / "datasets/ipc/blocks"


def plan_file_steps(path):
    return [line.strip() for line in path.read_text().splitlines() if line.strip() and not line.startswith(";")]


@pytest.mark.parametrize("search", ["ff", "gbfs", "astar"])
def test_plan_is_explica_plans(tmp_path, search):
    domain, problem = BLOCKS / "domain.pddl", BLOCKS / "probBLOCKS-6-0.pddl"
    out = tmp_path / "plan"
    r = cli("plan", domain, problem, "--search", search, "-o", out)
    task = explica.load_task(domain, problem)
    got = explica.plan(task, search=search)
    assert got["status"] == "solved"
    assert [a.lower() for a in got["actions"]] == [a.lower() for a in plan_file_steps(out)]
    assert f"plan cost {got['cost']}" in r.stderr
    assert f"expansions {got['statistics']['expansions']}\n" in r.stderr
    assert f"planner {got['planner']}: solved" in r.stderr


def test_plan_limits_are_checked_and_reached():
    task = explica.load_task(GRIPPER / "domain.pddl", GRIPPER / "prob05.pddl")
    assert explica.plan(task, search="astar", max_expansions=5)["status"] == "limit"
    with pytest.raises(explica.InputError, match="parameter 'max_expansions' = -1"):
        explica.plan(task, max_expansions=-1)
    with pytest.raises(explica.InputError, match="max_evaluations' = 1.5"):
        explica.plan(task, max_evaluations=1.5)
    with pytest.raises(explica.InputError, match="unknown search"):
        explica.plan(task, search="dfs")


def test_validate_is_explica_validates(tmp_path):
    domain, problem = GRIPPER / "domain.pddl", GRIPPER / "prob01.pddl"
    task = explica.load_task(domain, problem)
    steps = explica.plan(task)["actions"]
    good = tmp_path / "good.plan"
    good.write_text("\n".join(steps) + "\n")
    v = explica.validate(task, good)
    assert v["valid"] and cli("validate", domain, problem, good).stdout == f"valid: {len(steps)} steps, cost {v['cost']}\n"
    bad = tmp_path / "bad.plan"
    bad.write_text("\n".join(steps[1:]) + "\n")
    v = explica.validate(task, steps[1:])
    r = cli("validate", domain, problem, bad, check=False)
    assert not v["valid"] and r.returncode == 1 and r.stdout == f"invalid: {v['reason']}\n"
    assert v["failing_step"] is not None and v["failed_precondition"]


def test_bad_pddl_raises_with_file_and_line(tmp_path):
    domain = tmp_path / "domain.pddl"
    text = (GRIPPER / "domain.pddl").read_text().splitlines()
    text[2] = text[2] + " (:requirements"  # an unclosed list on line 3
    domain.write_text("\n".join(text) + "\n")
    r = cli("plan", domain, GRIPPER / "prob01.pddl", check=False)
    assert r.returncode == 2
    with pytest.raises(explica.PddlError) as e:
        explica.load_task(domain, GRIPPER / "prob01.pddl")
    assert r.stderr.strip() == f"explica: {e.value}"
    assert str(e.value).startswith(f"{domain}:")
    with pytest.raises(explica.PddlError, match=r"^problem.pddl:1:"):
        explica.parse_task((GRIPPER / "domain.pddl").read_text(), "(define (problem")
    with pytest.raises(explica.InputError, match="cannot read"):
        explica.load_task(tmp_path / "missing.pddl", GRIPPER / "prob01.pddl")


def rover_files(runs, tmp_path, index=0):
    """A quickstart test problem as PDDL files, with its record."""
    problem = records_cat(runs["quickstart"] / "test_problems.rec")[index]
    (tmp_path / "d.pddl").write_text(problem["domain_pddl"])
    (tmp_path / "p.pddl").write_text(problem["problem_pddl"])
    return tmp_path / "d.pddl", tmp_path / "p.pddl", problem


def test_score_is_explica_score_json(runs, tmp_path):
    domain, problem, record = rover_files(runs, tmp_path)
    model = runs["quickstart"] / "model.rec"
    task = explica.load_task(domain, problem)
    plan = tmp_path / "plan"
    plan.write_text("\n".join(explica.plan(task)["actions"]) + "\n")
    goal_flags = [x for atom in record["public_goal"] for x in ("--public-goal", atom)]
    expected = json.loads(cli("score", domain, problem, plan, "--model", model, "--json", *goal_flags).stdout)
    got = explica.score(task, plan, model, public_goal=record["public_goal"])
    assert got == expected
    assert explica.theta(got["labels"]) == got["theta"] and explica.beta(got["labels"]) == got["beta"]
    with pytest.raises(explica.InputError, match="precondition"):
        explica.score(task, explica.plan(task)["actions"][1:], model)


def test_theta_and_beta_of_the_score_records(runs):
    for r in records_cat(runs["quickstart"] / "scores.rec"):
        assert explica.theta(r["predicted"]) == r["theta"]
        assert explica.beta(r["predicted"]) == r["beta"]
    pairs = [("START", "A"), ("A", "A"), ("", None), ("A", "B"), ("B", "")]
    assert explica.theta(pairs) == 0.75
    assert explica.beta(pairs, measure="eq7-sets") == pytest.approx(explica.beta(pairs))
    with pytest.raises(ValueError, match="eq9"):
        explica.theta(pairs, measure="eq9")


def test_score_file_is_the_score_stage(runs, tmp_path):
    q = runs["quickstart"]
    df = explica.score_file(q / "test_labeled.rec", q / "model.rec", tmp_path / "scores.rec", threads=1)
    assert explica.header(tmp_path / "scores.rec")["content_hash"] == explica.header(q / "scores.rec")["content_hash"]
    assert list(df.plan_id) == [r["plan_id"] for r in records_cat(q / "scores.rec")]
    with pytest.raises(explica.InputError, match="parameter 'threads'"):
        explica.run_stage("score", {"plans": str(q / "test_labeled.rec"), "model": str(q / "model.rec")},
                          str(tmp_path / "x.rec"), {"threads": -1})


def test_ff_expd_is_the_synthesize_stage(runs, tmp_path):
    q = runs["quickstart"]
    problems = tmp_path / "problems.rec"
    records = records_cat(q / "test_problems.rec")[:3]
    explica.write(problems, "Problem", records)
    out = tmp_path / "expd.rec"
    cli("stage", "synthesize", "--in", f"problems={problems}", "--in", f"model={q / 'model.rec'}", "-o", out,
        "-p", "alpha=2", "-p", "threads=1")
    for record, expected in zip(records, records_cat(out)):
        task = explica.parse_task(record["domain_pddl"], record["problem_pddl"])
        got = explica.plan(task, search="ff-expd", model=q / "model.rec", alpha=2, public_goal=record["public_goal"])
        assert (got["planner"], got["status"], got["actions"], got["cost"]) == (
            expected["planner"], expected["status"], expected["actions"], expected["cost"])
        assert got["statistics"] == expected["statistics"]
    with pytest.raises(explica.InputError, match="needs model"):
        explica.plan(task, search="ff-expd")


def test_long_calls_release_the_gil():
    import threading
    import time
    task = explica.load_task(BLOCKS / "domain.pddl", BLOCKS / "probBLOCKS-9-0.pddl")
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    start = time.perf_counter()
    explica.plan(task, search="astar", heuristic="blind", max_expansions=300000)
    took = time.perf_counter() - start
    done.set()
    t.join()
    # While the search ran, the other thread kept running Python (it would get no tick in with the GIL held).
    during = [x for x in ticks if start < x < start + took]
    assert took < 0.05 or len(during) > 10, (took, len(during))
