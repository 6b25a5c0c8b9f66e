"""The seed paper's examples A, B, C in joint form (docs/method.md, "Paper values to reproduce").

Joint-form values reproduce the paper's bounds to 0.1° and its coordinates to 0.01 m (docs/method.md);
C's final attitude is the exact extreme f1(1)·45°, computed from the α's of (A.2).
"""

from __future__ import annotations

import math

from solver import JointConfig, System

r = math.radians
TABLE1 = System.table1()
K = TABLE1.coefficients

A_START = JointConfig(r(-50.0), r(30.0), r(60.0))
A_GOAL = JointConfig(r(0.0), r(-60.0), r(30.0))
B_START = JointConfig(r(0.0), r(50.0), r(40.0))
B_GOAL = JointConfig(r(0.0), r(80.0), r(-90.0))
C_START = JointConfig(0.0, 0.0, 0.0)
C_THETA0_FIN = -(K.alpha1 + K.alpha2 + 2.0 * K.alpha3) / K.alpha0 * r(45.0)
C_GOAL = JointConfig(C_THETA0_FIN, r(45.0), r(45.0))

#: The paper's hand-picked b4 for each example (section 4).
PAPER_B4 = {"A": -15.0, "B": 10.0, "C": 0.0}
CASES = {"A": (A_START, A_GOAL), "B": (B_START, B_GOAL), "C": (C_START, C_GOAL)}
