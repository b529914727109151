"""The point robot of config/demo.toml in Python: what the arm would report for a command.

It plays the arm beside the wrt_selector in the tests: given the true box pose, it runs the
command's probe (a straight guarded move in the box's frame, placed at the command's estimated
pose) against the true footprint and answers with the ContactObservation the Rust side reads
(touched flag of sensor `tip`, distance travelled as joint `probe_travel`).
"""

import math
import tomllib

from conftest import ROOT
from wrt_msgs.msg import ContactObservation

TRAVEL_JOINT = "probe_travel"
TIP_SENSOR = "tip"


def load(path=ROOT / "config/demo.toml"):
    with open(path, "rb") as f:
        return tomllib.load(f)


def axis(cfg, centre):
    """(first, step, count) of a grid axis, as wrt::belief::Axis builds it (no wrapping)."""
    half = round(cfg["half_extent"] / cfg["resolution"])
    return centre - half * cfg["resolution"], cfg["resolution"], 2 * half + 1


def grid(scenario):
    g = scenario["grid"]
    n = g["nominal"]
    return axis(g["x"], n["x"]), axis(g["y"], n["y"]), axis(g["theta"], n["theta"])


def cell_of(scenario, pose):
    """The flat index of the cell containing `pose` (x, y, theta)."""
    idx = []
    for (first, step, n), v in zip(grid(scenario), pose):
        i = round((v - first) / step)
        assert 0 <= i < n, f"{pose} is off the grid"
        idx.append(i)
    (_, _, nx), (_, _, ny), (_, _, nt) = grid(scenario)
    return (idx[0] * ny + idx[1]) * nt + idx[2]


def centre(scenario, cell):
    (x0, dx, _), (y0, dy, ny), (t0, dt, nt) = grid(scenario)
    ix, rest = divmod(cell, ny * nt)
    iy, it = divmod(rest, nt)
    return x0 + ix * dx, y0 + iy * dy, t0 + it * dt


def run_probe(scenario, name, estimate, true_pose):
    """(outcome, distance): the probe `name` placed at `estimate`, run with the box at
    `true_pose`."""
    probe = next(p for p in scenario["probes"] if p["name"] == name)
    sx, sy = (s / 2 for s in scenario["world"]["size"])
    ex, ey, et = estimate
    tx, ty, tt = true_pose
    # start and direction in the world, then in the true box's frame
    px, py = probe["start"]
    wx = ex + math.cos(et) * px - math.sin(et) * py
    wy = ey + math.sin(et) * px + math.cos(et) * py
    dx, dy = probe["direction"]
    norm = math.hypot(dx, dy)
    dx, dy = dx / norm, dy / norm
    wdx, wdy = math.cos(et) * dx - math.sin(et) * dy, math.sin(et) * dx + math.cos(et) * dy
    c, s = math.cos(-tt), math.sin(-tt)
    bx, by = c * (wx - tx) - s * (wy - ty), s * (wx - tx) + c * (wy - ty)
    bdx, bdy = c * wdx - s * wdy, s * wdx + c * wdy
    if abs(bx) < sx and abs(by) < sy:
        return ContactObservation.OUTCOME_FAILED, probe["length"]
    lo, hi = 0.0, probe["length"]
    for p, d, half in ((bx, bdx, sx), (by, bdy, sy)):
        if abs(d) < 1e-12:
            if abs(p) > half:
                return ContactObservation.OUTCOME_COMPLETED, probe["length"]
            continue
        a, b = (-half - p) / d, (half - p) / d
        lo, hi = max(lo, min(a, b)), min(hi, max(a, b))
    if lo <= hi:
        return ContactObservation.OUTCOME_CONTACT, lo
    return ContactObservation.OUTCOME_COMPLETED, probe["length"]


def answer(scenario, command, true_pose):
    """The ContactObservation the point robot reports for `command`."""
    e = command.estimated_pose
    outcome, distance = run_probe(scenario, command.wrt_name, (e.x, e.y, e.theta), true_pose)
    m = ContactObservation()
    m.header.frame_id = "wam/base_link"
    m.command_id = command.command_id
    m.outcome = outcome
    m.joint_names = [TRAVEL_JOINT]
    m.joint_positions = [distance]
    m.sensor_names = [TIP_SENSOR]
    touched = outcome == ContactObservation.OUTCOME_CONTACT
    m.touched = [touched]
    m.forces = [1.0 if touched else 0.0]
    return m
