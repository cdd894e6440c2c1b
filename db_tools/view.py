"""A live view of what the operator's hand is doing (docs/viewer.md), in
Rerun: the estimated hand as a 3D skeleton coloured by each joint's spread
(how little the view says of it), the spreads over time, the robot hand
from its URDF at the joints the board commands, the 64x64 silhouette when
hp_wrist sends it ([json] silhouette = yes), the status.

Input: hp_wrist's JSON lines (`--udp :PORT`, or a file or - for stdin), or
a session log (`--log FILE`, read through `hp_wrist --replay`: the pose and
the commands; a channel named after a robot joint drives that joint).
Output: the native viewer (`--spawn`, the default), a web viewer
(`--web PORT`), or an .rrd file (`--save FILE`, headless), which
`render_png` draws to a picture without a viewer.

Rerun's viewer can send anonymous usage data; this module turns it off for
the viewers it starts (RERUN_ANALYTICS=false in their environment) unless
`usage_data=True` (`--usage-data`). `rerun analytics disable` turns it off
for every use. Needs the viewer extra (pip install .[viewer]).
"""
import base64
import csv
import io
import json
import os
import socket
import subprocess
from pathlib import Path

import numpy as np

from . import keypoints as kpts

FINGERS = {"thumb": [0, 1, 2, 3, 4], "index": [0, 5, 6, 7, 8], "middle": [0, 9, 10, 11, 12],
           "ring": [0, 13, 14, 15, 16], "little": [0, 17, 18, 19, 20]}
COLOURS = {"thumb": (230, 90, 60), "index": (240, 190, 40), "middle": (80, 190, 90), "ring": (60, 150, 230),
           "little": (170, 90, 220)}
# keypoint -> the joint (spec order) whose spread colours it: the joint at that point
KEYPOINT_JOINT = {1: 0, 2: 2, 3: 3, 5: 4, 6: 6, 7: 7, 9: 8, 10: 10, 11: 11, 13: 12, 14: 14, 15: 15, 17: 16,
                  18: 18, 19: 19}
ROBOT_OFFSET = (0.0, 0.0, -0.25)  # m: the robot hand drawn beside the human one


class ViewerError(RuntimeError):
    pass


def _rerun():
    try:
        import rerun as rr
    except ImportError:
        raise ViewerError("the viewer needs Rerun: pip install 'libhandpose-db-tools[viewer]' "
                          "(or pip install rerun-sdk)")
    return rr


def spread_colour(deg):
    """Green for a joint the view pins down (spread 0), red at 20 degrees and more."""
    a = min(max(deg / 20.0, 0.0), 1.0)
    return (int(60 + 195 * a), int(200 - 150 * a), 60)


def silhouette_image(b64):
    """The 64x64 silhouette (uint8 0/255) of hp_wrist's base64 field."""
    raw = np.frombuffer(base64.b64decode(b64), np.uint8)
    if raw.size != 512:
        raise ValueError("a silhouette is 512 bytes")
    return np.unpackbits(raw, bitorder="little").reshape(64, 64) * np.uint8(255)


class RobotModel:
    """A robot hand's URDF (through a db_tools retarget config) drawn as
    segments between its joints and link frames, at given joint angles."""

    def __init__(self, config):
        from . import retarget
        self.rt = retarget.VectorRetargeting(retarget.load_config(config))
        self.name = self.rt.cfg.name
        m = self.rt.model
        self.tips = [f for f in range(m.nframes) if m.frames[f].name in set(self.rt.cfg.task_links)]

    def segments(self, joints_deg):
        """[(from, to)] in metres, for {joint name: degrees} (missing: the middle of its range)."""
        pin, m, d = self.rt.pin, self.rt.model, self.rt.data
        q = self.rt.rest.astype(float).copy()
        for name, v in joints_deg.items():
            if name in self.rt.pin_names:
                q[self.rt.pin_names.index(name)] = np.radians(v)
        pin.forwardKinematics(m, d, q)
        pin.updateFramePlacements(m, d)
        segs = [(d.oMi[m.parents[i]].translation.copy(), d.oMi[i].translation.copy()) for i in range(1, m.njoints)]
        segs += [(d.oMi[m.frames[f].parentJoint].translation.copy(), d.oMf[f].translation.copy()) for f in self.tips]
        return segs


