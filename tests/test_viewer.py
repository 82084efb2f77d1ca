"""The Meshcat viewer: a recorded run and the live page open in headless Chromium with the
robot in the scene; attaching to a running server; clear errors for a dead address."""

import os
import re
import shutil
import subprocess
import tempfile

import numpy as np
import pytest

import robots
from devtools import screenshot_when
from scenarios import Push, Scenario, run
from wbc.viewer import Frame, MeshcatViewer, ViewerError

BROWSER = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]
# Lists Meshcat's scene tree into the DOM once the robot is in it (polled: Meshcat
# decodes the recorded commands asynchronously).
PROBE = """<script>
(function probe(tries) {
  var names = [];
  (function walk(node, path) {
    var children = node.children || {};
    Object.keys(children).forEach(function (k) { names.push(path + '/' + k); walk(children[k], path + '/' + k); });
  })(viewer.scene_tree, '');
  if (names.indexOf('/meshcat/markers') < 0 && tries > 0) { setTimeout(function () { probe(tries - 1); }, 100); return; }
  var pre = document.createElement('pre'); pre.id = 'scene-tree'; pre.textContent = names.join('\\n');
  document.body.appendChild(pre);
})(30);
</script>"""


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    out = tmp_path_factory.mktemp("viewer")
    scenario = Scenario("viewer", pushes=(Push((80.0, 0.0, 0.0), 0.1, 0.1),), duration=0.4)
    viewer = MeshcatViewer(robots.load("huron"), fps=30.0, record=True)
    try:
        result = run(scenario, viewer=viewer)
        path = viewer.save_html(str(out / "run.html"))
    finally:
        viewer.close()
    return path, viewer, result, scenario


def test_recording_is_self_contained_and_the_server_is_gone(recording):
    path, viewer, _, _ = recording
    html = open(path).read()
    assert "MeshCat.Viewer" in html and "http://" not in html.split("<script>")[0]
    assert viewer.frames == pytest.approx(0.4 * 30, abs=1)
    assert viewer.server_proc.poll() is not None  # no server left behind
    assert viewer._sender.poll() is not None  # nor the sender process


def test_viewer_does_not_change_the_run(recording):
    _, _, with_viewer, scenario = recording
    without = run(scenario)
    for key in ("fell", "cop_peak_m", "com_peak_m", "steady_state_com_error_m"):
        assert with_viewer.metrics[key] == without.metrics[key]


def _require_browser():
    """Skip without Chromium, or fail if CI requires it (WBC_REQUIRE_BROWSER)."""
    if BROWSER is None:
        if os.environ.get("WBC_REQUIRE_BROWSER"):
            pytest.fail("chromium is required (WBC_REQUIRE_BROWSER is set) but not installed")
        pytest.skip("Debian's chromium is not installed")


def _browser(*args, attempts=2, timeout=45):
    """Run headless Chromium with a fresh profile, retrying once if it hangs (seen with
    ``--virtual-time-budget`` and a screenshot of Meshcat's render loop)."""
    _require_browser()
    for attempt in range(attempts):
        with tempfile.TemporaryDirectory(prefix="chromium-") as profile:
            cmd = [BROWSER, *FLAGS, f"--user-data-dir={profile}", *args]
            try:
                return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
            except subprocess.TimeoutExpired:
                if attempt + 1 == attempts:
                    raise


def test_recording_renders_in_headless_chromium(recording, tmp_path):
    path, _, _, _ = recording
    pixels = _screenshot(f"file://{path}", tmp_path / "shot.png")
    assert pixels.shape[:2] == (600, 800)
    assert pixels.std() > 0.05  # not a blank page
    # the robot is drawn: grey/blue link pixels in the middle column, where a blank scene has sky and floor only
    centre = pixels[80:320, 360:440]
    assert np.mean(np.abs(centre - np.median(pixels[80:320, :80], axis=(0, 1)))) > 0.05


def test_scene_tree_holds_the_robot_and_markers(recording, tmp_path):
    path, _, _, _ = recording
    probe = tmp_path / "probe.html"
    probe.write_text(open(path).read().replace("</body>", PROBE + "</body>"))
    # virtual time lets the probe's timers run before the DOM is dumped
    dom = _browser("--virtual-time-budget=5000", "--dump-dom", f"file://{probe}").stdout
    assert 'id="scene-tree"' in dom
    tree = dom.split('id="scene-tree">')[1].split("</pre>")[0].split("\n")
    assert "/meshcat/huron/visuals/pelvis_0" in tree
    assert any(n.startswith("/meshcat/huron/visuals/l_foot") for n in tree)
    for marker in ("com", "cop", "push", "support/0", "forces/0"):
        assert f"/meshcat/markers/{marker}" in tree
    assert "/meshcat/markers/status" not in tree  # a texture cannot follow the animation


