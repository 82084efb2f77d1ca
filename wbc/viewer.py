"""Meshcat viewer: the robot and its balance quantities, live and recorded.

The robot's visual geometry is drawn by Pinocchio's ``MeshcatVisualizer``
(primitive shapes for HURON, meshes for Talos). Markers: the CoM and its
ground projection, the CoM reference, the measured CoP, the corners of the
support polygon of the moment (redrawn as the feet come and go), one arrow per contact force
and the push while it acts, a controller's own markers (:data:`STEP_MARKERS`:
the stepping controller's capture point, planned foothold, the CoP its CoM
reference asks for, the Bezier CoM path when it is the reference and the swing
curve), and a text panel with the simulated time, the real-time factor and
what is happening. Every marker moves by transforms only, so recordings show
them too.
Updates go out at a display rate (``fps`` frames per second of the viewer's
clock), independent of the 1 kHz control loop; ``record`` keeps every
displayed frame in a Meshcat animation that :meth:`save_html` writes as one
self-contained HTML file (no server needed to open it).

Sending is done by a subprocess (:mod:`wbc.meshcat_sender`) fed without
waiting (a frame is dropped while the previous one is still queued), so the
control loop neither waits on Meshcat's synchronous zmq round trips nor
shares its GIL with them. The Meshcat server is a subprocess of this one
(:meth:`close` ends it) unless the viewer attaches to a running one.
"""

from __future__ import annotations

import atexit
import contextlib
import io
import json
import select
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
import zmq

from robots import Robot

from .errors import WbcError

DEFAULT_WEB_PORT = 7000  # meshcat-server's first choice
COLORS = {"com": 0xE6550D, "com_ref": 0x31A354, "cop": 0x3182BD, "force": 0x756BB1, "push": 0xD62728,
          "polygon": 0x222222}
FORCE_SCALE = 0.002  # m per N
SENDER_START_TIMEOUT = 30.0  # s
SERVER_START_TIMEOUT = 30.0  # s
STATUS_PERIOD = 0.5  # wall seconds between refreshes of the status panel
PUSH_SCALE = 0.004
CAMERA_POSITION = (1.2, -2.2, 0.9)
STATUS_WIDTH = 0.7  # m: a 256-pixel canvas, so a 40-pixel font is 0.11 m tall
STATUS_FONT = 40  # px; lines longer than about 12 characters are drawn smaller
STATUS_LINES = 3
STATUS_LINE_SPACING = 0.13  # m
STATUS_OFFSET = (-0.6, 1.0)  # status panel centre: along the camera's right vector, and height [m]
# a controller's markers (StepInfo.markers, k x 3 points): colour, sphere radius [m], points drawn at most
STEP_MARKERS = {"capture": (0xE377C2, 0.025, 1), "foothold": (0x17BECF, 0.035, 1), "cop_target": (0x3182BD, 0.015, 1),
                "com_path": (0x1F77B4, 0.007, 12), "swing_path": (0x2CA02C, 0.007, 12)}
SUPPORT_CORNERS = 8  # two rectangles' hull has at most 8 corners
# a marker's transform while it has nothing to show: shrunk (live), and out of sight below the ground
# (a recording keeps positions and orientations, not scales)
HIDDEN = np.diag([1e-6, 1e-6, 1e-6, 1.0])
HIDDEN[2, 3] = -10.0


class ViewerError(WbcError, RuntimeError):
    """The viewer could not start (port taken, no meshcat server)."""


@dataclass
class Frame:
    """What one displayed frame shows (world coordinates)."""

    q: np.ndarray
    com: np.ndarray | None = None
    com_ref: np.ndarray | None = None
    cop: np.ndarray | None = None
    support: np.ndarray | None = None  # k x 3 polygon corners, in order (None: the last one set)
    markers: dict[str, np.ndarray] = field(default_factory=dict)  # STEP_MARKERS' names: k x 3 points
    forces: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)  # (point, force)
    push: tuple[np.ndarray, np.ndarray] | None = None
    text: str = ""


