"""The correction UI over HTTP (Starlette TestClient), its project folder and the ui command."""

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import warnings

import cv2
import numpy as np
import pytest

from nakawari import export
from nakawari import io as nio
from nakawari.cli import main
from nakawari.synth import generate_case
from nakawari.web import MAX_BODY, create_app, open_project

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    from starlette.testclient import TestClient

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


@pytest.fixture(scope="module")
def keys(tmp_path_factory):
    d = tmp_path_factory.mktemp("keys")
    case = generate_case("ca", seed=1, size=(240, 320))
    nio.write_png(d / "a.png", case.a)
    nio.write_png(d / "b.png", case.b)
    return d / "a.png", d / "b.png"


def client(session, out):
    return TestClient(create_app(session, out_dir=out), base_url="http://127.0.0.1")


@pytest.fixture
def project(keys, tmp_path):
    out = tmp_path / "proj"
    session = open_project(*keys, out, method="scd")
    return session, out, client(session, out)


@pytest.fixture(scope="module")
def shared(keys, tmp_path_factory):
    """One project for the tests that must not change it."""
    out = tmp_path_factory.mktemp("shared") / "proj"
    session = open_project(*keys, out, method="scd")
    return session, out, client(session, out)


def auto_pairs(c):
    st = c.get("/api/state").json()
    ps = [p for p in st["pairs"] if p["a"] > 1 and p["b"] > 1]
    return st, (ps[0]["a"], ps[0]["b"]), (ps[1]["a"], ps[1]["b"])


def saved(out):
    return json.loads((out / nio.CORRESPONDENCE).read_text())


def test_opening_writes_a_match_folder(project):
    session, out, c = project
    session.flush()
    assert sorted(p.name for p in out.iterdir()) == [
        "areas.png", "correspondence.json", "labels_a.png", "labels_b.png", "strokes.png", "ui_state.json"]
    doc = saved(out)
    assert doc["method"] == "scd" and doc["corrections"]["forced"] == []
    assert doc["frames"]["a"]["sha256"] == nio.file_sha256(session.frames["a"]["path"])
    st = c.get("/api/state").json()
    assert len(doc["region_matches"]) == len(st["pairs"])


def test_pair_unpair_no_match_undo_redo_reset_autosave(project):
    session, out, c = project
    st, (a0, b0), (a1, b1) = auto_pairs(c)
    r = c.post("/api/pair", json={"a": a0, "b": b1, "version": st["version"]})
    assert r.status_code == 200 and r.json()["version"] == st["version"] + 1
    assert {"a": a0, "b": b1, "source": "user"}.items() <= next(m for m in saved(out)["region_matches"] if m["a"] == a0).items()
    assert saved(out)["corrections"]["forced"] == [[a0, b1]]
    r = c.post("/api/no_match", json={"side": "b", "id": b0})
    assert b0 in r.json()["unmatched"]["b"] and saved(out)["corrections"]["unmatched_b"] == [b0]
    pairs_now = {(p["a"], p["b"]) for p in r.json()["pairs"]}
    other = next(p for p in sorted(pairs_now) if p[0] not in (a0,) and p[0] > 1)
    r = c.post("/api/unpair", json={"a": other[0], "b": other[1]})
    assert r.status_code == 200 and list(other) in saved(out)["corrections"]["forbidden"]
    r = c.post("/api/undo", json={})
    assert list(other) not in r.json()["corrections"]["forbidden"]
    r = c.post("/api/redo", content=b"", headers={"content-type": "application/json"})  # empty body = {}
    assert r.status_code == 200 and list(other) in r.json()["corrections"]["forbidden"]
    r = c.post("/api/reset", json={})
    assert r.json()["n_corrections"] == 0 and saved(out)["corrections"]["forced"] == []
    r = c.post("/api/undo", json={})
    assert r.json()["corrections"]["forced"] == [[a0, b1]]
    ui = json.loads((out / "ui_state.json").read_text())
    assert ui["format"] == "nakawari.ui_state" and ui["state_version"] == r.json()["version"]
    session.flush()  # areas.png follows from a worker thread
    want = export.areas_figure(session.fa.labeling, session.fb.labeling, session.result.matching)
    assert np.array_equal(cv2.imread(str(out / "areas.png"))[:, :, ::-1], want)
    assert [e["action"]["op"] for e in ui["history"]] == ["pair", "no_match", "unpair", "reset"]
    assert ui["position"] == 3


