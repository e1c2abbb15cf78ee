"""Hypothesis strategies for the classifier system's next steps (temporal rules, monitor,
poster screen)."""

from hypothesis import strategies as st

from host.classifiers.messages import message_from_fields

#: One message with small field values (any theta), as Pebble_Pond would post it.
small_messages = st.builds(
    message_from_fields, st.integers(0, 20), st.integers(0, 15), st.integers(0, 15),
    st.integers(0, 127), st.integers(0, 127), st.integers(0, 15), st.integers(0, 179),
    st.just(0))
#: An image's message stream (arrival order is the list order).
message_streams = st.lists(small_messages, min_size=0, max_size=8)
#: A form specifying the theta field only: one of a few angles.
thetas = st.sampled_from([0, 45, 90, 135])
