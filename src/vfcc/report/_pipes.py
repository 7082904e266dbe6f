"""Length-prefixed pickled messages over the pipes of a helper process (``python -m vfcc.report.…``)."""

from __future__ import annotations

import contextlib
import pickle
import subprocess
from typing import IO, Any


def send(stream: IO[bytes], obj: object) -> None:
    """Write ``obj`` pickled, after its length (8 bytes, little-endian), and flush."""
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(len(data).to_bytes(8, "little") + data)
    stream.flush()


def receive(stream: IO[bytes]) -> Any:
    """The next message :func:`send` wrote; EOFError when the stream ends (inside a message too)."""
    head = stream.read(8)
    if len(head) < 8:
        raise EOFError("the stream ended")
    size = int.from_bytes(head, "little")
    data = stream.read(size)
    if len(data) < size:
        raise EOFError("the stream ended inside a message")
    return pickle.loads(data)


def close(helper: subprocess.Popen[bytes]) -> None:
    """Close the pipes of ``helper`` and wait for it to end (a helper that was killed has nothing to flush)."""
    if helper.stdin is not None:
        with contextlib.suppress(OSError):
            helper.stdin.close()
    helper.wait()
    if helper.stdout is not None:
        helper.stdout.close()
