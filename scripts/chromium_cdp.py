"""A small driver for headless Chromium over the DevTools protocol (python3 standard library
only), used by the viewer's browser tests (tests/render/viewer_browser_test.py) and its
benchmark (bench/viewer_bench.py).

Chromium runs with --remote-debugging-pipe (commands on fd 3, replies on fd 4, messages ended
by NUL), headless, SwiftShader WebGL (TOOLCHAIN.md), its network emulated offline. Every
console error, uncaught exception, error log entry, failed request and request other than the
page itself is recorded in Page.problems.
"""

import base64
import fcntl
import json
import os
import queue
import shutil
import struct
import subprocess
import tempfile
import threading
import time
import zlib

FLAGS = [
    "--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    "--hide-scrollbars", "--no-first-run", "--no-default-browser-check",
    "--disable-background-networking", "--disable-component-update", "--disable-default-apps",
    "--disable-extensions", "--disable-sync", "--mute-audio", "--disable-gpu-shader-disk-cache",
    "--metrics-recording-only", "--password-store=basic",
]


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class CdpError(RuntimeError):
    pass


class Browser:
    """One headless Chromium process. Use as a context manager."""

    def __init__(self, chromium, width=1200, height=900, log_file=None):
        self.width, self.height = width, height
        self.profile = tempfile.mkdtemp(prefix="uavrhc_chromium_")
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()

        def wire_fds():  # in the child: the protocol wants exactly fds 3 and 4
            a = fcntl.fcntl(to_child_r, fcntl.F_DUPFD, 10)
            b = fcntl.fcntl(from_child_w, fcntl.F_DUPFD, 10)
            os.dup2(a, 3)
            os.dup2(b, 4)
            os.close(a)
            os.close(b)

        self._log = open(log_file or os.devnull, "wb")
        args = [chromium] + FLAGS + [
            "--remote-debugging-pipe", f"--user-data-dir={self.profile}",
            f"--window-size={width},{height}", "about:blank"]
        self.started = time.monotonic()
        self.proc = subprocess.Popen(args, preexec_fn=wire_fds, close_fds=False,
                                     stdin=subprocess.DEVNULL, stdout=self._log, stderr=self._log)
        os.close(to_child_r)
        os.close(from_child_w)
        self._next_id = 0
        self._replies = {}
        self._cond = threading.Condition()
        self._listeners = []
        self._reader = threading.Thread(target=self._read_loop, daemon=True)
        self._reader.start()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _read_loop(self):
        buf = b""
        while True:
            try:
                chunk = os.read(self._from_child, 1 << 20)
            except OSError:
                chunk = b""
            if not chunk:
                with self._cond:
                    self._replies[None] = "closed"
                    self._cond.notify_all()
                return
            buf += chunk
            while b"\0" in buf:
                raw, buf = buf.split(b"\0", 1)
                msg = json.loads(raw.decode("utf-8"))
                if "id" in msg:
                    with self._cond:
                        self._replies[msg["id"]] = msg
                        self._cond.notify_all()
                else:
                    for listener in list(self._listeners):
                        listener(msg)

    def send(self, method, params=None, session=None, timeout=60.0):
        with self._cond:
            self._next_id += 1
            mid = self._next_id
        msg = {"id": mid, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._to_child, json.dumps(msg).encode("utf-8") + b"\0")
        deadline = time.monotonic() + timeout
        with self._cond:
            while mid not in self._replies:
                if None in self._replies:
                    raise CdpError(f"{method}: Chromium closed the pipe")
                left = deadline - time.monotonic()
                if left <= 0:
                    raise CdpError(f"{method}: no reply within {timeout} s")
                self._cond.wait(left)
            reply = self._replies.pop(mid)
        if "error" in reply:
            raise CdpError(f"{method}: {reply['error']}")
        return reply.get("result", {})

    def cpu_seconds(self):
        """CPU seconds (user + system) used so far by Chromium's processes (its process tree,
        from /proc; Linux only)."""
        ticks = os.sysconf("SC_CLK_TCK")
        parent, cpu = {}, {}
        for entry in os.listdir("/proc"):
            if not entry.isdigit():
                continue
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            parent[int(entry)] = int(fields[1])
            cpu[int(entry)] = (int(fields[11]) + int(fields[12])) / ticks
        total = 0.0
        for pid in cpu:
            p = pid
            while p > 1 and p != self.proc.pid:
                p = parent.get(p, 0)
            if p == self.proc.pid:
                total += cpu[pid]
        return total

    def open(self, url, timeout=60.0):
        """Opens `url` in a new tab with the network offline; returns a Page once loaded."""
        target = self.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = self.send("Target.attachToTarget",
                            {"targetId": target, "flatten": True})["sessionId"]
        page = Page(self, session, url)
        self._listeners.append(page._on_event)
        for method in ("Runtime.enable", "Log.enable", "Network.enable", "Page.enable"):
            page.send(method)
        page.send("Network.emulateNetworkConditions",
                  {"offline": True, "latency": 0, "downloadThroughput": -1,
                   "uploadThroughput": -1})
        page.send("Emulation.setDeviceMetricsOverride",
                  {"width": self.width, "height": self.height, "deviceScaleFactor": 1,
                   "mobile": False})
        page.navigate_started = time.monotonic()
        page.send("Page.navigate", {"url": url})
        page.wait_for(lambda: page.loaded, timeout, "the load event")
        return page

    def close(self):
        try:
            if self.proc.poll() is None:
                try:
                    self.send("Browser.close", timeout=5.0)
                except CdpError:
                    pass
                try:
                    self.proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    self.proc.kill()
                    self.proc.wait()
        finally:
            for fd in (self._to_child, self._from_child):
                try:
                    os.close(fd)
                except OSError:
                    pass
            self._log.close()
            shutil.rmtree(self.profile, ignore_errors=True)


