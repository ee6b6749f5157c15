#!/usr/bin/env python3
"""Opens a twinbench HTML report in headless Chromium and checks it as a reader would see it.

    tools/check_report.py REPORT.html [--screenshot OUT.png] [--chromium PATH]

Fails (exit 1, every problem printed) on: a console error or warning, an uncaught
exception, a resource that failed to load, a request that is not the report's own file or
data (the report must be self-contained: no network), an image that did not decode, a plot
(gnuplot's inline SVG) with no drawn data or no size on the page, an empty page. Saves a
screenshot of the whole page when asked. Exit 2: bad arguments or no browser.

It drives the browser over the DevTools protocol on a pipe (--remote-debugging-pipe: JSON
messages separated by NUL bytes on file descriptors 3 and 4), with the standard library only.
"""
import argparse
import base64
import fcntl
import json
import os
import pathlib
import select
import shutil
import subprocess
import sys
import tempfile
import time

# What the page looks like to the check, evaluated in it after it has loaded.
PAGE_CHECK = r"""
(() => {
  const problems = [];
  const images = [...document.images];
  images.forEach((img, i) => {
    if (!img.complete || img.naturalWidth === 0)
      problems.push(`image ${i} (${(img.getAttribute('src') || '').slice(0, 80)}) did not load`);
  });
  const svgs = [...document.querySelectorAll('svg')];
  svgs.forEach((svg, i) => {
    const box = svg.getBoundingClientRect();
    const title = (svg.querySelector('title') || {}).textContent || '';
    const name = `plot ${i}` + (title ? ` (${title.trim().slice(0, 60)})` : '');
    if (box.width < 50 || box.height < 50)
      problems.push(`${name} is ${box.width.toFixed(0)} x ${box.height.toFixed(0)} px on the page`);
    // gnuplot draws each data set in a group gnuplot_plot_N: a plot with none, or whose
    // groups hold nothing with a size, is empty.
    const groups = [...svg.querySelectorAll('g[id^="gnuplot_plot_"]')];
    let drawn = 0;
    for (const g of groups) {
      for (const el of g.querySelectorAll('path, polyline, polygon, rect, circle, use, line')) {
        const b = el.getBBox ? el.getBBox() : {width: 0, height: 0};
        if (b.width > 0 || b.height > 0) { drawn++; break; }
      }
    }
    if (drawn === 0) problems.push(`${name} has no drawn data`);
  });
  const text = document.body ? document.body.innerText.trim() : '';
  if (text.length < 100) problems.push(`the page shows only ${text.length} characters of text`);
  return {problems, images: images.length, plots: svgs.length, tables: document.querySelectorAll('table').length,
          height: Math.ceil(document.documentElement.scrollHeight), title: document.title};
})()
"""


class Browser:
    """Chromium with the DevTools protocol on a pipe."""

    def __init__(self, chromium):
        self.profile = tempfile.mkdtemp(prefix="twinbench-chromium-")
        cmd_r, self.cmd_w = os.pipe()
        self.res_r, res_w = os.pipe()
        # The child's ends above 3 and 4, so that placing them there clobbers neither.
        cmd_r, res_w = (self._above(fd) for fd in (cmd_r, res_w))
        args = [chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
                "--no-default-browser-check", "--disable-extensions", "--disable-sync",
                "--disable-background-networking", "--disable-component-update",
                "--host-resolver-rules=MAP * ~NOTFOUND", "--hide-scrollbars",
                "--remote-debugging-pipe", "--user-data-dir=" + self.profile, "about:blank"]
        # The browser reads commands on fd 3 and writes on fd 4.
        self.proc = subprocess.Popen(
            ["bash", "-c", f'exec "$@" 3<&{cmd_r} 4>&{res_w} {cmd_r}<&- {res_w}>&-', "chromium"] + args,
            pass_fds=(cmd_r, res_w), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE)
        os.close(cmd_r)
        os.close(res_w)
        self.buffer = b""
        self.next_id = 0
        self.events = []

    @staticmethod
    def _above(fd, lowest=20):
        moved = fcntl.fcntl(fd, fcntl.F_DUPFD, lowest)
        os.close(fd)
        return moved

    def send(self, method, params=None, session=None, timeout=30.0):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.cmd_w, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            for m in self._read(deadline):
                if m.get("id") == self.next_id:
                    if "error" in m:
                        raise RuntimeError(f"{method}: {m['error'].get('message')}")
                    return m.get("result", {})
                self.events.append(m)

    def wait_event(self, method, timeout):
        deadline = time.monotonic() + timeout
        while True:
            for i, m in enumerate(self.events):
                if m.get("method") == method:
                    return self.events.pop(i)
            self.events.extend(self._read(deadline))

    def drain(self, seconds):
        deadline = time.monotonic() + seconds
        try:
            while True:
                self.events.extend(self._read(deadline))
        except TimeoutError:
            pass

    def _read(self, deadline):
        while b"\0" not in self.buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("the browser did not answer in time")
            ready, _, _ = select.select([self.res_r], [], [], left)
            if ready:
                chunk = os.read(self.res_r, 1 << 20)
                if not chunk:
                    err = self.proc.stderr.read().decode(errors="replace")[-2000:]
                    raise RuntimeError("the browser closed its pipe:\n" + err)
                self.buffer += chunk
        messages = []
        while b"\0" in self.buffer:
            raw, self.buffer = self.buffer.split(b"\0", 1)
            messages.append(json.loads(raw))
        return messages

    def close(self):
        try:
            self.send("Browser.close", timeout=5.0)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self.cmd_w)
        os.close(self.res_r)
        shutil.rmtree(self.profile, ignore_errors=True)


