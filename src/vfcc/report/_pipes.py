"""Length-prefixed pickled messages over the pipes of a helper process (``python -m vfcc.report.…``).

A message is a header (three 8-byte little-endian numbers: the pickle's length, the number of out-of-band
buffers, then each buffer's length), the pickle (protocol 5) and the raw buffers: the data of contiguous
numpy arrays travels as it is, without a pickled copy on either side (the receiver's arrays are backed by
the bytes it read).
"""

from __future__ import annotations

import contextlib
import pickle
import subprocess
from collections.abc import Sequence
from typing import IO, Any

from vfcc.errors import HelperProcessError

#: Bytes of one number of a message's header.
_WORD = 8
#: Seconds a helper whose pipe closed is given to end, for its exit status in the error (it is dying).
EXIT_WAIT = 5.0


def pack(obj: object) -> list[bytes | memoryview]:
    """The frames of one message holding ``obj`` (header, pickle, raw buffers; no copy of array data)."""
    buffers: list[pickle.PickleBuffer] = []
    data = pickle.dumps(obj, protocol=5, buffer_callback=buffers.append)
    raws = [b.raw() for b in buffers]
    sizes = [len(data), len(raws), *(r.nbytes for r in raws)]
    return [b"".join(n.to_bytes(_WORD, "little") for n in sizes), data, *raws]


def write(stream: IO[bytes], frames: Sequence[bytes | memoryview]) -> None:
    """Write the frames of a message (:func:`pack`) and flush."""
    for frame in frames:
        stream.write(frame)
    stream.flush()


def send(stream: IO[bytes], obj: object) -> None:
    """Write ``obj`` as one message (:func:`pack`) and flush."""
    write(stream, pack(obj))


def _read_exactly(stream: IO[bytes], size: int) -> bytearray:
    """``size`` bytes of ``stream``; EOFError when it ends before."""
    out = bytearray(size)
    view, got = memoryview(out), 0
    while got < size:
        n = stream.readinto(view[got:])  # type: ignore[attr-defined]
        if not n:
            raise EOFError("the stream ended inside a message")
        got += n
    return out


def receive(stream: IO[bytes]) -> Any:
    """The next message :func:`send` wrote; EOFError when the stream ends (inside a message too)."""
    head = stream.read(2 * _WORD)
    if not head:
        raise EOFError("the stream ended")
    if len(head) < 2 * _WORD:
        raise EOFError("the stream ended inside a message")
    size, count = int.from_bytes(head[:_WORD], "little"), int.from_bytes(head[_WORD:], "little")
    lengths = _read_exactly(stream, count * _WORD)
    data = _read_exactly(stream, size)
    sizes = [int.from_bytes(lengths[i * _WORD:(i + 1) * _WORD], "little") for i in range(count)]
    return pickle.loads(data, buffers=[_read_exactly(stream, n) for n in sizes])


def stopped(helper: subprocess.Popen[bytes], task: str) -> HelperProcessError:
    """The error of ``helper``, whose pipe closed while it was doing ``task`` (it ended: killed, out of
    memory, crashed), with its exit status once it has ended (waiting at most :data:`EXIT_WAIT` s)."""
    with contextlib.suppress(subprocess.TimeoutExpired):
        helper.wait(EXIT_WAIT)
    return HelperProcessError(task, helper.pid, helper.returncode)


def close(helper: subprocess.Popen[bytes]) -> None:
    """Close the pipes of ``helper`` and wait for it to end (a helper that was killed has nothing to flush)."""
    if helper.stdin is not None:
        with contextlib.suppress(OSError):
            helper.stdin.close()
    helper.wait()
    if helper.stdout is not None:
        helper.stdout.close()
