"""The small CoNLL-2000 sample (datasets/conll2000-sample) with the sklearn-crfsuite tutorial's
features, for the python-crfsuite and sklearn-crfsuite drop-in tests."""
import pathlib

SAMPLE = pathlib.Path(__file__).resolve().parents[2] / "datasets" / "conll2000-sample"


def read_sentences(name):
    sentences, current = [], []
    for line in (SAMPLE / name).read_text().splitlines():
        if not line.strip():
            if current:
                sentences.append(current)
                current = []
            continue
        current.append(tuple(line.split()))
    if current:
        sentences.append(current)
    return sentences


def word2features(sent, i):
    """The tutorial's features: the word's shape and suffixes, its POS tag, and its neighbours'."""
    word, postag = sent[i][0], sent[i][1]
    features = {
        "bias": 1.0,
        "word.lower()": word.lower(),
        "word[-3:]": word[-3:],
        "word[-2:]": word[-2:],
        "word.isupper()": word.isupper(),
        "word.istitle()": word.istitle(),
        "word.isdigit()": word.isdigit(),
        "postag": postag,
        "postag[:2]": postag[:2],
    }
    if i > 0:
        w1, p1 = sent[i - 1][0], sent[i - 1][1]
        features.update({"-1:word.lower()": w1.lower(), "-1:word.istitle()": w1.istitle(),
                         "-1:word.isupper()": w1.isupper(), "-1:postag": p1, "-1:postag[:2]": p1[:2]})
    else:
        features["BOS"] = True
    if i < len(sent) - 1:
        w1, p1 = sent[i + 1][0], sent[i + 1][1]
        features.update({"+1:word.lower()": w1.lower(), "+1:word.istitle()": w1.istitle(),
                         "+1:word.isupper()": w1.isupper(), "+1:postag": p1, "+1:postag[:2]": p1[:2]})
    else:
        features["EOS"] = True
    return features


def sent2features(sent):
    return [word2features(sent, i) for i in range(len(sent))]


def sent2labels(sent):
    return [label for _, _, label in sent]


def chunks(labels):
    """conlleval's chunks: (type, first, last) of each B-/I- run."""
    out, start, kind = set(), None, None
    for i, label in enumerate(list(labels) + ["O"]):
        tag, _, t = label.partition("-")
        if start is not None and (tag != "I" or t != kind):
            out.add((kind, start, i - 1))
            start = None
        if tag == "B" or (tag == "I" and start is None):
            start, kind = i, t
    return out


def chunk_f1(gold, predicted):
    correct = found = expected = 0
    for g, p in zip(gold, predicted):
        cg, cp = chunks(g), chunks(p)
        correct += len(cg & cp)
        found += len(cp)
        expected += len(cg)
    precision = correct / found if found else 0.0
    recall = correct / expected if expected else 0.0
    return 2 * precision * recall / (precision + recall) if precision + recall else 0.0


TRAIN = read_sentences("train.txt")
TEST = read_sentences("test.txt")
X_TRAIN = [sent2features(s) for s in TRAIN]
Y_TRAIN = [sent2labels(s) for s in TRAIN]
X_TEST = [sent2features(s) for s in TEST]
Y_TEST = [sent2labels(s) for s in TEST]
