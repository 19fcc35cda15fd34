"""The worker processes behind the package (tools/python/wire.h is the wire format).

Every call of the package is a request to a worker process, alvinn-py-worker, which runs
the same C++ code as the command line: one worker per Env (libsumo allows one simulation
per process) and one shared worker for files, models and training.
"""

import json
import os
import threading

import numpy as np

from . import _alvinn


class Error(RuntimeError):
    """Bad input or environment, with the command line's message (the file and the problem)."""


def worker_executable():
    """The worker's path: $ALVINN_PY_WORKER, else the one built next to this package."""
    return os.environ.get("ALVINN_PY_WORKER") or os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "alvinn-py-worker")


def encode_arrays(arrays):
    """(descriptor, payload) for a dict of numpy arrays, each made C-contiguous."""
    descriptor, parts, offset = {}, [], 0
    for name, a in arrays.items():
        a = np.ascontiguousarray(a)
        descriptor[name] = {"offset": offset, "dtype": str(a.dtype), "shape": list(a.shape)}
        b = a.tobytes()
        parts.append(b)
        offset += len(b)
    return descriptor, b"".join(parts)


def decode_arrays(header, payload):
    """The arrays a reply's header describes, as writable numpy arrays."""
    out = {}
    if not header.get("arrays"):
        return out
    buf = bytearray(payload)
    for a in header["arrays"]:
        shape = tuple(a["shape"])
        count = int(np.prod(shape)) if shape else 1
        out[a["name"]] = np.frombuffer(buf, dtype=np.dtype(a["dtype"]), count=count,
                                       offset=a["offset"]).reshape(shape)
    return out


class Worker:
    """One worker process; requests go one at a time (send, then receive its reply)."""

    def __init__(self):
        path = worker_executable()
        if not os.access(path, os.X_OK):
            raise Error(f"{path}: the alvinn worker executable is missing (build the project, "
                        "or set ALVINN_PY_WORKER)")
        self._w = _alvinn.Worker(path)

    def send(self, cmd, arrays=None, **fields):
        fields["cmd"] = cmd
        payload = b""
        if arrays:
            fields["arrays"], payload = encode_arrays(arrays)
        pid = self._w.pid
        try:
            self._w.send(json.dumps(fields), payload)
        except RuntimeError as e:
            raise Error(f"alvinn worker (PID {pid}): {e}") from None

    def receive(self):
        """(header, arrays) of the reply; raises Error with the worker's message."""
        pid = self._w.pid
        try:
            text, payload = self._w.receive()
        except RuntimeError as e:
            raise Error(f"alvinn worker (PID {pid}): {e}") from None
        header = json.loads(text)
        if "error" in header:
            raise Error(header["error"])
        return header, decode_arrays(header, payload)

    def request(self, cmd, arrays=None, **fields):
        self.send(cmd, arrays, **fields)
        return self.receive()

    def close(self):
        if self._w is not None:
            try:
                self._w.send(json.dumps({"cmd": "close"}), b"")
            except RuntimeError:
                pass
            self._w.close()
            self._w = None

    @property
    def pid(self):
        return self._w.pid if self._w is not None else -1


_shared = None
_shared_lock = threading.Lock()


def shared_request(cmd, arrays=None, **fields):
    """A request to the shared worker (files, models, training), started on first use."""
    global _shared
    with _shared_lock:
        if _shared is None or _shared.pid < 0:
            _shared = Worker()
        return _shared.request(cmd, arrays, **fields)
