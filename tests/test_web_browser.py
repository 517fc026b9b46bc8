"""End to end: the correction UI in Debian's Chromium (headless), driven by Playwright.

A synthetic pair is opened, a wrong pair is injected through the API (a known wrong
match), and the test corrects it by clicking in the page, checks the match list and the
tint, reloads, checks that the correction persisted, and saves ``docs/ui.png``.
Skips when ``/usr/bin/chromium`` or Playwright is missing (``.ci/run`` installs Chromium).
"""

import json
import socket
import threading
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from nakawari import io as nio
from nakawari.synth import generate_case
from nakawari.web import create_app, open_project

CHROMIUM = Path("/usr/bin/chromium")
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"]
SCREENSHOT = Path(__file__).resolve().parents[1] / "docs" / "ui.png"

if not CHROMIUM.exists():
    pytest.skip("/usr/bin/chromium is not installed (apt-get install -y chromium)", allow_module_level=True)
sync_api = pytest.importorskip("playwright.sync_api")


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    import uvicorn

    d = tmp_path_factory.mktemp("browser")
    case = generate_case("ca", seed=3, size=(300, 400))
    nio.write_png(d / "key_a.png", case.a)
    nio.write_png(d / "key_b.png", case.b)
    out = d / "key_a__key_b.nakawari"
    session = open_project(d / "key_a.png", d / "key_b.png", out)
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(16)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        server = uvicorn.Server(uvicorn.Config(create_app(session, out_dir=out), log_level="warning", lifespan="off"))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    for _ in range(200):
        if server.started:
            break
        threading.Event().wait(0.02)
    yield session, out, case, f"http://127.0.0.1:{sock.getsockname()[1]}/"
    server.should_exit = True
    thread.join(timeout=10)
    sock.close()


def interior(labels, k):
    """The pixel of area ``k`` farthest from its border (row, col)."""
    dist = ndimage.distance_transform_edt(labels == k)
    return tuple(int(v) for v in np.unravel_index(np.argmax(dist), dist.shape))


def truth_of(labels, parts, n):
    out = np.zeros(n + 1, np.int64)
    for k in range(1, n + 1):
        v = parts[labels == k]
        v = v[v > 0]
        out[k] = np.bincount(v).argmax() if len(v) else 0
    return out


def pick_areas(session, case):
    """A large area of A whose automatic partner is right, and a wrong B area to inject."""
    la, lb = session.fa.labeling, session.fb.labeling
    ta, tb = truth_of(la.labels, case.parts_a, la.n), truth_of(lb.labels, case.parts_b, lb.n)
    a2b = session.result.matching.a_to_b()
    good = [k for k in range(1, la.n + 1) if k != la.background and a2b[k] and ta[k] == tb[a2b[k]]]
    a = max(good, key=lambda k: la.areas[k - 1])
    right = int(a2b[a])
    wrong = max((k for k in range(1, lb.n + 1) if k not in (right, lb.background) and tb[k] != ta[a]),
                key=lambda k: lb.areas[k - 1])
    return a, right, wrong


def test_correct_a_wrong_match_by_clicking_and_find_it_after_a_reload(served):
    session, out, case, url = served
    a, right, wrong = pick_areas(session, case)
    session.pair(a, wrong)  # the known wrong match
    pa = interior(session.fa.labeling.labels, a)
    pb = interior(session.fb.labeling.labels, right)
    pw = interior(session.fb.labeling.labels, wrong)
    errors = []
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1400, "height": 860})
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            other = browser.new_page(viewport={"width": 1200, "height": 800})  # a second tab
            other.goto(url)
            page.goto(url)
            page.wait_for_selector('body[data-ready="1"]', timeout=15000)
            row = page.locator(f'#matches tbody tr[data-a="{a}"]')
            assert row.get_attribute("data-b") == str(wrong)
            px = lambda side, rc: page.evaluate(f"nakawari.pixel('{side}', {rc[0]}, {rc[1]})")  # noqa: E731
            assert px("a", pa) == px("b", pw) and px("a", pa) != px("b", pb)
            version = session.version
            assert page.text_content("#ncorr") == "1"
            page.wait_for_selector("body[data-preview]", timeout=15000)
            token = page.get_attribute("body", "data-preview")

            # zoom into A around the area (hit-testing must follow the transform), then click A, then B
            x, y = page.evaluate(f"nakawari.screenPoint('a', {pa[0]}, {pa[1]})")
            page.mouse.move(x, y)
            page.mouse.wheel(0, -300)
            x, y = page.evaluate(f"nakawari.screenPoint('a', {pa[0]}, {pa[1]})")
            page.mouse.click(x, y)
            assert "armed" in page.get_attribute("#view-b", "class")
            x, y = page.evaluate(f"nakawari.screenPoint('b', {pb[0]}, {pb[1]})")
            page.mouse.click(x, y)
            page.wait_for_selector(f'body[data-version="{version + 1}"]', timeout=10000)

            assert row.get_attribute("data-b") == str(right)
            assert "user" in row.get_attribute("class")
            page.wait_for_selector(f'body[data-preview]:not([data-preview="{token}"])', timeout=15000)  # re-rendered
            assert px("a", pa) == px("b", pb) and px("b", pw) != px("a", pa)
            page.keyboard.press("Escape")
            assert px("a", pa) == px("b", pb)
            other.wait_for_selector(f'#matches tbody tr[data-a="{a}"][data-b="{right}"]', timeout=10000)  # it polls
            other.close()
            forced = json.loads((out / nio.CORRESPONDENCE).read_text())["corrections"]["forced"]
            assert [a, right] in forced and [a, wrong] not in forced

            page.reload()
            page.wait_for_selector('body[data-ready="1"]', timeout=15000)
            row = page.locator(f'#matches tbody tr[data-a="{a}"]')
            assert row.get_attribute("data-b") == str(right) and "user" in row.get_attribute("class")
            assert px("a", pa) == px("b", pb)
            assert page.text_content("#ncorr") == "1"

            # the preview: flip, onion skin, export
            page.wait_for_selector("body[data-preview]", timeout=15000)
            page.click("#pv-next")
            assert page.get_attribute("body", "data-preview-frame") == "1"
            page.click("#pv-next")
            page.check("#pv-onion")
            assert page.get_attribute("body", "data-preview-frame") == "2"
            assert page.text_content("#pv-frame").startswith("inbetween 2 of 3")
            page.click('#pv-export button[data-kind="gif"]')
            page.wait_for_selector('body[data-exported="gif"]', timeout=30000)
            assert page.get_attribute("#pv-exported a", "href") == "/files/animation.gif"
            assert page.request.get(url + "files/animation.gif").body() == (out / "animation.gif").read_bytes()
            manifest = json.loads((out / "inbetween.json").read_text())
            assert len(manifest["frames"]) == 3 and (out / "animation.mp4").is_file()

            # the strokes view, then back; select the pair for the picture
            page.select_option("#mode", "strokes")
            page.wait_for_selector(f'body[data-painted$=":strokes"]', timeout=10000)
            page.select_option("#mode", "areas")
            page.wait_for_selector(f'body[data-painted$=":areas"]', timeout=10000)
            page.click("#fit")
            row.click()
            page.wait_for_timeout(100)
            SCREENSHOT.parent.mkdir(exist_ok=True)
            page.screenshot(path=str(SCREENSHOT))
        finally:
            browser.close()
    assert errors == []