class Viewer:
    """One Rerun recording fed message by message (hp_wrist's JSON lines)."""

    def __init__(self, robot_config=None, save=None, spawn=False, web_port=None, usage_data=False,
                 app_id="libhandpose"):
        rr = self.rr = _rerun()
        if not usage_data:
            os.environ["RERUN_ANALYTICS"] = "false"  # the viewers started from here inherit it
        self.robot = RobotModel(robot_config) if robot_config else None
        self.stream = rr.RecordingStream(app_id)
        if save:
            self.stream.save(str(save))
        elif web_port is not None:
            uri = self.stream.serve_grpc()
            rr.serve_web_viewer(web_port=web_port, open_browser=False, connect_to=uri)
        elif spawn:
            self.stream.spawn()
        self.stream.log("hand", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        if self.robot:
            self.stream.log("robot", rr.Transform3D(translation=ROBOT_OFFSET), static=True)
        self.last_status = None
        self.frames = 0

    def frame(self, msg):
        rr, s = self.rr, self.stream
        s.set_time("frame", sequence=int(msg.get("frame", self.frames)))
        if "t" in msg:
            s.set_time("capture", duration=float(msg["t"]))
        status = msg.get("status", "?")
        if status != self.last_status:
            s.log("status", rr.TextLog(f"{status} (db entry {msg.get('db_index', -1)})"))
            self.last_status = status
        pose = msg.get("pose")
        if pose is not None:
            spread = msg.get("spread") or [0.0] * 20
            self._hand(pose, spread)
        if "silhouette" in msg:
            s.log("silhouette", rr.Image(silhouette_image(msg["silhouette"])))
        joints = dict(msg.get("robot") or {})
        if not joints and self.robot:  # a session log: channels named after the robot's joints
            joints = {k: v for k, v in (msg.get("channels") or {}).items() if k in self.robot.rt.names}
        if self.robot and joints:
            segs = self.robot.segments(joints)
            s.log("robot/links", rr.LineStrips3D([np.array(g) for g in segs], radii=0.002,
                                                 colors=[(200, 200, 210)] * len(segs)))
            for name, v in joints.items():
                s.log(f"robot_joints/{name}", rr.Scalars(float(v)))
        for name, v in (msg.get("channels") or {}).items():
            s.log(f"channels/{name}", rr.Scalars(float(v)))
        self.frames += 1

    def _hand(self, pose, spread):
        rr, s = self.rr, self.stream
        kp = kpts.keypoints(np.asarray(pose, float))
        s.log("hand/bones", rr.LineStrips3D([kp[i] for i in FINGERS.values()], radii=0.002,
                                            colors=list(COLOURS.values()), labels=list(FINGERS)))
        cols = [spread_colour(spread[KEYPOINT_JOINT[k]]) if k in KEYPOINT_JOINT else (200, 200, 200)
                for k in range(21)]
        s.log("hand/joints", rr.Points3D(kp, radii=0.004, colors=cols))
        s.log("spread", rr.BarChart(np.asarray(spread, float)))
        for k, v in enumerate(spread):
            s.log(f"spread_deg/{kpts.hm.JOINTS[k]}", rr.Scalars(float(v)))

    def close(self):
        self.stream.flush()
        self.stream.disconnect()


def json_lines(path):
    """Messages of a file of JSON lines (or - for stdin)."""
    import sys
    f = sys.stdin if str(path) == "-" else open(path)
    with f:
        for line in f:
            line = line.strip()
            if line.startswith("{"):
                yield json.loads(line)


def udp_lines(addr, frames=None, timeout=None):
    """Messages arriving as UDP datagrams on addr (":PORT" or "HOST:PORT")."""
    host, _, port = addr.rpartition(":")
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind((host or "0.0.0.0", int(port)))
    sock.settimeout(timeout)
    n = 0
    try:
        while frames is None or n < frames:
            try:
                data = sock.recv(65536)
            except socket.timeout:
                return
            try:
                yield json.loads(data)
                n += 1
            except ValueError:
                continue  # not one of hp_wrist's lines
    finally:
        sock.close()


def log_lines(log, hp_wrist, config=None):
    """Messages of a session log, through `hp_wrist --replay` (docs/session-log.md)."""
    cmd = [str(hp_wrist)] + (["--config", str(config)] if config else []) + ["--replay", str(log)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise ViewerError(f"{' '.join(cmd)}: {r.stderr.strip()}")
    rows = csv.reader(io.StringIO(r.stdout))
    head = next(rows, None) or []
    joints = kpts.hm.JOINTS
    first = head.index(joints[0]) if joints[0] in head else None
    for row in rows:
        rec = dict(zip(head, row))
        msg = {"t": float(rec["t_capture_s"]), "frame": int(rec["frame"]), "status": rec["status"],
               "db_index": int(rec["db_index"])}
        if first is not None and row[first] != "":
            msg["pose"] = [float(row[first + k]) for k in range(20)]
        msg["channels"] = {h: float(v) for h, v in zip(head[first + 20:], row[first + 20:])} if first else {}
        yield msg


def rrd_entities(path):
    """{entity path: [pyarrow RecordBatch]} of an .rrd file (what a viewer would load)."""
    _rerun()
    from rerun.chunk import RrdReader
    out = {}
    for chunk in RrdReader(path).stream():
        out.setdefault(chunk.entity_path, []).append(chunk.to_record_batch())
    return out


def _last(batches, column):
    """The last row's value of column among an entity's batches (None without)."""
    for b in reversed(batches):
        if column in b.schema.names and b.num_rows:
            v = b.column(column).to_pylist()[-1]
            if v is not None:
                return v
    return None


def render_png(rrd, png, title=None):
    """The .rrd's last frame drawn as the viewer shows it: the hand
    skeleton coloured by spread, the robot hand, the silhouette and the
    spreads (matplotlib; no viewer, no GPU). Returns which of those the
    recording had ({"hand": bool, "robot": ..., "silhouette": ..., "spread":
    ...}); a panel without is labelled with what would fill it."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    e = rrd_entities(rrd)
    fig = plt.figure(figsize=(12, 7.5))
    ax = fig.add_subplot(2, 3, (1, 4), projection="3d")
    strips = _last(e.get("/hand/bones", []), "LineStrips3D:strips") or []
    for (name, col), strip in zip(COLOURS.items(), strips):
        p = np.array(strip)
        ax.plot(p[:, 0], p[:, 1], p[:, 2], color=np.array(col) / 255, lw=3, label=name)
    pts = _last(e.get("/hand/joints", []), "Points3D:positions")
    cols = _last(e.get("/hand/joints", []), "Points3D:colors")
    if pts:
        p = np.array(pts)
        c = [((v >> 24) & 255, (v >> 16) & 255, (v >> 8) & 255) for v in cols] if cols else None
        ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=40, c=np.array(c) / 255 if c else "k", depthshade=False)
    ax.set_title("estimated hand (MANO wrist frame, m)\njoints: green = pinned down, red = guessed")
    ax.legend(loc="upper left", fontsize=7)
    ax.view_init(elev=20, azim=-60)
    ax2 = fig.add_subplot(2, 3, (2, 5), projection="3d")
    links = _last(e.get("/robot/links", []), "LineStrips3D:strips") or []
    for strip in links:
        p = np.array(strip)
        ax2.plot(p[:, 0], p[:, 1], p[:, 2], color="0.35", lw=2.5)
    if not links:  # say why the panel is empty rather than draw nothing
        ax2.text2D(0.5, 0.5, "no robot in this recording\n(--robot CONFIG.yml draws one)", ha="center",
                   va="center", transform=ax2.transAxes)
    ax2.set_title("robot hand at the commanded joints (URDF)")
    ax2.view_init(elev=20, azim=-60)
    for a in (ax, ax2) if links else (ax,):
        lim = np.array([a.get_xlim3d(), a.get_ylim3d(), a.get_zlim3d()])
        c, r = lim.mean(axis=1), (lim[:, 1] - lim[:, 0]).max() / 2
        a.set_xlim3d(c[0] - r, c[0] + r), a.set_ylim3d(c[1] - r, c[1] + r), a.set_zlim3d(c[2] - r, c[2] + r)
    ax3 = fig.add_subplot(2, 3, 3)
    buf = _last(e.get("/silhouette", []), "Image:buffer")
    if buf is not None:
        ax3.imshow(np.array(buf, np.uint8).reshape(64, 64), cmap="gray", interpolation="nearest")
    else:
        ax3.text(0.5, 0.5, "no silhouette in this recording\n(hp_wrist sends it with\n[json] silhouette = yes)",
                 ha="center", va="center", transform=ax3.transAxes)
    ax3.set_title("64x64 silhouette")
    ax3.axis("off")
    ax4 = fig.add_subplot(2, 3, 6)
    spread = [_last(e.get(f"/spread_deg/{n}", []), "Scalars:scalars") for n in kpts.hm.JOINTS]
    if all(x is not None for x in spread):
        v = np.array(spread, float).reshape(-1)
        ax4.bar(range(len(v)), v, color=[np.array(spread_colour(x)) / 255 for x in v])
        ax4.set_xticks(range(len(v)), [n.replace("_flex", "").replace("_", " ") for n in kpts.hm.JOINTS],
                       rotation=90, fontsize=6)
    ax4.set_ylabel("spread, deg")
    ax4.set_title("per-joint spread (confidence)")
    status = _last(e.get("/status", []), "TextLog:text")
    status = status[0] if isinstance(status, list) and status else status
    fig.suptitle(title or f"db_tools view: {Path(rrd).name}" + (f" - {status}" if status else ""))
    fig.tight_layout(rect=(0, 0, 1, 0.95))  # room for the title
    fig.savefig(png, dpi=90)
    plt.close(fig)
    return {"hand": bool(strips), "robot": bool(links), "silhouette": buf is not None,
            "spread": all(x is not None for x in spread)}
