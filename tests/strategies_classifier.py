"""Hypothesis strategies for the classifier system's tests."""

from hypothesis import strategies as st

from host.classifiers.messages import MESSAGE_LENGTH

#: A 42-bit message string.
messages = st.text(alphabet="01", min_size=MESSAGE_LENGTH, max_size=MESSAGE_LENGTH)
#: A classifier string: 41 positions over 0 1 # and a class.
classifiers = st.builds(lambda c, k: c + k,
                        st.text(alphabet="01#", min_size=MESSAGE_LENGTH - 1,
                                max_size=MESSAGE_LENGTH - 1),
                        st.sampled_from("01"))
#: Values that are not integers (for count fields).
not_integers = st.one_of(st.floats(allow_nan=True).filter(lambda v: v != int(v)
                                                           if v == v and abs(v) < 1e18
                                                           else True),
                         st.text(max_size=3), st.booleans(), st.none())
