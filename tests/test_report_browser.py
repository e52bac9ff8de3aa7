"""The report page in a real headless browser (Debian's chromium): it loads with no console
errors, every image loads, a screenshot is not blank, and on a 1400 x 900 window the verdict
table (a row for every verdict of ``summary.json``) is on the first screen with no text block
above it taller than 200 px, and no visible paragraph is longer than four lines.

Chromium is driven through the DevTools protocol on 127.0.0.1 with a minimal WebSocket client
(standard library only: no websocket package is installed). Skipped when chromium is absent,
except in CI (``CI=true``), where that is a failure.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import shutil
import socket
import struct
import subprocess
import time
import urllib.request

import pytest

from chassiskit.cli import main

CHROMIUM = shutil.which("chromium") or ("/usr/bin/chromium" if os.path.exists("/usr/bin/chromium") else None)


def _require_chromium():
    if CHROMIUM is None:
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail("chromium is not installed (.ci/run installs it); the browser test must run in CI")
        pytest.skip("chromium is not installed (apt-get install -y chromium)")


class _WebSocket:
    """Just enough RFC 6455 for the DevTools protocol: masked text frames out, frames in."""

    def __init__(self, url: str, timeout: float = 30.0):
        if not url.startswith("ws://"):
            raise ValueError(url)
        hostport, _, path = url[5:].partition("/")
        host, _, port = hostport.partition(":")
        self.sock = socket.create_connection((host, int(port)), timeout=timeout)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET /{path} HTTP/1.1\r\nHost: {hostport}\r\nUpgrade: websocket\r\n"
                           f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
        head = b""
        while b"\r\n\r\n" not in head:
            chunk = self.sock.recv(4096)
            if not chunk:
                raise ConnectionError("websocket handshake: connection closed")
            head += chunk
        status = head.split(b"\r\n", 1)[0]
        if b" 101 " not in status:
            raise ConnectionError(f"websocket handshake refused: {status!r}")
        self.buf = head.split(b"\r\n\r\n", 1)[1]

    def _read(self, n: int) -> bytes:
        while len(self.buf) < n:
            chunk = self.sock.recv(1 << 16)
            if not chunk:
                raise ConnectionError("websocket closed")
            self.buf += chunk
        out, self.buf = self.buf[:n], self.buf[n:]
        return out

    def send(self, text: str) -> None:
        data = text.encode()
        n = len(data)
        head = bytes([0x81])
        if n < 126:
            head += bytes([0x80 | n])
        elif n < 1 << 16:
            head += bytes([0x80 | 126]) + struct.pack(">H", n)
        else:
            head += bytes([0x80 | 127]) + struct.pack(">Q", n)
        mask = os.urandom(4)
        self.sock.sendall(head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data)))

    def recv(self) -> str:
        parts = []
        while True:
            b0, b1 = self._read(2)
            op, n = b0 & 0x0F, b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._read(8))[0]
            mask = self._read(4) if b1 & 0x80 else None
            payload = self._read(n)
            if mask:
                payload = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
            if op == 0x8:
                raise ConnectionError("websocket closed by the browser")
            if op == 0x9:  # ping -> pong
                self.sock.sendall(bytes([0x8A, 0x80 | len(payload)]) + b"\0\0\0\0" + payload)
                continue
            parts.append(payload)
            if b0 & 0x80:
                return b"".join(parts).decode()

    def close(self) -> None:
        with contextlib.suppress(OSError):
            self.sock.close()


class _DevTools:
    """One page target: commands with replies, and every event seen."""

    def __init__(self, ws: _WebSocket):
        self.ws, self.next_id, self.events = ws, 0, []

    def call(self, method: str, timeout: float = 30.0, **params) -> dict:
        self.next_id += 1
        mid = self.next_id
        self.ws.send(json.dumps({"id": mid, "method": method, "params": params}))
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == mid:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            if "method" in msg:
                self.events.append(msg)
        raise TimeoutError(method)

    def wait_event(self, method: str, timeout: float = 30.0) -> dict:
        for e in self.events:
            if e["method"] == method:
                return e
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            msg = json.loads(self.ws.recv())
            if "method" in msg:
                self.events.append(msg)
                if msg["method"] == method:
                    return msg
        raise TimeoutError(method)

    def drain(self, seconds: float) -> None:
        """Collect events for ``seconds`` (late errors after the load event)."""
        self.ws.sock.settimeout(0.2)
        end = time.monotonic() + seconds
        try:
            while time.monotonic() < end:
                try:
                    msg = json.loads(self.ws.recv())
                except (socket.timeout, TimeoutError):
                    continue
                if "method" in msg:
                    self.events.append(msg)
        finally:
            self.ws.sock.settimeout(30.0)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def report(request, tmp_path_factory):
    _require_chromium()
    cache = getattr(request.config, "cache", None)  # the designs persist across pytest runs, as in test_reproduce
    designs = cache.mkdir("chassiskit-designs") if cache is not None else tmp_path_factory.mktemp("designs")
    out = tmp_path_factory.mktemp("browser") / "out"
    assert main(["reproduce", "--out", str(out), "--quick", "--cache-dir", str(designs)]) == 0
    return out / "report.html"


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    _require_chromium()
    port = _free_port()
    profile = tmp_path_factory.mktemp("chromium-profile")
    proc = subprocess.Popen(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-default-apps", "--disable-extensions", f"--user-data-dir={profile}",
         "--remote-debugging-address=127.0.0.1", f"--remote-debugging-port={port}", "--window-size=1280,1600",
         "about:blank"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        end = time.monotonic() + 60
        targets = None
        while time.monotonic() < end:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=2) as r:
                    targets = [t for t in json.load(r) if t.get("type") == "page"]
                if targets:
                    break
            except OSError:
                pass
            if proc.poll() is not None:
                pytest.fail(f"chromium exited with status {proc.returncode}")
            time.sleep(0.2)
        if not targets:
            pytest.fail("chromium's DevTools endpoint did not come up within 60 s")
        ws = _WebSocket(targets[0]["webSocketDebuggerUrl"])
        yield _DevTools(ws)
        ws.close()
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=10)


@pytest.fixture(scope="module")
def loaded(browser, report):
    for domain in ("Page", "Runtime", "Log"):
        browser.call(f"{domain}.enable")
    browser.call("Emulation.setDeviceMetricsOverride", width=1280, height=1600, deviceScaleFactor=1, mobile=False)
    browser.call("Page.navigate", url=report.resolve().as_uri())
    browser.wait_event("Page.loadEventFired", timeout=60)
    browser.drain(1.0)
    return browser


def _errors(events) -> list:
    out = []
    for e in events:
        m, p = e["method"], e.get("params", {})
        if m == "Runtime.exceptionThrown":
            out.append(p.get("exceptionDetails", {}).get("text", "exception"))
        elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            out.append(f"console.{p['type']}: {p.get('args')}")
        elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            out.append(f"log: {p['entry'].get('text')} {p['entry'].get('url', '')}")
    return out


#: The first screen a reader sees: a 1400 x 900 window [CSS px].
SCREEN_W, SCREEN_H = 1400, 900


def _navigate(browser, report, width: int, height: int) -> None:
    for domain in ("Page", "Runtime", "Log"):
        browser.call(f"{domain}.enable")
    browser.events.clear()  # so the load event waited for is this navigation's
    browser.call("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1, mobile=False)
    browser.call("Page.navigate", url=report.resolve().as_uri())
    browser.wait_event("Page.loadEventFired", timeout=60)


@pytest.fixture()
def first_screen(browser, report):
    _navigate(browser, report, SCREEN_W, SCREEN_H)
    yield browser
    _navigate(browser, report, 1280, 1600)  # as the module's other tests see it


def _js(browser, expression: str):
    return json.loads(browser.call("Runtime.evaluate", expression=expression, returnByValue=True)["result"]["value"])


# The verdict table's box and rows, and every element with text that comes before it in the page.
_FIRST_SCREEN_JS = """JSON.stringify((() => {
  const t = document.getElementById('verdicts');
  if (!t) return null;
  const box = t.getBoundingClientRect();
  const rows = Array.from(t.tBodies[0].rows).map(r => ({ids: (r.dataset.verdicts || '').split(' ').filter(Boolean),
                                                         bottom: r.getBoundingClientRect().bottom}));
  const above = [];
  for (const e of document.body.querySelectorAll('*')) {
    if (e === t || e.contains(t) || t.contains(e) || !e.textContent.trim()) continue;
    if (!(e.compareDocumentPosition(t) & Node.DOCUMENT_POSITION_FOLLOWING)) continue;
    above.push({tag: e.tagName, text: e.textContent.trim().slice(0, 60), height: e.getBoundingClientRect().height});
  }
  return {top: box.top, bottom: box.bottom, scroll: window.scrollY, first_table: document.querySelector('table') === t,
          rows: rows, above: above};
})())"""

# Every visible paragraph and verdict box: its height in lines of its own text
# (checkVisibility: the content of a closed <details> keeps its boxes in Chromium, hidden by content-visibility.)
_PARAGRAPHS_JS = """JSON.stringify(Array.from(document.querySelectorAll('p, div.verdict')).filter(
  e => e.checkVisibility()).map(e => {
    const cs = getComputedStyle(e);
    const pad = parseFloat(cs.paddingTop) + parseFloat(cs.paddingBottom);
    return {text: e.textContent.slice(0, 80), lines: (e.getBoundingClientRect().height - pad) / parseFloat(cs.lineHeight)};
  }))"""


def test_verdict_table_on_the_first_screen(first_screen, report):
    summary = json.loads((report.parent / "summary.json").read_text())
    r = _js(first_screen, _FIRST_SCREEN_JS)
    assert r is not None, "no table with id 'verdicts'"
    assert r["scroll"] == 0 and r["first_table"]
    assert 0 <= r["top"] and r["bottom"] <= SCREEN_H, (r["top"], r["bottom"])  # the whole table, unscrolled
    ids = [i for row in r["rows"] for i in row["ids"]]
    assert sorted(ids) == sorted(v["id"] for v in summary["verdicts"])  # every verdict in exactly one row
    assert all(row["ids"] for row in r["rows"])
    assert r["above"], "the page's title should come first"
    tall = [a for a in r["above"] if a["height"] > 200]
    assert not tall, tall


def test_no_paragraph_longer_than_four_lines(first_screen):
    paragraphs = _js(first_screen, _PARAGRAPHS_JS)
    assert len(paragraphs) > 20  # the page's prose is there (the folded verdicts are not counted)
    long = [p for p in paragraphs if p["lines"] > 4.5]  # 4 lines and rounding; a fifth line adds 1.0
    assert not long, long


def test_page_loads_without_console_errors(loaded):
    assert _errors(loaded.events) == []
    title = loaded.call("Runtime.evaluate", expression="document.title", returnByValue=True)["result"]["value"]
    assert title == "chassiskit: the two source papers redone"


def test_every_image_loads(loaded):
    js = ("JSON.stringify({n: document.images.length, bad: Array.from(document.images).filter("
          "i => !(i.complete && i.naturalWidth > 0)).length, minw: Math.min(...Array.from(document.images).map("
          "i => i.naturalWidth)), ok: document.body.getAttribute('data-images-ok'), "
          "errors: document.body.getAttribute('data-errors'), sections: document.querySelectorAll('section').length})")
    r = json.loads(loaded.call("Runtime.evaluate", expression=js, returnByValue=True)["result"]["value"])
    assert r["n"] == 19 and r["bad"] == 0 and r["minw"] >= 400
    assert r["ok"] == "true" and r["errors"] == "0"  # the page's own check agrees
    assert r["sections"] >= 13


def test_screenshot_not_blank(loaded, tmp_path):
    import io

    from PIL import Image

    shot = loaded.call("Page.captureScreenshot", format="png")["data"]
    png = base64.b64decode(shot)
    (tmp_path / "shot.png").write_bytes(png)
    with Image.open(io.BytesIO(png)) as im:
        assert im.size == (1280, 1600)
        colours = im.convert("RGB").getcolors(maxcolors=1 << 20)
    assert colours is not None and len(colours) > 50  # text, tables and verdict boxes, not a blank page
    # No single colour covers more than 95 % of the page (a blank page is ~100 % white).
    assert max(c for c, _ in colours) < 0.95 * 1280 * 1600