def _arrow_transform(start: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """Homogeneous transform that maps a unit y-axis cylinder [-0.5, 0.5] onto start → start + vector."""
    length = float(np.linalg.norm(vector))
    T = np.eye(4)
    if length < 1e-9:
        T[:3, :3] *= 1e-6
        T[:3, 3] = start
        return T
    axis = vector / length
    rotation = pin.Quaternion.FromTwoVectors(np.array([0.0, 1.0, 0.0]), axis).toRotationMatrix()
    T[:3, :3] = rotation @ np.diag([1.0, length, 1.0])
    T[:3, 3] = start + 0.5 * vector
    return T


class _Plane:
    """Three.js ``PlaneGeometry`` (in its x-y plane, facing +z), which meshcat-python does not wrap."""

    field = "geometries"

    def __init__(self, width: float, height: float) -> None:
        import uuid

        self.uuid = str(uuid.uuid1())
        self.width, self.height = width, height

    def lower_in_object(self, object_data: dict) -> str:
        object_data.setdefault(self.field, []).append(
            {"uuid": self.uuid, "type": "PlaneGeometry", "width": self.width, "height": self.height})
        return self.uuid

    def intrinsic_transform(self) -> np.ndarray:
        return np.eye(4)


def _end_process(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.kill()


def _start_server(address: str, timeout: float = SERVER_START_TIMEOUT) -> tuple[subprocess.Popen, str, str]:
    """Start :mod:`wbc.meshcat_server` with its web page bound to ``address``; returns the process and
    the zmq and web URLs it prints."""
    # unbuffered (bufsize=0): a line read must not leave the next one in a buffer select() cannot see;
    # stderr to a file, which a long-running server cannot fill as it could a pipe
    errors = tempfile.TemporaryFile()
    proc = subprocess.Popen([sys.executable, "-u", "-m", "wbc.meshcat_server", address], stdout=subprocess.PIPE,
                            stderr=errors, start_new_session=True, bufsize=0)
    atexit.register(_end_process, proc)
    urls: dict[str, str] = {}
    deadline = time.monotonic() + timeout
    while len(urls) < 2:
        ready, _, _ = select.select([proc.stdout], [], [], max(0.0, deadline - time.monotonic()))
        line = proc.stdout.readline().decode().strip() if ready else ""
        if not ready or (not line and proc.poll() is not None):
            _end_process(proc)
            proc.wait(timeout=5)
            errors.seek(0)
            error = errors.read().decode(errors="replace").strip().splitlines()[-1:]
            raise ViewerError(f"the meshcat server on {address} did not start within {timeout:.0f} s"
                              + (f": {error[0]}" if error else ""))
        for key in ("zmq_url", "web_url"):
            if line.startswith(key + "="):
                urls[key] = line.split("=", 1)[1]
    return proc, urls["zmq_url"], urls["web_url"]


def _check_server(zmq_url: str, timeout: float = 2.0) -> None:
    """Raise :class:`ViewerError` unless a meshcat server answers at ``zmq_url``.

    meshcat-python's own connection blocks forever on a dead address.
    """
    if not zmq_url.startswith("tcp://") or ":" not in zmq_url[6:]:
        raise ViewerError(f"a meshcat server address looks like tcp://127.0.0.1:6000, got {zmq_url!r}")
    socket = zmq.Context.instance().socket(zmq.REQ)
    socket.setsockopt(zmq.LINGER, 0)
    try:
        socket.connect(zmq_url)
        socket.send(b"url")
        if not socket.poll(int(timeout * 1000)):
            raise ViewerError(f"no meshcat server answers at {zmq_url} (waited {timeout:.0f} s); start one "
                              "with `meshcat-server`, which prints its zmq_url, or leave the address out")
    except zmq.ZMQError as exc:
        raise ViewerError(f"cannot reach a meshcat server at {zmq_url} ({exc})") from exc
    finally:
        socket.close()


class MeshcatViewer:
    """Draw a robot in Meshcat and follow a run.

    Args:
        robot: the robot (its URDF gives the visual geometry).
        fps: display rate [frames per second of ``clock``].
        record: keep the frames for :meth:`save_html`.
        clock: ``"sim"`` (frames per simulated second: a recording plays back at
            true speed) or ``"wall"`` (frames per wall second: a smooth live view
            whatever the real-time factor). Default: ``"sim"`` when recording.
        zmq_url: an existing meshcat server (``tcp://127.0.0.1:6000``, as
            ``meshcat-server`` prints it): attach to it, clear its scene and
            leave it running at :meth:`close`, so a browser tab survives from
            run to run. None starts a server for this viewer (:mod:`wbc.meshcat_server`),
            its web page bound to ``address``.
        max_forces: contact-force arrows drawn at most.
        address: the interface the web page is served on: 127.0.0.1 (this machine
            only) unless another is asked for (e.g. ``0.0.0.0`` shares it with the network).

    Attributes:
        url: the page to open in a browser.
        note: a remark for the user (e.g. the default port was taken), or "".
    """

    def __init__(self, robot: Robot, fps: float = 30.0, record: bool = False, zmq_url: str | None = None,
                 max_forces: int = 8, clock: str | None = None, address: str = "127.0.0.1") -> None:
        import meshcat
        import meshcat.geometry as g
        from meshcat.animation import Animation
        from pinocchio.visualize import MeshcatVisualizer

        self.g = g
        self.robot = robot
        self.period = 1.0 / fps
        self.record = record
        self.clock = clock or ("sim" if record else "wall")
        if self.clock not in ("sim", "wall"):
            raise ViewerError(f"clock must be 'sim' or 'wall', got {self.clock!r}")
        if self.clock == "wall" and record:
            raise ViewerError("a recording needs clock='sim' (its frames are played back at simulated time)")
        self.server_proc: subprocess.Popen | None = None
        self.note = ""
        if zmq_url is None:  # our own server, its web page bound to ``address``
            self.server_proc, zmq_url, web_url = _start_server(address)
        else:
            _check_server(zmq_url)
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL; the caller decides
                self.vis = meshcat.Visualizer(zmq_url=zmq_url)
        except Exception as exc:
            self.close_server()
            raise ViewerError(f"cannot connect to the meshcat server at {zmq_url} ({exc})") from exc
        if self.server_proc is not None:
            self.url = web_url
            port = int(web_url.split(":")[-1].split("/")[0])
            if port != DEFAULT_WEB_PORT:
                self.note = (f"port {DEFAULT_WEB_PORT} is taken (another meshcat server?), "
                             f"this one serves on port {port}")
            if address not in ("127.0.0.1", "localhost"):
                self.note = (self.note + "; " if self.note else "") + f"the page is served on {address}, not only here"
        else:
            self.url = self.vis.url()
            self.vis.delete()  # the previous run's robot and markers
        visual = robot.visual_model
        if visual is None:
            visual = pin.buildGeomFromUrdf(robot.model, robot.description.urdf, pin.GeometryType.VISUAL,
                                           package_dirs=list(robot.description.package_dirs))
        self.visual_model = visual
        self.visual_data = visual.createData()
        self.data = robot.model.createData()
        self.set_camera()  # first: a browser that connects later gets the camera before the scene
        self.viz = MeshcatVisualizer(robot.model, None, visual)  # visuals only: half the nodes to send
        self.viz.initViewer(viewer=self.vis)
        self.viz.loadViewerModel(rootNodeName=robot.name)
        self._setup_markers(max_forces)
        self._start_sender()
        self.animation = Animation(default_framerate=fps) if record else None
        self.frames = 0
        self._last_time = -np.inf
        self._wall_start = time.perf_counter()
        self._status_time = -np.inf

    def _setup_markers(self, max_forces: int) -> None:
        g, vis = self.g, self.vis
        material = lambda color, opacity=1.0: g.MeshLambertMaterial(color=color, opacity=opacity)  # noqa: E731
        vis["markers/ground"].set_object(g.Box([3.0, 3.0, 0.002]), material(0xDDDDDD, 0.5))
        vis["markers/ground"].set_transform(pin.SE3(np.eye(3), np.array([0, 0, -0.001])).homogeneous)
        vis["markers/com"].set_object(g.Sphere(0.03), material(COLORS["com"]))
        vis["markers/com_ground"].set_object(g.Cylinder(0.004, 0.03), material(COLORS["com"], 0.8))
        vis["markers/com_ref"].set_object(g.Sphere(0.02), material(COLORS["com_ref"], 0.7))
        vis["markers/cop"].set_object(g.Cylinder(0.006, 0.035), material(COLORS["cop"]))
        self.n_forces = max_forces
        for i in range(max_forces):
            vis[f"markers/forces/{i}"].set_object(g.Cylinder(1.0, 0.006), material(COLORS["force"], 0.9))
        vis["markers/push"].set_object(g.Cylinder(1.0, 0.012), material(COLORS["push"]))
        for i in range(SUPPORT_CORNERS):  # corners, not edges: an edge needs a scale, which recordings drop
            vis[f"markers/support/{i}"].set_object(g.Sphere(0.008), material(COLORS["polygon"]))
        self._support: np.ndarray | None = None
        self._step_markers: set[str] = set()  # drawn once a frame first brings them

    def _add_step_markers(self, names) -> None:
        """Create the objects of a controller's markers on first use (a standing run has none)."""
        g = self.g
        for name in names:
            if name in self._step_markers or name not in STEP_MARKERS:
                continue
            color, radius, count = STEP_MARKERS[name]
            for i in range(count):
                path = f"markers/step/{name}/{i}"
                self.vis[path].set_object(g.Sphere(radius), g.MeshLambertMaterial(color=color, opacity=0.85))
                if self.animation is not None and self.frames:  # hidden in the recording until now
                    for frame in sorted({0, self.frames - 1}):
                        with self.animation.at_frame(self.vis, frame) as target:
                            target[path].set_transform(HIDDEN)
            self._step_markers.add(name)

    def set_camera(self, position=CAMERA_POSITION) -> None:
        """Put the camera at ``position`` (world frame, metres).

        Meshcat's orbit controls always look at the world origin (this version
        has no target setting); the default position sees the robot from its
        right, a little ahead and above, so a sagittal push crosses the picture
        from left to right.
        """
        x, y, z = (float(c) for c in position)
        self.camera = np.array([x, y, z])
        # the camera node is in Three.js's y-up frame: (x, y, z)_world = (x, -z, y)_three
        self.vis["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])
        # meshcat redraws on a transform, not on a property change
        self.vis["/Grid"].set_transform(np.eye(4))

    def _now(self, t: float) -> float:
        return t if self.clock == "sim" else time.perf_counter()

    def due(self, t: float) -> bool:
        """True when a frame is due at simulated time t (display rate on the viewer's clock)."""
        return self._now(t) - self._last_time >= self.period - 1e-9

    def show(self, t: float, frame: Frame) -> None:
        """Display (and record) one frame if it is due."""
        if not self.due(t):
            return
        self._last_time = self._now(t)
        transforms = self._transforms(frame)
        if self.animation is not None:
            with self.animation.at_frame(self.vis, self.frames) as target:
                for path, T in transforms.items():
                    target[path].set_transform(T)
        self.frames += 1
        now = time.perf_counter()
        status = None
        if now - self._status_time >= STATUS_PERIOD:
            self._status_time = now
            rate = t / (now - self._wall_start) if now > self._wall_start else 0.0
            status = f"t = {t:4.2f} s\n{rate:4.2f} x real time\n{frame.text}"
        self._post(transforms)
        if status is not None:  # three nodes every half second: sent from here
            self.set_status(status)

    def _start_sender(self) -> None:
        """The sender subprocess (:mod:`wbc.meshcat_sender`) and the PAIR socket that feeds it."""
        self._pair = zmq.Context.instance().socket(zmq.PAIR)
        self._pair.setsockopt(zmq.LINGER, 0)
        self._pair.setsockopt(zmq.SNDHWM, 1)
        self._pair.bind("tcp://127.0.0.1:*")
        endpoint = self._pair.getsockopt_string(zmq.LAST_ENDPOINT)
        self._progress = (0, 0.0, 0.0)  # frames sent, first and last send times
        self._sender = subprocess.Popen([sys.executable, "-m", "wbc.meshcat_sender", self.vis.window.zmq_url, endpoint])
        atexit.register(_end_process, self._sender)  # and the sender ends itself if this process dies
        if not self._pair.poll(int(SENDER_START_TIMEOUT * 1000)) or self._pair.recv() != b"ready":
            self.close()
            raise ViewerError(f"the viewer's sender process did not start within {SENDER_START_TIMEOUT:.0f} s")

    def _post(self, transforms: dict[str, np.ndarray]) -> None:
        """Hand a frame to the sender without waiting; it is dropped if the last one is still queued."""
        paths = json.dumps(list(transforms)).encode()
        matrices = np.ascontiguousarray(np.array(list(transforms.values()), dtype=np.float64))
        with contextlib.suppress(zmq.Again):
            self._pair.send_multipart([paths, matrices.tobytes()], zmq.NOBLOCK)
        self._drain()

    def _drain(self, until: bytes | None = None, timeout: float = 0.0) -> bool:
        """Read the sender's reports (frame counts); with ``until``, wait for that one."""
        while self._pair.poll(int(timeout * 1000) if until else 0):
            message = self._pair.recv()
            if message.startswith(b"sent "):
                count, first, last = message.split()[1:]
                self._progress = (int(count), float(first), float(last))
            elif message == until:
                return True
        return False

    def _transforms(self, frame: Frame) -> dict[str, np.ndarray]:
        model = self.robot.model
        pin.forwardKinematics(model, self.data, frame.q)
        pin.updateGeometryPlacements(model, self.data, self.visual_model, self.visual_data)
        out = {}
        for i, geom in enumerate(self.visual_model.geometryObjects):
            T = self.visual_data.oMg[i].homogeneous.copy()
            T[:3, :3] = T[:3, :3] @ np.diag(geom.meshScale)
            out[self.viz.getViewerNodeName(geom, pin.GeometryType.VISUAL)] = T
        hidden = HIDDEN

        def at(point, rotate_to_z=False):
            T = np.eye(4)
            if rotate_to_z:  # meshcat cylinders are along y
                T[:3, :3] = pin.rpy.rpyToMatrix(np.pi / 2, 0, 0)
            T[:3, 3] = point
            return T

        out["markers/com"] = at(frame.com) if frame.com is not None else hidden
        out["markers/com_ground"] = at([frame.com[0], frame.com[1], 0.0], True) if frame.com is not None else hidden
        out["markers/com_ref"] = at(frame.com_ref) if frame.com_ref is not None else hidden
        out["markers/cop"] = at(frame.cop, True) if frame.cop is not None and np.all(np.isfinite(frame.cop)) else hidden
        for i in range(self.n_forces):
            if i < len(frame.forces):
                point, force = frame.forces[i]
                out[f"markers/forces/{i}"] = _arrow_transform(np.asarray(point), FORCE_SCALE * np.asarray(force))
            else:
                out[f"markers/forces/{i}"] = hidden
        if frame.push is not None:
            point, force = frame.push
            out["markers/push"] = _arrow_transform(np.asarray(point) - PUSH_SCALE * np.asarray(force),
                                                   PUSH_SCALE * np.asarray(force))
        else:
            out["markers/push"] = hidden
        if frame.support is not None:
            self._support = np.asarray(frame.support, float)
        corners = self._support if self._support is not None else np.zeros((0, 3))
        for i in range(SUPPORT_CORNERS):
            out[f"markers/support/{i}"] = at(corners[i]) if i < len(corners) else hidden
        self._add_step_markers(frame.markers)
        for name in self._step_markers:
            count = STEP_MARKERS[name][2]
            points = np.asarray(frame.markers.get(name, np.zeros((0, 3))), float).reshape(-1, 3)
            if len(points) > count:  # a longer curve: evenly spaced samples of it
                points = points[np.linspace(0, len(points) - 1, count).round().astype(int)]
            for i in range(count):
                out[f"markers/step/{name}/{i}"] = at(points[i]) if i < len(points) and np.all(np.isfinite(points[i])) else hidden
        return out

    def set_status(self, text: str) -> None:
        """Show text (one panel per line) beside the robot, facing the default camera.

        Meshcat has no overlay text; its viewer draws a ``_text`` texture on a
        256-pixel canvas in the browser (the font shrinks until the line fits),
        which goes on a plane here. PNG image textures do not render in
        meshcat 0.3.2's viewer, so the text cannot be rasterised here instead.
        """
        g = self.g
        lines = text.split("\n")[:STATUS_LINES]
        for i in range(STATUS_LINES):
            node = self.vis[f"markers/status/{i}"]
            if i >= len(lines) or not lines[i]:
                node.delete()
                continue
            texture = g.GenericTexture({"type": "_text", "text": lines[i], "font_size": STATUS_FONT, "font_face": "sans-serif"})
            # alphaTest: the canvas's empty pixels neither draw nor hide the line below
            material = g.MeshBasicMaterial(map=texture, transparent=True, alphaTest=0.3)
            node.set_object(_Plane(STATUS_WIDTH, STATUS_WIDTH), material)
            node.set_transform(self._status_placement(i))

    def _status_placement(self, line: int) -> np.ndarray:
        """Upright panel facing the camera, left of the robot and above its pelvis as the camera sees it."""
        back = np.array([-self.camera[0], -self.camera[1], 0.0])  # from the camera towards the origin
        back /= np.linalg.norm(back)
        right = np.cross(back, [0.0, 0.0, 1.0])
        T = np.eye(4)
        T[:3, :3] = np.column_stack([right, [0.0, 0.0, 1.0], -back])  # a plane's normal is its z axis
        T[:3, 3] = STATUS_OFFSET[0] * right + [0.0, 0.0, STATUS_OFFSET[1] - STATUS_LINE_SPACING * line]
        return T

    def set_support_polygon(self, corners: np.ndarray) -> None:
        """The support polygon (k x 3 corners in order, at most :data:`SUPPORT_CORNERS`) drawn from the
        next frame on, until a frame brings its own."""
        corners = np.asarray(corners, float)
        if corners.ndim != 2 or corners.shape[1] != 3 or not 2 <= len(corners) <= SUPPORT_CORNERS:
            raise ViewerError(f"a support polygon is 2 to {SUPPORT_CORNERS} corners (k x 3), got shape {corners.shape}")
        self._support = corners

    def displayed_fps(self) -> float | None:
        """Frames actually sent to Meshcat per wall-clock second."""
        if self._sender.poll() is None:
            self._drain()
        count, first, last = self._progress
        if count < 2 or last <= first:
            return None
        return (count - 1) / (last - first)

    def _stop_sender(self) -> None:
        """Let the sender send what is queued, then end it."""
        if self._sender.poll() is None:
            if self._pair.poll(5000, zmq.POLLOUT):
                self._pair.send(b"stop")
                self._drain(until=b"stopped", timeout=10.0)
            try:
                self._sender.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._sender.kill()

    def save_html(self, path: str) -> str:
        """Write the recorded run as a self-contained HTML animation.

        The text panel is left out: Meshcat animates transforms, not textures, so
        it would show the last status over the whole playback.
        """
        if self.animation is None:
            raise ViewerError("this viewer was not recording: create it with record=True")
        self._stop_sender()
        self.vis["markers/status"].delete()
        self.vis.set_animation(self.animation, play=True, repetitions=1)
        html = self.vis.static_html()
        with open(path, "w") as f:
            f.write(html)
        return path

    def close(self) -> None:
        """Stop sending and end the meshcat server this viewer started (if any)."""
        self._stop_sender()
        self.close_server()

    def close_server(self) -> None:
        """End the meshcat server this viewer started (if any)."""
        proc = self.server_proc
        if proc is not None and proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                proc.kill()

    def __enter__(self) -> "MeshcatViewer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
