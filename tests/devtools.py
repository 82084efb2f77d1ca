"""Headless Chromium driven over its DevTools protocol: open a page, wait until a JavaScript
condition holds, then take a screenshot.

Chromium's own ``--screenshot`` flag takes its picture at a moment of its choosing (about 3 s
after the load in Debian's Chromium 156), which on a slow machine comes before Meshcat's live
page has replayed the whole scene. Here the test says what it waits for.
"""

import base64
import json
import os
import re
import signal
import subprocess
import tempfile
import time
import urllib.request

from tornado.ioloop import IOLoop
from tornado.websocket import websocket_connect


class BrowserError(RuntimeError):
    pass


def screenshot_when(browser, flags, url, ready_js, path, timeout=60.0, size=(800, 600)):
    """Open ``url``, poll ``ready_js`` (a JavaScript expression) until it is true, let two frames
    draw, and write a PNG of the page to ``path``. Raises BrowserError if ``ready_js`` is still
    false after ``timeout`` seconds, with the page's last value of it."""
    with tempfile.TemporaryDirectory(prefix="chromium-", ignore_cleanup_errors=True) as profile:
        cmd = [browser, *flags, f"--user-data-dir={profile}", "--remote-debugging-port=0",
               f"--window-size={size[0]},{size[1]}", "about:blank"]
        # its own process group, so that its renderer and GPU processes go with it
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                                start_new_session=True)
        try:
            port = _devtools_port(proc, timeout=30.0)
            page = _page_socket(port)
            IOLoop(make_current=False).run_sync(lambda: _capture(page, url, ready_js, path, timeout, size),
                                                timeout=timeout + 30.0)
        finally:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def _devtools_port(proc, timeout):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        match = re.search(r"DevTools listening on ws://[^:]+:(\d+)/", line)
        if match:
            return int(match.group(1))
        if not line and proc.poll() is not None:
            break
    raise BrowserError("chromium did not open its DevTools port")


def _page_socket(port):
    with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as reply:
        targets = json.load(reply)
    pages = [t for t in targets if t.get("type") == "page"]
    if not pages:
        raise BrowserError(f"chromium has no page target: {targets}")
    return pages[0]["webSocketDebuggerUrl"]


async def _capture(page, url, ready_js, path, timeout, size):
    socket = await websocket_connect(page, max_message_size=64 * 2**20)
    ids = iter(range(1, 10**6))

    async def call(method, **params):
        n = next(ids)
        socket.write_message(json.dumps({"id": n, "method": method, "params": params}))
        while True:
            message = await socket.read_message()
            if message is None:
                raise BrowserError(f"chromium closed the DevTools connection during {method}")
            reply = json.loads(message)
            if reply.get("id") == n:
                if "error" in reply:
                    raise BrowserError(f"{method}: {reply['error']}")
                return reply["result"]

    async def evaluate(expression):
        result = await call("Runtime.evaluate", expression=expression, awaitPromise=True, returnByValue=True)
        return result["result"].get("value")

    try:
        await call("Emulation.setDeviceMetricsOverride", width=size[0], height=size[1], deviceScaleFactor=1, mobile=False)
        await call("Page.navigate", url=url)
        deadline = time.monotonic() + timeout
        value = None
        while time.monotonic() < deadline:
            value = await evaluate(f"(function () {{ try {{ return !!({ready_js}); }} catch (e) {{ return false; }} }})()")
            if value:
                break
            await evaluate("new Promise(function (done) { setTimeout(done, 200); })")
        else:
            raise BrowserError(f"after {timeout:.0f} s the page still has not: {ready_js}")
        await evaluate("new Promise(function (done) { requestAnimationFrame(function () { requestAnimationFrame(done); }); })")
        shot = await call("Page.captureScreenshot", format="png")
        with open(path, "wb") as f:
            f.write(base64.b64decode(shot["data"]))
    finally:
        socket.close()