def test_reopening_restores_the_exact_state(project, keys):
    session, out, c = project
    _, (a0, _), (a1, b1) = auto_pairs(c)
    c.post("/api/pair", json={"a": a0, "b": b1})
    c.post("/api/no_match", json={"side": "a", "id": a1})
    c.post("/api/view", json={"view": {"mode": "strokes", "count": 5, "onion": True}})
    c.post("/api/undo", json={})
    before = c.get("/api/state").json()
    session.flush()
    files = {p.name: p.read_bytes() for p in out.iterdir()}
    again = open_project(*keys, out)  # method and preset come back from the project
    c2 = client(again, out)
    assert c2.get("/api/state").json() == before
    assert c2.post("/api/redo", json={}).json()["corrections"]["unmatched_a"] == [a1]
    c2.post("/api/undo", json={})
    again.flush()
    now = {p.name: p.read_bytes() for p in out.iterdir()}
    ui_then, ui_now = (json.loads(f.pop("ui_state.json")) for f in (files, now))
    assert now == files  # same corrections, same bytes
    assert ui_now["state_version"] == ui_then["state_version"] + 2
    assert {**ui_now, "state_version": 0} == {**ui_then, "state_version": 0}
    # the keyframes are found from the project alone
    assert client(open_project(None, None, out), out).get("/api/state").json()["corrections"] == before["corrections"]


def test_nakawari_match_honours_the_saved_corrections(project, keys, capsys):
    session, out, c = project
    _, (a0, _), (_, b1) = auto_pairs(c)
    c.post("/api/pair", json={"a": a0, "b": b1})
    assert main(["match", str(keys[0]), str(keys[1]), "-o", str(out), "--method", "scd", "-q"]) == 0
    doc = saved(out)
    assert doc["corrections"]["forced"] == [[a0, b1]]
    assert {"a": a0, "b": b1, "source": "user"}.items() <= next(m for m in doc["region_matches"] if m["a"] == a0).items()


def test_a_changed_keyframe_is_reported_and_the_corrections_kept(project, keys, tmp_path):
    session, out, c = project
    _, (a0, _), (_, b1) = auto_pairs(c)
    c.post("/api/pair", json={"a": a0, "b": b1})
    b2 = tmp_path / "b2.png"
    img = nio.read_image(keys[1]).copy()
    cv2.circle(img, (300, 20), 8, (0, 0, 0), 2)  # a new closed area in a corner
    nio.write_png(b2, img)
    (tmp_path / "b.png").write_bytes(keys[1].read_bytes())
    said = []
    again = open_project(keys[0], b2, out, warn=said.append)  # the ui command prints these on stderr
    st = client(again, out).get("/api/state").json()
    assert said == [f"warning: {st['warnings'][0]}"]
    assert len(st["warnings"]) == 1 and "keyframe B" in st["warnings"][0] and "changed" in st["warnings"][0]
    assert st["corrections"]["forced"] == [[a0, b1]] and st["history"]["length"] == 0


@pytest.mark.parametrize(
    "route, body, status, message",
    [
        ("/api/pair", b"{", 400, "body: expected a JSON object, got invalid JSON"),
        ("/api/pair", b"[1, 2]", 400, "body: expected a JSON object, got list"),
        ("/api/pair", b'{"a": 2}', 400, "body: missing 'b'"),
        ("/api/pair", b'{"a": 2, "b": 3, "c": 1}', 400, "body: unexpected key 'c'"),
        ("/api/pair", b'{"a": true, "b": 3}', 400, "a: expected an area id (an int), got true"),
        ("/api/pair", b'{"a": 2.5, "b": 3}', 400, "a: expected an area id (an int), got 2.5"),
        ("/api/pair", b'{"a": "2", "b": 3}', 400, 'a: expected an area id (an int), got "2"'),
        ("/api/pair", b'{"a": 2, "b": 99999}', 400, "b: expected an area id of B in 1.."),
        ("/api/pair", b'{"a": -1, "b": 3}', 400, "a: expected an area id of A in 1.."),
        ("/api/no_match", b'{"side": "c", "id": 2}', 400, 'side: expected "a" or "b", got "c"'),
        ("/api/unpair", b'{"a": 1, "b": 9}', 400, "are not a matched pair"),
        ("/api/method", b'{"method": "magic"}', 400, "method: expected one of"),
        ("/api/view", b'{"view": {"count": 1000}}', 400, "view.count: expected an int in 1..48"),
        ("/api/view", b'{"view": 3}', 400, "view: expected an object, got 3"),
        ("/api/undo", b"{}", 409, "undo: nothing to undo"),
        ("/api/pair", b'{"a": 2, "b": 3, "version": 7}', 409, "the project changed"),
        ("/api/pair", b'{"a": 2, "b": 3, "version": -7}', 400, "version: expected the state version"),
    ],
)
def test_bad_bodies_get_a_json_4xx_and_the_server_keeps_going(shared, route, body, status, message):
    session, out, c = shared
    before = (out / nio.CORRESPONDENCE).read_bytes()
    r = c.post(route, content=body, headers={"content-type": "application/json"})
    assert r.status_code == status
    assert message in r.json()["error"]
    assert (out / nio.CORRESPONDENCE).read_bytes() == before
    assert c.get("/api/state").json()["version"] == 0


