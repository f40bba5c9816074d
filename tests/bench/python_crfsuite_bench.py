#!/usr/bin/env python3
"""python-crfsuite against explica.pycrfsuite on CoNLL-2000 (issue 35): the same script -- the
sklearn-crfsuite tutorial's features, c1 = c2 = 0.1, 100 iterations, all 8,936 training sentences
-- run on both, printing train and tag seconds, chunk F1 and token accuracy beside each other;
then each online algorithm (l2sgd, ap, pa, arow) with CRFsuite's defaults on both.

    PYTHONPATH=build/python /usr/bin/python3 tests/bench/python_crfsuite_bench.py --data DIR \
        [--pycrfsuite SRC --crfsuite SRC --liblbfgs SRC] [--algorithms lbfgs,l2sgd,ap,pa,arow]
        [--seeds N] [--explica-only]

--seeds N also trains explica's online algorithms with shuffle_seed 1 .. N-1 (the pair above
uses explica's default, 0) and prints the F1 of each and their mean and sd: python-crfsuite's
order is CRFsuite's rand() sequence, one fixed sample, so a gap of a few tenths on one explica
order says little until the spread over orders is known.  --explica-only skips python-crfsuite
(for the seed spread alone).  With python-crfsuite, each further order of it is the C library's
srand(1 + seed) before its training (CRFsuite shuffles with rand()).

DIR holds CoNLL-2000's train.txt and test.txt.  python-crfsuite is imported when installed;
else it is built from source (cython3, the C compiler) into a folder under /tmp from the three
source trees given (python-crfsuite, and its submodules crfsuite and liblbfgs; a bare git
repository is read at HEAD with `git archive`).  Run it once, with nice; never in the tests.
"""
import argparse
import ctypes
import importlib
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time
import types

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))
import crf_data  # noqa: E402  (the tutorial's features and conlleval's chunk F1)


def export(source, target):
    source = pathlib.Path(source)
    target.mkdir(parents=True, exist_ok=True)
    if (source / "HEAD").exists() and not (source / ".git").exists():  # a bare repository
        archive = subprocess.run(["git", "--git-dir", str(source), "archive", "HEAD"], check=True, capture_output=True)
        subprocess.run(["tar", "-x", "-C", str(target)], input=archive.stdout, check=True)
    else:
        shutil.copytree(source, target, dirs_exist_ok=True)


def python_crfsuite(args):
    try:
        return importlib.import_module("pycrfsuite"), "installed"
    except ImportError:
        pass
    if not (args.pycrfsuite and args.crfsuite and args.liblbfgs):
        sys.exit("python-crfsuite is not installed: give --pycrfsuite, --crfsuite and --liblbfgs source trees")
    build = pathlib.Path(args.build_dir or tempfile.mkdtemp(prefix="pycrfsuite-build-"))
    if not list(build.glob("pycrfsuite/_pycrfsuite*.so")):
        export(args.pycrfsuite, build)
        export(args.crfsuite, build / "crfsuite")
        export(args.liblbfgs, build / "liblbfgs")
        # Debian's Cython 0.29 defaults to Python 2 syntax; python-crfsuite's pyproject asks Cython 3.
        pyx = build / "pycrfsuite" / "_pycrfsuite.pyx"
        pyx.write_text("# cython: language_level=3\n" + pyx.read_text())
        print(f"building python-crfsuite in {build} ...", flush=True)
        subprocess.run([sys.executable, "setup.py", "build_ext", "--inplace"], cwd=build, check=True,
                       stdout=subprocess.DEVNULL)
    sys.path.insert(0, str(build))
    return importlib.import_module("pycrfsuite"), f"built from source in {build}"


