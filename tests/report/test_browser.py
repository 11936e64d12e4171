"""The report page in a real browser: headless Chromium opens ``index.html`` of a tiny report.

The other report tests check the folder (every linked file exists, every PNG decodes); this one
checks what a reader sees: Chromium loads the page from disk, and every image must decode
(``naturalWidth > 0``), every stylesheet must load and no resource may fail. Chromium is driven
by its command line only (``--dump-dom``): the page is copied, in the same folder, with one
script added at the top of its ``<head>`` that records every failed resource (a capturing
``error`` listener) and, at the ``load`` event, writes the state of every image and
stylesheet into the DOM, which Chromium then prints. Skipped, with the reason, where
Chromium is not installed (Debian: ``apt-get install chromium``; ``.ci/run`` installs it).
"""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

import pytest
from test_reproduce import _tiny_case, _tiny_plan  # the tiny report of test_reproduce.py

from flagflutter.report import reproduce

CANDIDATES = ("chromium", "chromium-browser", "/usr/bin/chromium")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-extensions"]
TIMEOUT_S = 180.0
PROBE = """<script>
(function () {
  var failed = [];
  window.addEventListener("error", function (e) {
    var t = e.target;
    if (t && t !== window) { failed.push((t.tagName || "?") + " " + (t.src || t.href || "")); }
  }, true);
  window.addEventListener("load", function () {
    var imgs = Array.prototype.map.call(document.images, function (i) {
      return {src: i.getAttribute("src"), complete: i.complete, width: i.naturalWidth,
              height: i.naturalHeight};
    });
    var sheets = Array.prototype.map.call(
      document.querySelectorAll("link[rel~=stylesheet]"), function (l) {
        return {href: l.getAttribute("href"), loaded: l.sheet !== null};
      });
    var out = document.createElement("pre");
    out.id = "flagflutter-probe";
    out.textContent = JSON.stringify({images: imgs, sheets: sheets, failed: failed,
                                      title: document.title});
    document.body.appendChild(out);
  });
})();
</script>"""


def _chromium() -> str | None:
    for name in CANDIDATES:
        found = shutil.which(name)
        if found:
            return found
    return None


def _run_chromium(exe: str, page: Path, profile: Path) -> tuple[str, str]:
    """``chromium --dump-dom file://page``: (stdout, stderr); the whole process group is
    ended on a timeout, so that no renderer is left behind."""
    cmd = [exe, *FLAGS, f"--user-data-dir={profile}", "--dump-dom", page.resolve().as_uri()]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        out, err = proc.communicate(timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, err = proc.communicate()
        pytest.fail(f"chromium did not finish within {TIMEOUT_S:.0f} s: {err[-2000:]}")
    assert proc.returncode == 0, f"chromium exit status {proc.returncode}: {err[-2000:]}"
    return out, err


@pytest.fixture(scope="module")
def chromium() -> str:
    exe = _chromium()
    if exe is None:
        pytest.skip("chromium is not installed (Debian: apt-get install chromium); "
                    "the report page is not checked in a browser")
    return exe


@pytest.fixture(scope="module")
def tiny_report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("browser") / "report"
    result = reproduce(_tiny_case(), out=out, quick=True, stages=_tiny_plan(), jobs=2)
    assert not result.figures_failed, result.figures_failed
    return out


def test_report_page_loads_every_image_in_chromium(chromium: str, tiny_report: Path,
                                                   tmp_path: Path) -> None:
    page = (tiny_report / "index.html").read_text("utf-8")
    head = re.search(r"<head[^>]*>", page, flags=re.IGNORECASE)
    assert head, "index.html has no <head>"
    probe = tiny_report / "_browser_probe.html"  # same folder: same relative links
    probe.write_text(page[:head.end()] + PROBE + page[head.end():], "utf-8")
    n_img_tags = len(re.findall(r"<img\b", page, flags=re.IGNORECASE))

    t0 = time.perf_counter()
    out, err = _run_chromium(chromium, probe, tmp_path / "profile")
    seconds = time.perf_counter() - t0
    found = re.search(r'<pre id="flagflutter-probe">(.*?)</pre>', out, flags=re.DOTALL)
    assert found, f"the probe wrote nothing ({seconds:.1f} s); stderr: {err[-2000:]}"
    state = json.loads(html.unescape(found.group(1)))

    # every <img> of the page is in the DOM and decoded to a picture of some size
    images = state["images"]
    assert len(images) == n_img_tags >= 10, (len(images), n_img_tags)
    broken = [i["src"] for i in images if not (i["complete"] and i["width"] > 0
                                              and i["height"] > 0)]
    assert not broken, f"images that did not load in chromium: {broken}"
    # the figures are the PNGs matplotlib wrote, at their own size (more than 100 px a side)
    assert all(i["width"] > 100 and i["height"] > 100 for i in images), images
    unloaded = [s["href"] for s in state["sheets"] if not s["loaded"]]
    assert not unloaded, f"stylesheets that did not load: {unloaded}"
    assert not state["failed"], f"resources that failed to load: {state['failed']}"
    assert state["title"], "the page has no title"