def test_wrong_content_type_too_big_bodies_and_foreign_hosts(project):
    session, out, c = project
    r = c.post("/api/pair", content=b'{"a": 2, "b": 3}', headers={"content-type": "text/plain"})
    assert r.status_code == 415 and "content-type: expected application/json" in r.json()["error"]
    r = c.post("/api/pair", content=b" " * (MAX_BODY + 1), headers={"content-type": "application/json"})
    assert r.status_code == 413 and "body: expected at most" in r.json()["error"]
    assert c.get("/api/state", headers={"host": "evil.example"}).status_code == 400
    assert c.get("/api/pair").status_code == 405 and c.get("/api/pair").json() == {"error": "method not allowed"}
    assert c.get("/api/state").status_code == 200


@pytest.mark.parametrize(
    "path",
    [
        "/files/..%2f..%2fetc%2fpasswd",
        "/files/..%2fproj%2fcorrespondence.json",
        "/files/%2e%2e%2f%2e%2e%2fetc%2fpasswd",
        "/files/secret.txt",
        "/files/.ui_state.json.tmp",
        "/files/correspondence.json%00",
        "/files/correspondence.json/..",
        "/files/",
        "/api/labels/..%2fa",
        "/api/image/c",
        "/api/image/a%2f..%2f..%2fetc%2fpasswd",
        "/static/..%2f_app.py",
        "/static/index.html%2f..%2f..%2f_app.py",
        "/static/_app.py",
        "/etc/passwd",
        "/api/../../etc/passwd",
    ],
)
def test_path_traversal_gets_404(shared, path):
    session, out, c = shared
    (out / "secret.txt").write_text("secret")
    r = c.get(path)
    assert r.status_code == 404, (path, r.status_code, r.text[:200])
    assert r.json() == {"error": "not found"}


def test_the_fixed_routes_serve_the_keyframes_labels_and_project_files(project):
    session, out, c = project
    fa = session.fa
    r = c.get("/api/labels/a")
    labels = np.frombuffer(r.content, "<u2").reshape(int(r.headers["x-height"]), int(r.headers["x-width"]))
    assert np.array_equal(labels, fa.labeling.labels)
    png = c.get("/api/image/b")
    assert png.headers["content-type"] == "image/png"
    img = cv2.imdecode(np.frombuffer(png.content, np.uint8), cv2.IMREAD_COLOR)[:, :, ::-1]
    assert np.array_equal(img, session.fb.image)
    assert c.get("/files/correspondence.json").json()["format"] == "nakawari.correspondence"
    session.flush()
    assert c.get("/files/areas.png").content == (out / "areas.png").read_bytes()
    page = c.get("/")
    assert "default-src 'self'" in page.headers["content-security-policy"]
    assert c.get("/static/app.js").headers["content-type"].startswith("text/javascript")
    meta = c.get("/api/meta").json()
    assert meta["frames"]["a"]["n_areas"] == fa.labeling.n


def test_the_preview_serves_keys_and_inbetweens_as_pngs(shared):
    session, out, c = shared
    r = c.post("/api/preview", json={"count": 2, "interp": "linear"})
    assert r.status_code == 200
    body = r.json()
    assert len(body["frames"]) == 4 and body["times"][0] == 0.0 and body["times"][-1] == 1.0
    first = c.get(body["frames"][0])
    img = cv2.imdecode(np.frombuffer(first.content, np.uint8), cv2.IMREAD_COLOR)[:, :, ::-1]
    assert np.array_equal(img, session.fa.image)
    assert c.get(body["frames"][1]).headers["content-type"] == "image/png"
    assert c.post("/api/preview", json={"count": 2, "interp": "linear"}).json()["token"] == body["token"]
    assert c.get(f"/api/preview/{body['token']}/4").status_code == 404
    assert c.get("/api/preview/0123456789abcdef0123/0").status_code == 404
    r = c.post("/api/preview", json={"spacing": "0,0.5,0.2,1"})
    assert r.status_code == 400 and "spacing: expected strictly increasing" in r.json()["error"]
    r = c.post("/api/preview", json={"count": 0})
    assert r.status_code == 400 and "count: expected an int in 1..48 or null" in r.json()["error"]


