"""The viewer's sender, a subprocess: ``python -m wbc.meshcat_sender MESHCAT_ZMQ_URL PAIR_URL``.

meshcat-python sends one zmq message per scene node and waits for each reply,
about 38 per frame; in a thread of the control process that traffic holds the
GIL the control loop needs (py-spy: 16 % of the samples of an 80 N run). This
process does it instead. It is a plain subprocess (not ``multiprocessing``, whose
"spawn" re-imports the user's script) joined to the viewer by a zmq PAIR
socket: the viewer sends a frame as [JSON node paths, float64 4 x 4 matrices]
without waiting (a frame is dropped while the previous one is still queued),
and this process answers ``ready`` once connected and ``sent N FIRST LAST``
after each frame, for the viewer's frame rate.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import sys
import time

import numpy as np

SEND_TOLERANCE = 1e-5  # m (and rotation-matrix entries): smaller changes of a node are not sent


def serve(meshcat_url: str, pair_url: str) -> None:
    import meshcat
    import zmq

    pair = zmq.Context.instance().socket(zmq.PAIR)
    pair.setsockopt(zmq.LINGER, 1000)
    pair.connect(pair_url)
    with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL
        vis = meshcat.Visualizer(zmq_url=meshcat_url)
    pair.send(b"ready")
    parent = os.getppid()
    sent: dict[str, np.ndarray] = {}  # what the server holds: unchanged nodes (feet, hidden arrows) are skipped
    count, first = 0, 0.0
    while True:
        if not pair.poll(1000):
            if os.getppid() != parent:  # the viewer's process died without stopping us
                break
            continue
        parts = pair.recv_multipart()
        if parts[0] == b"stop":
            break
        paths = json.loads(parts[0])
        matrices = np.frombuffer(parts[1], dtype=np.float64).reshape(len(paths), 4, 4)
        for path, T in zip(paths, matrices):
            last = sent.get(path)
            if last is not None and np.allclose(T, last, rtol=0.0, atol=SEND_TOLERANCE):
                continue
            vis[path].set_transform(T)
            sent[path] = T
        now = time.perf_counter()
        first = now if count == 0 else first
        count += 1
        pair.send(f"sent {count} {first!r} {now!r}".encode())
    pair.send(b"stopped")
    pair.close()


if __name__ == "__main__":
    serve(sys.argv[1], sys.argv[2])
