"""The 42-bit Pebble_Pond message encoding."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from host.errors import UserError
from host.pebble_pond import FIELDS, MESSAGE_BITS, Message, decode, encode
from host.pebble_pond.report_examples import triangle_class_messages

messages = st.builds(Message, t=st.integers(0, 127), i=st.integers(0, 15),
                     j=st.integers(0, 15), x=st.integers(0, 127), y=st.integers(0, 127),
                     waves=st.integers(0, 15), theta=st.integers(0, 179))


def test_the_fields_are_the_seeds_widths_and_make_42_bits():
    assert [w for _, w in FIELDS] == [7, 4, 4, 7, 7, 4, 8, 1]
    assert MESSAGE_BITS == 42


@given(messages, st.integers(0, 1))
def test_decoding_an_encoded_message_gives_it_back(message, cls):
    bits = encode(message, cls)
    assert len(bits) == 42 and set(bits) <= {"0", "1"}
    assert decode(bits) == (message, cls)


def test_fields_are_most_significant_first_in_the_seeds_order():
    bits = encode(Message(t=1, i=2, j=3, x=4, y=5, waves=6, theta=7), 1)
    assert bits == ("0000001" "0010" "0011" "0000100" "0000101" "0110" "00000111" "1")


@pytest.mark.parametrize("field,value,width", [
    ("t", 128, 7), ("i", 16, 4), ("j", 16, 4), ("x", 128, 7), ("y", 200, 7),
    ("waves", 16, 4), ("theta", 256, 8), ("t", -1, 7)])
def test_a_value_that_does_not_fit_its_field_is_a_user_error_naming_the_field(field, value,
                                                                              width):
    kw = dict(t=1, i=0, j=1, x=0, y=0, waves=0, theta=0)
    kw[field] = value
    with pytest.raises(UserError, match=rf"field {field} = {value} does not fit its "
                                        rf"{width}-bit field \(0\.\.{(1 << width) - 1}\)"):
        encode(Message(**kw), 0)


def test_a_class_bit_other_than_0_or_1_is_a_user_error():
    with pytest.raises(UserError, match="field class = 2"):
        encode(Message(1, 0, 1, 0, 0, 0, 0), 2)


def test_saturation_clamps_overflowing_fields_to_their_range():
    bits = encode(Message(t=500, i=20, j=3, x=300, y=5, waves=99, theta=7), 1, saturate=True)
    assert decode(bits) == (Message(127, 15, 3, 127, 5, 15, 7), 1)


@pytest.mark.parametrize("bits", ["0" * 41, "0" * 43, "0" * 40 + "2" + "0", 42])
def test_decoding_a_malformed_string_is_a_user_error(bits):
    with pytest.raises(UserError, match="42 characters of 0 and 1"):
        decode(bits)


def test_the_seeds_order_1_triangle_messages_differ_only_in_fields_that_vary():
    got = dict(triangle_class_messages(order=1))
    assert len(got) == 6
    for name, bits in got.items():
        msg, cls = decode(bits)
        assert cls == int(name[5])
        assert msg.theta == (45 if cls else 135) and msg.waves == 0
