"""Open a page in headless Chromium over the DevTools protocol (standard library only).

Chromium is started with ``--remote-debugging-pipe``: it reads protocol messages on file
descriptor 3 and writes on 4, each a JSON object ended by a NUL byte. For each page we open a
target, enable the Runtime, Log and Page domains, navigate, wait for the load event (plus a
short grace period for late errors), evaluate an expression, and return every console error,
uncaught exception and error log entry (e.g. a resource that failed to load) seen, then close
the target.

One browser serves every page a process opens (started at the first, closed at exit; started
again if it died or a page failed): each page is a target of its own, attached in flat mode,
so its events carry its session id and no page sees another's errors. A browser per page cost
~1 s of CPU and ~1-2 s of wall each, ten times a suite (D58).
"""

from __future__ import annotations

import atexit
import base64
import collections
import json
import os
import queue
import shutil
import subprocess
import tempfile
import threading
import time
from pathlib import Path

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def find_chromium() -> str | None:
    for name in CANDIDATES:
        path = shutil.which(name)
        if path:
            return path
    return None


class PageReport:
    def __init__(self, errors, value, loaded):
        self.errors = errors  # list of str
        self.value = value  # the evaluated expression's JSON value
        self.loaded = loaded  # the load event fired


class _Browser:
    """A headless Chromium on a pipe: replies by command id, events by session id."""

    def __init__(self, exe: str):
        cmd_r, cmd_w = os.pipe()  # we write commands -> chromium reads fd 3
        out_r, out_w = os.pipe()  # chromium writes fd 4 -> we read

        def child_fds():
            # dup to high numbers first so that the final dup2 onto 3 and 4 cannot clobber them
            a, b = os.dup(cmd_r), os.dup(out_w)
            a, b = os.dup2(a, 100), os.dup2(b, 101)
            os.dup2(100, 3)
            os.dup2(101, 4)

        self.profile = tempfile.TemporaryDirectory()
        self.proc = subprocess.Popen(
            [
                exe,
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-dev-shm-usage",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-extensions",
                "--no-first-run",
                "--mute-audio",
                f"--user-data-dir={self.profile.name}",
                "--remote-debugging-pipe",
                "about:blank",
            ],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            preexec_fn=child_fds,
            close_fds=False,
        )
        os.close(cmd_r)
        os.close(out_w)
        self.replies: queue.Queue = queue.Queue()
        self.events: dict[str, queue.Queue] = collections.defaultdict(queue.Queue)
        self.closed = False
        self.id = 0
        self.writer = os.fdopen(cmd_w, "wb", buffering=0)
        threading.Thread(target=self._read, args=(out_r,), daemon=True).start()

    def _read(self, fd):
        buf = b""
        with os.fdopen(fd, "rb", buffering=0) as fh:
            while True:
                chunk = fh.read(65536)
                if not chunk:
                    self.closed = True
                    self.replies.put(None)
                    for q in list(self.events.values()):
                        q.put(None)
                    return
                buf += chunk
                while b"\0" in buf:
                    raw, buf = buf.split(b"\0", 1)
                    msg = json.loads(raw)
                    if "id" in msg:
                        self.replies.put(msg)
                    elif "sessionId" in msg:  # the browser's own events (targets made) are not a page's
                        self.events[msg["sessionId"]].put(msg)

    def alive(self) -> bool:
        return not self.closed and self.proc.poll() is None

    def send(self, method, params=None, session=None, *, deadline):
        self.id += 1
        msg = {"id": self.id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        self.writer.write(json.dumps(msg).encode() + b"\0")
        while True:
            reply = self.replies.get(timeout=max(deadline - time.monotonic(), 0.1))
            if reply is None:
                raise RuntimeError("chromium closed the pipe")
            if reply.get("id") == self.id:  # an earlier command's late reply is dropped
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})

    def close(self):
        try:
            if self.alive():
                self.send("Browser.close", deadline=time.monotonic() + 5)
        except (RuntimeError, queue.Empty, OSError):
            pass
        try:
            self.writer.close()
        except OSError:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        self.profile.cleanup()


_BROWSER: list[_Browser] = []  # the process's browser, once started


def _browser(exe: str) -> _Browser:
    if _BROWSER and not _BROWSER[0].alive():
        _BROWSER.pop().close()
    if not _BROWSER:
        _BROWSER.append(_Browser(exe))
    return _BROWSER[0]


def _close_browser():
    while _BROWSER:
        _BROWSER.pop().close()


atexit.register(_close_browser)


def open_page(
    url: str,
    expression: str,
    *,
    timeout: float = 60.0,
    grace: float = 0.5,
    screenshot=None,
    width: int = 1280,
) -> PageReport:
    """Load ``url``, evaluate ``expression`` (must return a JSON-serialisable value); with
    ``screenshot`` (a path), also write the whole page as a PNG, ``width`` pixels wide."""
    exe = find_chromium()
    if exe is None:
        raise FileNotFoundError("no chromium on the PATH")
    browser = _browser(exe)
    deadline = time.monotonic() + timeout
    errors: list = []
    state = {"loaded": False}

    def handle_event(msg):
        method, params = msg.get("method"), msg.get("params", {})
        if method == "Runtime.exceptionThrown":
            d = params["exceptionDetails"]
            errors.append(f"exception: {d.get('exception', {}).get('description') or d.get('text')}")
        elif method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            args = params["args"]
            errors.append("console: " + " ".join(str(a.get("value", a.get("description"))) for a in args))
        elif method == "Log.entryAdded" and params["entry"].get("level") == "error":
            errors.append(f"log: {params['entry'].get('text')} {params['entry'].get('url', '')}")
        elif method == "Page.loadEventFired":
            state["loaded"] = True

    target = session = None
    try:
        target = browser.send("Target.createTarget", {"url": "about:blank"}, deadline=deadline)["targetId"]
        session = browser.send(
            "Target.attachToTarget", {"targetId": target, "flatten": True}, deadline=deadline
        )["sessionId"]
        events = browser.events[session]

        def pump(until):
            """Handle this page's events until ``until`` (0: only those already here)."""
            while True:
                left = until - time.monotonic()
                try:
                    msg = events.get(timeout=min(left, 0.05)) if left > 0 else events.get_nowait()
                except queue.Empty:
                    if left <= 0:
                        return
                    continue
                if msg is None:
                    return
                handle_event(msg)

        def send(method, params=None):
            result = browser.send(method, params, session, deadline=deadline)
            pump(0)  # the events that came before the reply, as they came
            return result

        for domain in ("Runtime", "Log", "Page"):
            send(f"{domain}.enable")
        send("Page.navigate", {"url": url})
        while not state["loaded"] and time.monotonic() < deadline:
            pump(time.monotonic() + 0.1)
        pump(time.monotonic() + grace)
        res = send("Runtime.evaluate", {"expression": f"JSON.stringify({expression})", "returnByValue": True})
        value = json.loads(res["result"]["value"]) if res["result"].get("type") == "string" else None
        if screenshot is not None:
            send(
                "Emulation.setDeviceMetricsOverride",
                {"width": width, "height": 900, "deviceScaleFactor": 1, "mobile": False},
            )
            shot = send("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True})
            Path(screenshot).write_bytes(base64.b64decode(shot["data"]))
        browser.send("Target.closeTarget", {"targetId": target}, deadline=deadline)
    except BaseException:
        _close_browser()  # a page that failed leaves no browser in an unknown state behind
        raise
    finally:
        if session is not None:
            browser.events.pop(session, None)
    return PageReport(errors, value, state["loaded"])


def file_url(path) -> str:
    return Path(path).resolve().as_uri()
