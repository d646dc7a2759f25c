#!/usr/bin/env python3
"""Regenerates the small example study in this folder (deterministic).

2 participants x 4 trials, 4 pressure channels + a 3-axis accelerometer at 50 Hz, a layout and a
complete survey (2 participants x 9 emotions x 30 gestures). The signals are toy signals: a touch
of the named gesture's rough shape, not real recordings. Used by the tests and the README.
"""
import math
import os
import random

here = os.path.dirname(os.path.abspath(__file__))
rng = random.Random(7)
rate = 50.0
channels = ["head", "back_left", "back_right", "belly"]
trials = [
    # id, participant, emotion, gesture, seconds, session
    ("P01-01", "P01", "relaxed", "STROKE", 3.0, "1"),
    ("P01-02", "P01", "e1", "SQUEEZE", 2.0, "1"),
    ("P01-03", "P01", "pleased", "PAT", 2.5, "2"),
    ("P01-04", "P01", "sleepy", "hold", 3.5, "2"),
    ("P02-01", "P02", "excited", "TICKLE", 2.0, "1"),
    ("P02-02", "P02", "Distressed", "POKE", 1.5, "1"),
    ("P02-03", "P02", "e9", "Finger Idly", 3.0, "1"),
    ("P02-04", "P02", "neutral", "RUB", 2.5, "2"),
]
gesture_freq = {"STROKE": 0.8, "SQUEEZE": 0.5, "PAT": 3.0, "HOLD": 0.1, "TICKLE": 6.0, "POKE": 2.0,
                "FINGER IDLY": 1.5, "RUB": 2.5}

with open(os.path.join(here, "manifest.csv"), "w", newline="") as m:
    m.write("trial_id,participant,emotion,gesture,file,session\n")
    for tid, p, emo, gest, secs, session in trials:
        rel = f"trials/{tid}.csv"
        m.write(f"{tid},{p},{emo},\"{gest}\",{rel},{session}\n")
        f = gesture_freq[gest.upper()]
        main = rng.randrange(len(channels))
        n = int(secs * rate)
        with open(os.path.join(here, rel), "w", newline="") as t:
            t.write("time," + ",".join(channels) + ",acc_x,acc_y,acc_z\n")
            for i in range(n):
                s = i / rate
                env = math.sin(math.pi * i / (n - 1))
                row = [f"{s:.2f}"]
                for c in range(len(channels)):
                    amp = 700 if c == main else 120
                    v = amp * env * (0.6 + 0.4 * math.sin(2 * math.pi * f * s)) + rng.uniform(0, 8)
                    row.append(str(int(min(1023, v))))
                for axis in range(3):
                    g = (1.0 if axis == 2 else 0.0) + 0.05 * env * math.sin(2 * math.pi * f * s + axis)
                    row.append(f"{g + rng.gauss(0, 0.005):.4f}")
                t.write(",".join(row) + "\n")

with open(os.path.join(here, "layout.csv"), "w", newline="") as l:
    l.write("channel,region,x,y,z\n")
    l.write("head,head,0.00,0.12,0.05\n")
    l.write("back_left,back,-0.05,0.00,0.08\n")
    l.write("back_right,back,0.05,0.00,0.08\n")
    l.write("belly,belly,0.00,0.02,-0.04\n")

emotions = ["distressed", "aroused", "excited", "miserable", "neutral", "pleased", "depressed",
            "sleepy", "relaxed"]
gestures = ["CONTACT", "CRADLE", "FINGER IDLY", "GRAB", "HOLD", "HUG", "KISS", "LIFT", "MESSAGE",
            "NUZZLE", "PAT", "PICK", "POKE", "PRESS", "PULL", "PUSH", "ROCK", "RUB", "SCRATCH",
            "SQUEEZE", "STROKE", "SWING", "TAP", "TICKLE", "TOSS", "TREMBLE",
            "CONSTRAIN", "PINCH", "SHAKE", "SLAP"]
with open(os.path.join(here, "survey.csv"), "w", newline="") as s:
    s.write("participant,emotion,gesture,rating\n")
    for p in ("P01", "P02"):
        for e in emotions:
            for g in gestures:
                s.write(f"{p},{e},{g},{rng.randint(1, 5)}\n")
