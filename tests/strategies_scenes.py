"""Hypothesis strategies for scenes and poses."""

import math

from hypothesis import strategies as st

from host.scenes import Pose

seeds = st.integers(min_value=0, max_value=2**31 - 1)
poses = st.builds(Pose, st.floats(-100, 100), st.floats(-100, 100),
                  st.floats(-math.pi, math.pi), st.floats(0.3, 3.0))