def test_export_writes_the_inbetween_outputs_into_the_project(project, keys):
    session, out, c = project
    _, (a0, _), (_, b1) = auto_pairs(c)
    c.post("/api/pair", json={"a": a0, "b": b1})
    r = c.post("/api/export", json={"spacing": "0,0.3,0.6,1"})
    assert r.status_code == 200, r.text
    files = r.json()["files"]
    assert files[:4] == ["inbetween_01.png", "inbetween_01.svg", "inbetween_02.png", "inbetween_02.svg"]
    assert {"animation.gif", "animation.mp4", "animation.svg", "strokes_a.svg", "strokes_b.svg", "inbetween.json"} <= set(files)
    for name in files:
        assert c.get(f"/files/{name}").content == (out / name).read_bytes()
    manifest = json.loads((out / "inbetween.json").read_text())
    assert [f["t"] for f in manifest["frames"]] == [0.3, 0.6] and manifest["method"] == session.method
    assert saved(out)["corrections"]["forced"] == [[a0, b1]]  # what nakawari inbetween honoured
    # a reopened project serves the exports already there
    assert client(open_project(*keys, out), out).get("/files/animation.gif").status_code == 200
    keys[0].write_bytes(keys[0].read_bytes() + b"\0")  # the keyframe changes behind the UI's back
    try:
        r = c.post("/api/export", json={"count": 2})
        assert r.status_code == 409 and "changed on disk since the UI opened it" in r.json()["error"]
    finally:
        keys[0].write_bytes(keys[0].read_bytes()[:-1])


def test_concurrent_mutations_from_threads_do_not_corrupt_the_project(project):
    session, out, c = project
    st = c.get("/api/state").json()
    ids = [p["a"] for p in st["pairs"] if p["a"] > 1][:10]
    codes = []

    def work(a):
        with client(session, out) as cl:
            codes.append(cl.post("/api/no_match", json={"side": "a", "id": a}).status_code)
            codes.append(cl.post("/api/view", json={"view": {"count": 1 + a % 40}}).status_code)

    threads = [threading.Thread(target=work, args=(a,)) for a in ids]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert codes == [200] * (2 * len(ids))
    st = c.get("/api/state").json()
    assert sorted(st["corrections"]["unmatched_a"]) == sorted(ids)
    assert st["history"]["length"] == len(ids)
    doc = saved(out)
    ui = json.loads((out / "ui_state.json").read_text())
    assert doc["corrections"] == st["corrections"] and ui["state_version"] == st["version"]
    assert ui["history"][-1]["corrections"] == st["corrections"]
    assert not [p for p in out.iterdir() if p.name.endswith(".tmp")]


def test_the_ui_command_rejects_bad_input_without_writing(tmp_path, keys, capsys):
    out = tmp_path / "p"
    assert main(["ui", str(tmp_path / "missing.png"), str(keys[1]), "-o", str(out), "--no-browser"]) == 2
    assert "nakawari: error:" in capsys.readouterr().err and not out.exists()
    assert main(["ui", str(keys[0]), "-o", str(out), "--no-browser"]) == 2
    assert "expected A and B" in capsys.readouterr().err
    assert main(["ui", "-o", str(out), "--no-browser"]) == 2
    assert "no correspondence.json here" in capsys.readouterr().err and not out.exists()
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        assert main(["ui", str(keys[0]), str(keys[1]), "-o", str(out), "--port", str(port), "--no-browser"]) == 2
    assert f"--port {port}: cannot listen" in capsys.readouterr().err and not out.exists()
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "ui_state.json").write_text("{not json")
    assert main(["ui", str(keys[0]), str(keys[1]), "-o", str(tmp_path / "bad"), "--no-browser"]) == 2
    assert "ui_state.json: not readable JSON" in capsys.readouterr().err


def test_the_ui_command_serves_on_localhost_and_stops_on_ctrl_c(tmp_path, keys):
    import httpx

    out = tmp_path / "p"
    proc = subprocess.Popen(
        [sys.executable, "-c", "import sys; from nakawari.cli import main; sys.exit(main())", "ui", str(keys[0]), str(keys[1]), "-o", str(out), "--no-browser", "-q"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    try:
        line = proc.stdout.readline()
        assert line.startswith("nakawari ui: http://127.0.0.1:"), line
        url = line.split()[2]
        for _ in range(100):
            try:
                r = httpx.get(url + "api/version", timeout=2)
                break
            except httpx.ConnectError:
                threading.Event().wait(0.05)
        assert r.status_code == 200 and r.json()["version"] == 0
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, err
    assert "stopped; the project is saved in" in err and "Traceback" not in err
    assert (out / nio.CORRESPONDENCE).is_file()
