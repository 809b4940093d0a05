"""Headless Chromium driven over the DevTools protocol's pipe: the web page's bench and tests, no dependency.

Chromium started with `--remote-debugging-pipe` reads protocol messages (JSON, each ended by a NUL) on its file
descriptor 3 and writes on 4, so no port is opened and no websocket client is needed: a reader thread sorts the
replies by id and keeps the events. Debian's `chromium-headless-shell` (or `chromium`) is enough; its WebGL2 runs
on SwiftShader (software), whose readPixels are exact.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

BROWSERS = ("chromium-headless-shell", "chromium", "chromium-browser", "google-chrome")
FLAGS = ("--headless", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-first-run",
         "--no-default-browser-check", "--disable-gpu-vsync", "--disable-background-networking",
         "--disable-component-update", "--disable-extensions", "--disable-sync", "--mute-audio",
         "--disable-dev-shm-usage", "--remote-debugging-pipe")  # /dev/shm is small in containers
Event = dict[str, Any]


class BrowserError(RuntimeError):
    """No browser, a browser that died, a protocol error or a wait that timed out."""


def find_browser() -> str | None:
    """The first of BROWSERS on PATH (LIGHTEDITOR_BROWSER names another binary)."""
    named = os.environ.get("LIGHTEDITOR_BROWSER")
    if named:
        return named
    for name in BROWSERS:
        found = shutil.which(name)
        if found:
            return found
    return None


class Browser:
    """One headless Chromium process; `page()` opens a tab. Use as a context manager (the process is killed)."""

    def __init__(self, executable: str | None = None, timeout: float = 60.0) -> None:
        executable = executable or find_browser()
        if executable is None:
            raise BrowserError(f"no headless Chromium found (one of {', '.join(BROWSERS)}; Debian: "
                               "apt-get install chromium-headless-shell)")
        self.timeout = timeout
        self._profile = tempfile.TemporaryDirectory(prefix="lighteditor-chromium-")
        self._log = open(Path(self._profile.name) / "stderr.txt", "wb")  # noqa: SIM115 (closed in close())
        to_browser_r, to_browser_w = os.pipe()
        from_browser_r, from_browser_w = os.pipe()
        # The protocol's descriptors 3 (in) and 4 (out) are set in a small Python trampoline that then execs the
        # browser, not in a preexec_fn (a fork of this threaded process) nor by a shell (dash takes one digit).
        # The four new numbers are taken lowest free first: to_browser_r is the smallest (>= 3) and from_browser_w
        # the largest (>= 6), so dup2 onto 3 cannot clobber w, and neither original is left open.
        trampoline = (f"import os, sys; os.dup2({to_browser_r}, 3); os.dup2({from_browser_w}, 4); "
                      f"[os.close(fd) for fd in {{{to_browser_r}, {from_browser_w}}} - {{3, 4}}]; "
                      "os.set_inheritable(3, True); os.set_inheritable(4, True); os.execvp(sys.argv[1], sys.argv[1:])")
        # Chromium refuses to start as root with its sandbox (containers, CI): only then is it turned off.
        sandbox = ("--no-sandbox",) if os.geteuid() == 0 else ()
        self.process = subprocess.Popen(
            [sys.executable, "-c", trampoline, executable, *FLAGS, *sandbox, f"--user-data-dir={self._profile.name}",
             "about:blank"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=self._log,
            pass_fds=(to_browser_r, from_browser_w), start_new_session=True)  # a group: see close()
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._out = os.fdopen(to_browser_w, "wb", buffering=0)
        self._in = os.fdopen(from_browser_r, "rb", buffering=0)
        self._lock = threading.Condition()
        self._next_id = 0
        self._replies: dict[int, dict] = {}
        self.events: list[Event] = []
        self._closed = False
        threading.Thread(target=self._read, name="devtools-pipe", daemon=True).start()

    def _read(self) -> None:
        pending = b""
        while True:
            try:
                chunk = self._in.read(1 << 20)
            except OSError:
                chunk = b""
            if not chunk:
                with self._lock:
                    self._closed = True
                    self._lock.notify_all()
                return
            pending += chunk
            *messages, pending = pending.split(b"\0")
            with self._lock:
                for raw in messages:
                    message = json.loads(raw)
                    if "id" in message:
                        self._replies[message["id"]] = message
                    else:
                        self.events.append(message)
                self._lock.notify_all()

    def call(self, method: str, params: dict | None = None, session: str | None = None,
             timeout: float | None = None) -> dict:
        """Send one command and wait for its reply's result (a protocol error raises BrowserError)."""
        with self._lock:
            self._next_id += 1
            ident = self._next_id
        message: dict[str, Any] = {"id": ident, "method": method, "params": params or {}}
        if session is not None:
            message["sessionId"] = session
        try:
            self._out.write(json.dumps(message).encode() + b"\0")
        except OSError as error:
            raise BrowserError(f"the browser closed ({error.strerror or error}){self._last_words()}") from None
        deadline = time.monotonic() + (timeout or self.timeout)
        with self._lock:
            while ident not in self._replies:
                if self._closed:
                    raise BrowserError(f"the browser closed during {method}{self._last_words()}")
                left = deadline - time.monotonic()
                if left <= 0:
                    raise BrowserError(f"{method}: no reply within {timeout or self.timeout:g} s")
                self._lock.wait(left)
            reply = self._replies.pop(ident)
        if "error" in reply:
            raise BrowserError(f"{method}: {reply['error'].get('message')}")
        return reply.get("result", {})

    def _last_words(self) -> str:
        """The end of the browser's stderr, for a browser that stopped (why it would not start, say)."""
        try:
            lines = (Path(self._profile.name) / "stderr.txt").read_text(errors="replace").strip().splitlines()
        except OSError:
            return ""
        return f": {lines[-1]}" if lines else ""

    def wait_event(self, test: Callable[[Event], bool], timeout: float | None = None) -> Event:
        """The first event kept so far or to come that passes `test`."""
        deadline = time.monotonic() + (timeout or self.timeout)
        with self._lock:
            while True:
                for event in self.events:
                    if test(event):
                        return event
                left = deadline - time.monotonic()
                if self._closed or left <= 0:
                    raise BrowserError("the awaited browser event did not come")
                self._lock.wait(left)

    def page(self, width: int = 1280, height: int = 800) -> Page:
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        page = Page(self, session, target)
        for domain in ("Page.enable", "Runtime.enable", "Network.enable"):
            self.call(domain, session=session)
        page.viewport(width, height)
        return page

    def close(self) -> None:
        if self.process.poll() is None:
            with contextlib.suppress(BrowserError):
                self.call("Browser.close", timeout=5)
            try:
                self.process.wait(5)
            except subprocess.TimeoutExpired:
                # Debian's chromium-headless-shell is a shell script running the browser as its child: the group
                # started here, not only the script
                os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait()
        for stream in (self._out, self._in):
            with contextlib.suppress(OSError):
                stream.close()
        self._log.close()
        self._profile.cleanup()

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class Page:
    """One tab: navigate, evaluate, click, capture; its events (requests, console, errors) are kept."""

    def __init__(self, browser: Browser, session: str, target: str) -> None:
        self.browser = browser
        self.session = session
        self.target = target

    def call(self, method: str, params: dict | None = None, timeout: float | None = None) -> dict:
        return self.browser.call(method, params, self.session, timeout)

    def viewport(self, width: int, height: int, scale: float = 1.0) -> None:
        self.call("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": scale, "mobile": False})

    def events(self, method: str) -> list[Event]:
        with self.browser._lock:
            return [e for e in self.browser.events if e.get("sessionId") == self.session and e["method"] == method]

    def forget_events(self) -> None:
        with self.browser._lock:
            self.browser.events[:] = [e for e in self.browser.events if e.get("sessionId") != self.session]

    def goto(self, url: str, ready: str = "true", timeout: float | None = None) -> None:
        """Load `url` (a fresh document even when only the fragment differs) and wait until `ready` is true."""
        self.call("Page.navigate", {"url": "about:blank"})
        self.wait_for("location.href === 'about:blank' && document.readyState === 'complete'", timeout)
        self.call("Page.navigate", {"url": url})
        self.wait_for(f"location.href === {json.dumps(url)} && document.readyState === 'complete' && ({ready})",
                      timeout)

    def evaluate(self, expression: str, timeout: float | None = None) -> Any:
        """The expression's value (JSON-able), awaited if it is a promise; a thrown error raises BrowserError."""
        result = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                                "awaitPromise": True}, timeout)
        if "exceptionDetails" in result:
            details = result["exceptionDetails"]
            text = details.get("exception", {}).get("description") or details.get("text")
            raise BrowserError(f"in the page: {text}")
        return result["result"].get("value")

    def wait_for(self, expression: str, timeout: float | None = None) -> None:
        deadline = time.monotonic() + (timeout or self.browser.timeout)
        while True:
            try:
                if self.evaluate(f"!!({expression})"):
                    return
            except BrowserError:
                pass  # the document is being replaced
            if time.monotonic() > deadline:
                raise BrowserError(f"the page did not reach {expression!r}")
            time.sleep(0.02)

    def click(self, selector: str) -> None:
        """A real mouse press and release at the middle of the element (as a user's click)."""
        box = self.evaluate(f"(() => {{ const r = document.querySelector({json.dumps(selector)})"
                            ".getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2]; })()")
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", {"type": kind, "x": box[0], "y": box[1], "button": "left",
                                                   "clickCount": 1})

    def screenshot(self, selector: str | None = None) -> bytes:
        """PNG of the viewport, or of one element's box."""
        params: dict[str, Any] = {"format": "png"}
        if selector is not None:
            box = self.evaluate(f"(() => {{ const r = document.querySelector({json.dumps(selector)})"
                                ".getBoundingClientRect(); return [r.x, r.y, r.width, r.height]; })()")
            params["clip"] = {"x": box[0], "y": box[1], "width": box[2], "height": box[3], "scale": 1}
        return base64.b64decode(self.call("Page.captureScreenshot", params)["data"])

    def allow_downloads(self, folder: Path) -> None:
        self.browser.call("Browser.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(folder),
                                                          "eventsEnabled": True})

    def wait_download(self, timeout: float | None = None) -> str:
        """The guid of the next finished download."""
        event = self.browser.wait_event(lambda e: e["method"] == "Browser.downloadProgress"
                                        and e["params"].get("state") == "completed", timeout)
        with self.browser._lock:
            self.browser.events.remove(event)
        return event["params"]["guid"]