def check(report, screenshot, chromium, width=1280):
    url = report.resolve().as_uri()
    browser = Browser(chromium)
    problems = []
    try:
        target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        session = browser.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            browser.send(domain + ".enable", session=session)
        browser.send("Emulation.setDeviceMetricsOverride",
                     {"width": width, "height": 900, "deviceScaleFactor": 1, "mobile": False}, session)
        browser.send("Page.navigate", {"url": url}, session)
        browser.wait_event("Page.loadEventFired", timeout=60.0)
        browser.drain(0.5)  # late console messages
        page = browser.send("Runtime.evaluate", {"expression": PAGE_CHECK, "returnByValue": True},
                            session)["result"]["value"]
        problems += page["problems"]
        for m in browser.events:
            method, p = m.get("method"), m.get("params", {})
            if method == "Runtime.consoleAPICalled" and p.get("type") in ("error", "warning", "assert"):
                text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
                problems.append(f"console {p['type']}: {text}")
            elif method == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                problems.append("uncaught exception: " +
                                d.get("exception", {}).get("description", d.get("text", "")))
            elif method == "Log.entryAdded" and p["entry"].get("level") in ("error", "warning"):
                e = p["entry"]
                problems.append(f"browser {e['level']}: {e.get('text', '')} {e.get('url', '')}".strip())
            elif method == "Network.loadingFailed":
                problems.append(f"failed to load: {p.get('errorText')} (request {p.get('requestId')})")
            elif method == "Network.requestWillBeSent":
                req = p["request"]["url"]
                if not (req.startswith("file:") or req.startswith("data:") or req.startswith("about:")):
                    problems.append(f"a request leaves the report: {req[:120]}")
        if screenshot:
            height = max(900, min(page["height"], 16000))
            browser.send("Emulation.setDeviceMetricsOverride",
                         {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False}, session)
            shot = browser.send("Page.captureScreenshot", {"format": "png"}, session, timeout=60.0)
            data = base64.b64decode(shot["data"])
            screenshot.parent.mkdir(parents=True, exist_ok=True)
            screenshot.write_bytes(data)
            page["screenshot_bytes"] = len(data)
            page["screenshot_height"] = height
    finally:
        browser.close()
    return page, problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("report", type=pathlib.Path)
    ap.add_argument("--screenshot", type=pathlib.Path)
    ap.add_argument("--chromium", default=shutil.which("chromium") or "/usr/bin/chromium")
    a = ap.parse_args()
    if not a.report.is_file():
        print(f"{a.report}: no such report", file=sys.stderr)
        return 2
    if not os.access(a.chromium, os.X_OK):
        print(f"{a.chromium}: no browser (tools/setup.sh installs Debian's chromium)", file=sys.stderr)
        return 2
    try:
        page, problems = check(a.report, a.screenshot, a.chromium)
    except (RuntimeError, TimeoutError, OSError) as e:
        print(f"{a.report}: the browser check failed: {e}", file=sys.stderr)
        return 1
    line = (f"{a.report}: {page['plots']} plots, {page['images']} images, {page['tables']} tables, "
            f"{page['height']} px tall")
    if a.screenshot:
        line += f"; screenshot {a.screenshot} ({page['screenshot_bytes']} bytes, {page['screenshot_height']} px)"
    print(line)
    for p in problems:
        print(f"{a.report}: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
