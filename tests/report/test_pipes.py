"""The helper pipes' messages: arrays travel as raw buffers and come back equal; a cut stream is an EOFError."""

from __future__ import annotations

import io
import os
import threading

import numpy as np
import pytest

from vfcc.report._pipes import pack, receive, send


def test_messages_with_arrays_round_trip_through_a_pipe() -> None:
    rng = np.random.default_rng(3)
    big = rng.standard_normal((700, 300)).astype(np.float32)  # > the pipe's buffer: needs a reader thread
    message = {"c": big, "f": np.asfortranarray(rng.standard_normal((5, 4))), "strided": big[::3, ::2],
               "text": np.array(["ok", ""], dtype=object), "path": ("x.nc", 3)}  # fmt: skip
    read_end, write_end = os.pipe()
    with os.fdopen(read_end, "rb") as reader, os.fdopen(write_end, "wb") as writer:
        got: list[object] = []
        thread = threading.Thread(target=lambda: got.extend([receive(reader), receive(reader)]))
        thread.start()
        send(writer, message)
        send(writer, "second")
        writer.flush()
        thread.join(timeout=60)
    back, second = got
    assert second == "second" and isinstance(back, dict)
    for key in ("c", "f", "strided"):
        np.testing.assert_array_equal(back[key], message[key], strict=True)
    assert list(back["text"]) == ["ok", ""] and back["path"] == ("x.nc", 3)
    assert len(pack(message)) == 2 + 2  # header, pickle and the two contiguous arrays out of band


def test_a_stream_that_ends_inside_a_message_is_an_eof_error() -> None:
    whole = b"".join(bytes(f) for f in pack({"a": np.arange(10.0)}))
    with pytest.raises(EOFError, match="inside a message"):
        receive(io.BufferedReader(io.BytesIO(whole[:-3])))  # type: ignore[arg-type]
    with pytest.raises(EOFError, match=r"the stream ended$"):
        receive(io.BufferedReader(io.BytesIO(b"")))  # type: ignore[arg-type]
    assert receive(io.BufferedReader(io.BytesIO(whole)))["a"][-1] == 9.0  # type: ignore[arg-type]