class Page:
    def __init__(self, browser, session, url):
        self.browser, self.session, self.url = browser, session, url
        self.loaded = False
        self.problems = []  # console errors, exceptions, failed or foreign requests
        self.console = []
        self.requests = []

    def send(self, method, params=None, timeout=60.0):
        return self.browser.send(method, params, self.session, timeout)

    def _on_event(self, msg):
        if msg.get("sessionId") != self.session:
            return
        m, p = msg.get("method"), msg.get("params", {})
        if m == "Page.loadEventFired":
            self.loaded = True
        elif m == "Runtime.consoleAPICalled":
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
            self.console.append((p.get("type"), text))
            if p.get("type") in ("error", "assert"):
                self.problems.append(f"console.{p['type']}: {text}")
        elif m == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            desc = d.get("exception", {}).get("description") or d.get("text")
            self.problems.append(f"uncaught exception: {desc} (line {d.get('lineNumber')})")
        elif m == "Log.entryAdded":
            e = p.get("entry", {})
            if e.get("level") == "error":
                self.problems.append(f"log error ({e.get('source')}): {e.get('text')} {e.get('url', '')}")
        elif m == "Network.requestWillBeSent":
            url = p.get("request", {}).get("url", "")
            self.requests.append(url)
            if url != self.url:
                self.problems.append(f"request left the page: {url}")
        elif m == "Network.loadingFailed":
            self.problems.append(f"request failed: {p.get('errorText')} ({p.get('type')})")

    def wait_for(self, condition, timeout, what):
        deadline = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > deadline:
                raise CdpError(f"timed out after {timeout} s waiting for {what}")
            time.sleep(0.02)

    def evaluate(self, expression, timeout=60.0):
        r = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                           "awaitPromise": True}, timeout)
        if "exceptionDetails" in r:
            d = r["exceptionDetails"]
            raise CdpError(f"{expression}: {d.get('exception', {}).get('description') or d.get('text')}")
        return r.get("result", {}).get("value")

    def wait_ready(self, timeout=60.0):
        deadline = time.monotonic() + timeout
        while True:
            state = self.evaluate("(window.uavrhcViewer && (window.uavrhcViewer.ready || "
                                  "window.uavrhcViewer.error)) || false")
            if state:
                return state
            if time.monotonic() > deadline:
                raise CdpError(f"the viewer was not ready within {timeout} s")
            time.sleep(0.02)

    def screenshot(self, clip=None, scale=1):
        """The page, or the rectangle clip = (x, y, width, height) of it scaled by `scale`, as
        (width, height, rows of RGB tuples)."""
        params = {"format": "png"}
        if clip:
            x, y, w, h = clip
            params["clip"] = {"x": x, "y": y, "width": w, "height": h, "scale": scale}
        data = base64.b64decode(self.send("Page.captureScreenshot", params)["data"])
        return decode_png(data)

    def click(self, x, y):
        for kind in ("mouseMoved", "mousePressed", "mouseReleased"):
            params = {"type": kind, "x": x, "y": y}
            if kind != "mouseMoved":
                params.update({"button": "left", "clickCount": 1})
            self.send("Input.dispatchMouseEvent", params)


def decode_png(data):
    """Decodes an 8-bit, non-interlaced RGB or RGBA PNG: (width, height, pixels[y][x] = (r,g,b))."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, width = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            width, height, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or ctype not in (2, 6) or interlace:
                raise ValueError(f"unsupported PNG: depth {depth}, colour type {ctype}")
            channels = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = prev[i]
            c = prev[i - channels] if i >= channels else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pr) & 255
        rows.append([tuple(line[x * channels:x * channels + 3]) for x in range(width)])
        prev = line
    return width, height, rows
