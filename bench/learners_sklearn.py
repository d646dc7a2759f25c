#!/usr/bin/python3
"""Reference: scikit-learn's SVC / LogisticRegression / KNeighborsClassifier /
GradientBoostingClassifier and HistGradientBoostingClassifier on a features CSV (`touchaffect
features`), on the CSV's stored folds.

The SVM, logistic regression and kNN see features standardised inside each training fold
(StandardScaler in a Pipeline), as TouchAffect's learners do. Library defaults throughout (what
`touchaffect cv --no-tune` uses): SVC(C=1, gamma='scale', probability=True),
LogisticRegression(C=1, lbfgs, multinomial), KNeighborsClassifier(5), GradientBoostingClassifier
(100 rounds, depth 3, learning rate 0.1). XGBoost is compared with two references: the
GradientBoostingClassifier with those defaults (first-order steps on exact splits), and the
HistGradientBoostingClassifier set to XGBoost's algorithm as `cv --no-tune` runs it (second-order
steps on histogram splits of 255 bins, 100 rounds of depth 3 at 0.1, L2 of 1 on the leaf values,
leaves of any size, no early stopping). Prints one JSON line per learner and reference:
  {"impl": "sklearn", "learner", "reference", "label", "accuracy", "seconds"}
Usage: learners_sklearn.py CSV [--label emotion|gesture] [--learners svm logistic knn xgboost]
"""
import argparse
import json
import re
import time

import numpy as np
import pandas as pd
from sklearn.ensemble import GradientBoostingClassifier, HistGradientBoostingClassifier
from sklearn.linear_model import LogisticRegression
from sklearn.neighbors import KNeighborsClassifier
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

FEAT_RE = re.compile(r"^f[0-9]+$")


REFERENCES = {"svm": ["SVC"], "logistic": ["LogisticRegression"], "knn": ["KNeighborsClassifier"],
              "xgboost": ["GradientBoostingClassifier", "HistGradientBoostingClassifier"]}


def make(name, reference, seed):
    if name == "svm":
        return make_pipeline(StandardScaler(), SVC(probability=True, random_state=seed))
    if name == "logistic":
        return make_pipeline(StandardScaler(), LogisticRegression(max_iter=1000))
    if name == "knn":
        return make_pipeline(StandardScaler(), KNeighborsClassifier(5))
    if name == "xgboost" and reference == "HistGradientBoostingClassifier":
        return HistGradientBoostingClassifier(
            max_iter=100, learning_rate=0.1, max_depth=3, max_leaf_nodes=None,
            min_samples_leaf=1, l2_regularization=1.0, max_bins=255, early_stopping=False,
            random_state=seed)
    if name == "xgboost":
        return GradientBoostingClassifier(random_state=seed)
    raise SystemExit(f"unknown learner {name}")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("csv")
    p.add_argument("--label", default="emotion")
    p.add_argument("--learners", nargs="+", default=["svm", "logistic", "knn", "xgboost"])
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--references", nargs="+", default=None,
                   help="only these references (e.g. HistGradientBoostingClassifier)")
    a = p.parse_args()
    df = pd.read_csv(a.csv)
    feats = [c for c in df.columns if FEAT_RE.match(c)]
    X = df[feats].to_numpy(dtype=np.float64)
    y = df[a.label].to_numpy()
    fc = "fold" if a.label == "emotion" or "fold_" + a.label not in df.columns else "fold_" + a.label
    folds = df[fc].to_numpy()
    for name in a.learners:
        for reference in REFERENCES[name]:
            if a.references and reference not in a.references:
                continue
            t0 = time.perf_counter()
            pred = np.empty_like(y)
            for k in np.unique(folds):
                tr, te = folds != k, folds == k
                m = make(name, reference, a.seed).fit(X[tr], y[tr])
                # argmax of the probabilities, as TouchAffect decides (SVC.predict would use the
                # decision function, which can disagree with Platt's probabilities)
                proba = m.predict_proba(X[te])
                pred[te] = m.classes_[np.argmax(proba, axis=1)]
            print(json.dumps({"impl": "sklearn", "learner": name, "reference": reference,
                              "label": a.label, "accuracy": float(np.mean(pred == y)),
                              "seconds": time.perf_counter() - t0}), flush=True)


if __name__ == "__main__":
    main()