def run(module, algorithm, params, X, y, X_test, y_test, model):
    trainer = module.Trainer(algorithm, verbose=False)
    for xseq, yseq in zip(X, y):
        trainer.append(xseq, yseq)
    trainer.set_params(params)
    start = time.perf_counter()
    trainer.train(model)
    train_seconds = time.perf_counter() - start
    iterations = len(trainer.logparser.iterations)
    tagger = module.Tagger()
    tagger.open(model)
    start = time.perf_counter()
    predicted = [tagger.tag(xseq) for xseq in X_test]
    tag_seconds = time.perf_counter() - start
    tokens = sum(len(s) for s in y_test)
    correct = sum(a == b for g, p in zip(y_test, predicted) for a, b in zip(g, p))
    return {"train": train_seconds, "tag": tag_seconds, "iterations": iterations,
            "f1": 100 * crf_data.chunk_f1(y_test, predicted), "accuracy": 100 * correct / tokens,
            "size": os.path.getsize(model)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", required=True)
    parser.add_argument("--pycrfsuite")
    parser.add_argument("--crfsuite")
    parser.add_argument("--liblbfgs")
    parser.add_argument("--build-dir")
    parser.add_argument("--algorithms", default="lbfgs,l2sgd,ap,pa,arow")
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--explica-only", action="store_true")
    args = parser.parse_args()
    crf_data.SAMPLE = pathlib.Path(args.data)
    train, test = crf_data.read_sentences("train.txt"), crf_data.read_sentences("test.txt")
    X, y = [crf_data.sent2features(s) for s in train], [crf_data.sent2labels(s) for s in train]
    X_test, y_test = [crf_data.sent2features(s) for s in test], [crf_data.sent2labels(s) for s in test]
    reference, how = (None, "skipped (--explica-only)") if args.explica_only else python_crfsuite(args)
    import explica.pycrfsuite as ours
    print(f"python-crfsuite: {how}; data: {len(X)} training sentences, {len(X_test)} test sentences")
    params = {"lbfgs": {"c1": 0.1, "c2": 0.1, "max_iterations": 100}}
    print(f"{'algorithm':<10} {'tool':<16} {'iterations':>10} {'train s':>8} {'tag s':>6} {'chunk F1':>8} "
          f"{'token acc':>9} {'model MB':>8}  ratio")
    with tempfile.TemporaryDirectory() as tmp:
        for algorithm in args.algorithms.split(","):
            p = params.get(algorithm, {})
            b = run(ours, algorithm, p, X, y, X_test, y_test, os.path.join(tmp, "ours"))
            if reference is not None:
                a = run(reference, algorithm, p, X, y, X_test, y_test, os.path.join(tmp, "ref"))
                rows = (("python-crfsuite", a), ("explica", b))
            else:
                a, rows = None, (("explica", b),)
            for tool, r in rows:
                print(f"{algorithm:<10} {tool:<16} {r['iterations']:>10} {r['train']:>8.1f} {r['tag']:>6.2f} "
                      f"{r['f1']:>8.2f} {r['accuracy']:>9.2f} {r['size'] / 1e6:>8.1f}", end="")
                print(f"  {b['train'] / a['train']:.2f}x train, F1 {b['f1'] - a['f1']:+.2f}" if tool == "explica" and a else "")
            if algorithm != "lbfgs" and args.seeds > 1:
                # explica.pycrfsuite's Trainer lists only python-crfsuite's parameters; the same
                # class with explica's own (shuffle_seed) let through, the rest unchanged.
                seeded = types.SimpleNamespace(Trainer=type("SeededTrainer", (ours.Trainer,), {"_all_parameters": True}),
                                               Tagger=ours.Tagger)
                f1s, ref_f1s = [b["f1"]], ([a["f1"]] if a else [])
                libc = ctypes.CDLL(None)
                for seed in range(1, args.seeds):
                    r = run(seeded, algorithm, dict(p, shuffle_seed=seed), X, y, X_test, y_test, os.path.join(tmp, "ours"))
                    f1s.append(r["f1"])
                    print(f"{algorithm:<10} {'explica seed ' + str(seed):<16} {r['iterations']:>10} {r['train']:>8.1f} "
                          f"{r['tag']:>6.2f} {r['f1']:>8.2f} {r['accuracy']:>9.2f}")
                    if a:
                        # CRFsuite shuffles with the C library's rand(): another order is srand(1 + seed)
                        # (rand()'s state is the process's, so the pair above depends on what ran before).
                        libc.srand(1 + seed)
                        r = run(reference, algorithm, p, X, y, X_test, y_test, os.path.join(tmp, "ref"))
                        ref_f1s.append(r["f1"])
                        print(f"{algorithm:<10} {'crfsuite srand ' + str(1 + seed):<16} {r['iterations']:>10} "
                              f"{r['train']:>8.1f} {r['tag']:>6.2f} {r['f1']:>8.2f} {r['accuracy']:>9.2f}")
                for tool, values in (("explica", f1s), ("python-crfsuite", ref_f1s)):
                    if len(values) < 2:
                        continue
                    mean = sum(values) / len(values)
                    sd = (sum((f - mean) ** 2 for f in values) / (len(values) - 1)) ** 0.5
                    print(f"{algorithm:<10} {tool} over {len(values)} orders: F1 {mean:.2f} ± {sd:.2f} "
                          f"({min(values):.2f} .. {max(values):.2f})")
                if len(ref_f1s) > 1:
                    print(f"{algorithm:<10} mean F1 explica - python-crfsuite: "
                          f"{sum(f1s) / len(f1s) - sum(ref_f1s) / len(ref_f1s):+.2f}")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