def test_the_support_polygon_and_a_controllers_markers_follow_the_frames():
    viewer = MeshcatViewer(robots.load("huron"), record=True)
    try:
        q = robots.load("huron").nominal_configuration()
        square = np.array([[0.2, 0.1, 0.0], [-0.1, 0.1, 0.0], [-0.1, -0.1, 0.0], [0.2, -0.1, 0.0]])
        curve = np.column_stack([np.linspace(0, 0.3, 50), np.zeros(50), np.linspace(0, 0.1, 50)])
        for k in range(3):  # a few frames before any marker
            viewer.show(k / 30, Frame(q=q))
        frame = Frame(q=q, support=square, markers={"capture": np.array([[0.3, 0.05, 0.0]]), "swing_path": curve})
        out = viewer._transforms(frame)
        assert np.allclose(out["markers/support/1"][:3, 3], square[1])  # the polygon's corners
        assert out["markers/support/4"][2, 3] < -1.0  # four corners: the rest hidden, below the ground
        assert np.allclose(out["markers/step/capture/0"][:3, 3], [0.3, 0.05, 0.0])
        assert np.allclose(out["markers/step/swing_path/0"][:3, 3], curve[0])
        assert np.allclose(out["markers/step/swing_path/11"][:3, 3], curve[-1])  # 12 samples of 50, ends kept
        assert "markers/step/foothold/0" not in out  # never given: not drawn
        viewer.show(3 / 30, frame)
        # a marker created at frame 3 is hidden in the recording before it (keyframes keep positions only)
        clips = {str(path.lower()): clip for path, clip in viewer.animation.clips.items()}
        track = clips["/meshcat/markers/step/capture/0"].tracks["position"]
        assert track.frames == [0, 2, 3]
        assert track.values[0][2] < -1.0 and track.values[1][2] < -1.0 and np.allclose(track.values[2], [0.3, 0.05, 0.0])
        out = viewer._transforms(Frame(q=q, markers={"foothold": np.array([[0.2, 0.1, 0.0]])}))
        assert out["markers/step/capture/0"][2, 3] < -1.0  # given before, not now: hidden
        later = viewer._transforms(Frame(q=q))  # no polygon in the frame: the last one stays
        assert np.allclose(later["markers/support/1"][:3, 3], square[1])
        with pytest.raises(ViewerError, match="corners"):
            viewer.set_support_polygon(np.zeros((12, 3)))
    finally:
        viewer.close()


def _listening(port: int) -> set[str]:
    """The local addresses with a TCP socket listening on ``port`` (Linux's /proc/net/tcp{,6})."""
    addresses = set()
    for table, width in (("/proc/net/tcp", 8), ("/proc/net/tcp6", 32)):
        with open(table) as f:
            for line in f.readlines()[1:]:
                local, state = line.split()[1], line.split()[3]
                host, hex_port = local.split(":")
                if state == "0A" and int(hex_port, 16) == port:  # 0A: LISTEN
                    addresses.add("127.0.0.1" if host == "0100007F" else "::1" if host.endswith("1000000") and width == 32
                                  else host)
    return addresses


def test_the_web_page_listens_on_this_machine_only_unless_shared():
    viewer = MeshcatViewer(robots.load("huron"))
    try:
        port = int(viewer.url.split(":")[-1].split("/")[0])
        assert _listening(port) == {"127.0.0.1"}, _listening(port)
        assert viewer.note == "" or "taken" in viewer.note
    finally:
        viewer.close()
    shared = MeshcatViewer(robots.load("huron"), address="0.0.0.0")
    try:
        port = int(shared.url.split(":")[-1].split("/")[0])
        assert _listening(port) == {"00000000"} and "0.0.0.0" in shared.note  # every interface, and said so
    finally:
        shared.close()


def test_saving_without_recording_is_an_error():
    viewer = MeshcatViewer(robots.load("huron"), record=False)
    try:
        with pytest.raises(ViewerError, match="not recording"):
            viewer.save_html("/tmp/never.html")
    finally:
        viewer.close()


def test_live_view_keeps_a_wall_clock_rate():
    viewer = MeshcatViewer(robots.load("huron"), fps=20.0)  # live: frames per wall second
    try:
        assert viewer.clock == "wall"
        run(Scenario("live", duration=0.5), viewer=viewer)
        assert viewer.displayed_fps() == pytest.approx(20.0, rel=0.25)
        with pytest.raises(ViewerError, match="clock"):
            MeshcatViewer(robots.load("huron"), record=True, clock="wall")
    finally:
        viewer.close()


