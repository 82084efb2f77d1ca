"""Headless Chromium driven over its DevTools protocol: open a page, wait until a JavaScript
condition holds, then take a screenshot.

Chromium's own ``--screenshot`` flag takes its picture at a moment of its choosing (about 3 s
after the load in Debian's Chromium 156), which on a slow machine comes before Meshcat's live
page has replayed the whole scene. Here the test says what it waits for.
"""

import asyncio
import base64
import contextlib
import json
import os
import signal
import subprocess
import tempfile
import time
import urllib.request

from tornado.websocket import websocket_connect


class BrowserError(RuntimeError):
    """Chromium did not start, the page did not load, or it never showed what the test waits for."""


def screenshot_when(browser, flags, url, ready_js, path, timeout=60.0, size=(800, 600)):
    """Open ``url``, poll ``ready_js`` (a JavaScript expression) until it is true, let two frames
    draw, and write a PNG of the page to ``path``. Raises BrowserError, with the end of Chromium's
    log, if Chromium does not start, the page does not load, or ``ready_js`` is still false after
    ``timeout`` seconds."""
    with tempfile.TemporaryDirectory(prefix="chromium-", ignore_cleanup_errors=True) as profile, \
            tempfile.TemporaryFile("w+") as log:
        cmd = [browser, *flags, f"--user-data-dir={profile}", "--remote-debugging-port=0", "about:blank"]
        # its own process group, so that its renderer and GPU processes go with it; its log in a
        # file, which (unlike a pipe nobody reads) never fills and stalls it
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=log, start_new_session=True)
        try:
            port = _devtools_port(proc, profile, timeout=30.0)
            page = _page_socket(port)
            asyncio.run(asyncio.wait_for(_capture(page, url, ready_js, path, timeout, size), timeout + 30.0))
        except (BrowserError, asyncio.TimeoutError) as exc:
            log.seek(0)
            tail = "\n".join(log.read().splitlines()[-15:])
            raise BrowserError(f"{exc or 'the DevTools session timed out'}\nchromium's log ends:\n{tail}") from exc
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def _devtools_port(proc, profile, timeout):
    """The port Chromium chose, from the ``DevToolsActivePort`` file it writes in its profile."""
    deadline = time.monotonic() + timeout
    active = os.path.join(profile, "DevToolsActivePort")
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise BrowserError(f"chromium exited with status {proc.returncode} before opening its DevTools port")
        with contextlib.suppress(OSError, ValueError, IndexError):
            with open(active) as f:
                return int(f.read().split()[0])
        time.sleep(0.05)
    raise BrowserError(f"chromium did not open its DevTools port within {timeout:.0f} s")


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
        navigation = await call("Page.navigate", url=url)
        if navigation.get("errorText"):
            raise BrowserError(f"{url} did not load: {navigation['errorText']}")
        deadline = time.monotonic() + timeout
        while True:
            if await evaluate(f"(function () {{ try {{ return !!({ready_js}); }} catch (e) {{ return false; }} }})()"):
                break
            if time.monotonic() > deadline:
                raise BrowserError(f"after {timeout:.0f} s the page still has not: {ready_js}")
            await evaluate("new Promise(function (done) { setTimeout(done, 200); })")
        await evaluate("new Promise(function (done) { requestAnimationFrame(function () { requestAnimationFrame(done); }); })")
        shot = await call("Page.captureScreenshot", format="png")
        with open(path, "wb") as f:
            f.write(base64.b64decode(shot["data"]))
    finally:
        socket.close()
