#!/usr/bin/env python3
"""Writes a small TouchAffect study file with h5py, as a researcher would from their own data
(the recipe of docs/formats.md, "Writing a study with h5py"). h5py stores Python strings as
variable-length UTF-8 strings on the global heap by default; tests/test_study_h5.cpp reads the
result (study_h5py.h5, committed beside this script) to keep that use case working.

    /usr/bin/python3 tests/data/h5py/write_study.py tests/data/h5py/study_h5py.h5

(Debian: apt-get install python3-h5py.)
"""
import sys

import h5py
import numpy as np

out = sys.argv[1] if len(sys.argv) > 1 else "study_h5py.h5"
text = h5py.string_dtype()  # variable-length UTF-8, h5py's default for str

emotions = [("distressed", "e1", -1, 1), ("aroused", "e2", 0, 1), ("excited", "e3", 1, 1),
            ("miserable", "e4", -1, 0), ("neutral", "e5", 0, 0), ("pleased", "e6", 1, 0),
            ("depressed", "e7", -1, -1), ("sleepy", "e8", 0, -1), ("relaxed", "e9", 1, -1)]
gestures = ["STROKE", "PAT", "SQUEEZE"]
participants = ["P01", "P02"]
# (id, participant, emotion, gesture, samples, cover)
trials = [("P01-01", 0, 8, 0, 50, "fur"), ("P01-02", 0, 0, 1, 60, ""),
          ("P02-01", 1, 2, 2, 40, "bare"), ("P02-02", 1, 8, 0, 55, "fur")]
channels = ["head", "back", "tail"]

with h5py.File(out, "w") as f:
    f.attrs["format"] = "touchaffect-study"
    f.attrs["version"] = np.int32(1)
    f.attrs["name"] = "written by h5py"
    f.attrs["description"] = "tests/data/h5py/write_study.py"
    f.attrs["nominal_sample_rate"] = 50.0

    layout = f.create_group("layout")
    layout["channel_names"] = np.array(channels, dtype=text)
    layout["regions"] = np.array(["head", "back", "tail"], dtype=text)
    layout["positions"] = np.array([[0, 0.12, 0.05], [0, 0, 0.08], [0, -0.1, 0.03]], np.float32)
    layout.attrs["has_accelerometer"] = np.int32(1)
    layout.attrs["grid_rows"] = np.int32(0)
    layout.attrs["grid_cols"] = np.int32(0)
    layout.attrs["pressure_full_scale"] = np.float32(1023)

    em = f.create_group("vocab/emotions")
    em["names"] = np.array([e[0] for e in emotions], dtype=text)
    em["codes"] = np.array([e[1] for e in emotions], dtype=text)
    em["valence"] = np.array([e[2] for e in emotions], np.int32)
    em["arousal"] = np.array([e[3] for e in emotions], np.int32)
    em.attrs["on_affect_grid"] = np.int32(1)
    f["vocab/gestures"] = np.array(gestures, dtype=text)
    f["participants"] = np.array(participants, dtype=text)

    lengths = np.array([t[4] for t in trials], np.int64)
    offsets = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    rows = int(lengths.sum())
    # Deterministic, integer-valued ADC-like readings: row r, channel c -> (r * 7 + c * 50) % 1024.
    r = np.arange(rows)[:, None]
    c = np.arange(len(channels))[None, :]
    t = f.create_group("trials")
    t["pressure"] = ((r * 7 + c * 50) % 1024).astype(np.float32)
    t["accel"] = (np.sin(np.arange(rows * 3).reshape(rows, 3) * 0.1) * 0.5).astype(np.float32)
    t["offset"], t["length"] = offsets, lengths
    t["participant"] = np.array([x[1] for x in trials], np.int32)
    t["emotion"] = np.array([x[2] for x in trials], np.int32)
    t["gesture"] = np.array([x[3] for x in trials], np.int32)
    t["sample_rate"] = np.full(len(trials), 50.0)
    t["id"] = np.array([x[0] for x in trials], dtype=text)
    t["condition_names"] = np.array(["cover"], dtype=text)
    t["condition_values"] = np.array([[x[5]] for x in trials], dtype=text)
    t["condition_present"] = np.array([[1 if x[5] else 0] for x in trials], np.uint8)
print("wrote", out)