def test_live_page_shows_the_robot_markers_and_status(tmp_path):
    viewer = MeshcatViewer(robots.load("huron"), fps=30.0)
    try:
        run(Scenario("live", pushes=(Push((80.0, 0.0, 0.0), 0.05, 0.1),), duration=0.3), viewer=viewer)
        viewer._stop_sender()  # every frame is out
        viewer.set_status("t = 0.30 s\nlive test")
        # the live page builds Meshcat's scene-tree panel from the server's scene: its folder titles
        dom = _browser("--virtual-time-budget=5000", "--dump-dom", viewer.url).stdout
        titles = set(re.findall(r'<li class="title">([^<]*)</li>', dom))
        assert {"huron", "visuals", "pelvis_0", "markers", "com", "cop", "push", "support", "status"} <= titles
        # the page fills in as the server replays the scene over its websocket, the status text
        # last: the screenshot waits for its panels' meshes
        pixels = _screenshot(viewer.url, tmp_path / "live.png", ready=_node("markers/status/1") + ".object.children[0].isMesh")
    finally:
        viewer.close()
    sky = np.median(pixels[80:320, :80], axis=(0, 1))
    assert np.mean(np.abs(pixels[80:320, 360:440] - sky)) > 0.05  # the robot, in the middle
    assert _status_text_pixels(pixels) > 200


def _node(path):
    """JavaScript for the Meshcat scene node at ``/meshcat/<path>`` in the page's viewer."""
    return "viewer.scene_tree.children.meshcat" + "".join(f".children['{k}']" for k in path.split("/"))


def _screenshot(url, path, ready=_node("huron") + ".object.children.length > 0"):
    """An 800 x 600 screenshot taken once the JavaScript condition ``ready`` holds (by default:
    the robot is in the scene); pixels as floats in [0, 1]."""
    import matplotlib.image

    _require_browser()
    screenshot_when(BROWSER, FLAGS, url, ready, path)
    return matplotlib.image.imread(str(path))[..., :3]


def _status_text_pixels(pixels):
    """Dark glyphs left of the robot, where the default camera sees sky (800 x 600 image)."""
    return int((pixels[100:220, 180:370].max(axis=2) < 0.35).sum())


def test_attach_to_a_running_server_and_leave_it_running():
    owner = MeshcatViewer(robots.load("huron"))
    try:
        guest = MeshcatViewer(robots.load("huron"), zmq_url=owner.vis.window.zmq_url)
        assert guest.url == owner.url and guest.note == ""
        run(Scenario("attached", duration=0.05), viewer=guest)
        guest.close()
        assert owner.server_proc.poll() is None  # the guest did not stop the server
        other = MeshcatViewer(robots.load("huron"))  # a second server: meshcat takes the next free port
        try:
            assert other.url != owner.url
            port = int(other.url.split(":")[-1].split("/")[0])
            assert ("is taken" in other.note) == (port != 7000)
        finally:
            other.close()
    finally:
        owner.close()
    assert owner.server_proc.poll() is not None


@pytest.mark.parametrize("url, message", [("tcp://127.0.0.1:6999", "no meshcat server answers"),
                                          ("localhost:6000", "looks like tcp://")])
def test_a_dead_or_malformed_server_address_is_a_clear_error(url, message):
    with pytest.raises(ViewerError, match=message):
        MeshcatViewer(robots.load("huron"), zmq_url=url)


def test_the_planar_model_is_drawn_from_primitive_shapes(tmp_path):
    """The sagittal model has no URDF: its links are capsules on a sole box, and the
    viewer records its run like any robot's."""
    robot = robots.load("huron_sagittal")
    names = [g.name for g in robot.visual_model.geometryObjects]
    assert names == ["sole_0", "crus_0", "thigh_0", "hip_0"]
    viewer = MeshcatViewer(robot, fps=30.0, record=True)
    try:
        run(Scenario("planar-view", robot="huron_sagittal", controller="lqr", duration=0.2), viewer=viewer)
        html = open(viewer.save_html(str(tmp_path / "planar.html"))).read()
    finally:
        viewer.close()
    assert viewer.frames == pytest.approx(0.2 * 30, abs=1)
    probe = tmp_path / "probe.html"
    probe.write_text(html.replace("</body>", PROBE + "</body>"))
    dom = _browser("--virtual-time-budget=5000", "--dump-dom", f"file://{probe}").stdout
    tree = dom.split('id="scene-tree">')[1].split("</pre>")[0].split("\n")
    assert {f"/meshcat/huron_sagittal/visuals/{n}" for n in names} <= set(tree)
