"""Interoperation with an independent DDS: Eclipse Cyclone DDS (the `cyclonedds` package)
publishes a robot's inputs with ROS 2's type and topic names (`rt/scan`, `rt/odom`,
`rt/goal_pose`, `rt/people`) and reads back the `geometry_msgs/Twist` that socnav-ros's
nodes publish on `rt/cmd_vel`.

Both sides stay on 127.0.0.1: Cyclone through CYCLONEDDS_URI (the loopback interface, no
multicast, the peer 127.0.0.1), socnav-ros through `loopback_only = true`.

usage: cyclone_interop.py BINARY REPO_ROOT DOMAIN
"""

import math
import os
import signal
import subprocess
import sys
import tempfile
import time

DOMAIN = int(sys.argv[3]) if len(sys.argv) > 3 else 77
os.environ["CYCLONEDDS_URI"] = (
    "<CycloneDDS><Domain id='any'><General><Interfaces>"
    "<NetworkInterface address='127.0.0.1'/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>"
    "<Peers><Peer address='127.0.0.1'/></Peers></Discovery></Domain></CycloneDDS>"
)

from cyclonedds.core import Policy, Qos  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

sys.path.insert(0, os.path.dirname(__file__))
from ros_types import (  # noqa: E402
    Header, LaserScan, Odometry, People, Person, Point, Pose, PoseStamped, Quaternion, Time, Twist,
)

BIN, ROOT = sys.argv[1], sys.argv[2]
XCDR1 = Policy.DataRepresentation(use_cdrv0_representation=True)
RELIABLE = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(10), XCDR1)
BEST_EFFORT = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(10), XCDR1)
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what, flush=True)
    if not ok:
        failures.append(what)


def stamp():
    t = time.time()
    return Time(sec=int(t), nanosec=int((t % 1) * 1e9))


def pose(x, y, yaw):
    return Pose(position=Point(x=x, y=y), orientation=Quaternion(z=math.sin(yaw / 2), w=math.cos(yaw / 2)))


def odometry(x, y, yaw):
    o = Odometry(header=Header(stamp=stamp(), frame_id="odom"), child_frame_id="base_link")
    o.pose.pose = pose(x, y, yaw)
    return o


def goal(x, y, frame="odom"):
    return PoseStamped(header=Header(stamp=stamp(), frame_id=frame), pose=pose(x, y, 0.0))


def scan(value):
    n = 360
    inc = 2 * math.pi / n
    return LaserScan(
        header=Header(stamp=stamp(), frame_id="base_link"),
        angle_min=-math.pi, angle_max=-math.pi + inc * (n - 1), angle_increment=inc,
        range_min=0.0, range_max=10.0, ranges=[value] * n,
    )


def node(kind, args, cfg, log):
    return subprocess.Popen([BIN, kind, *args, "--config", cfg], stderr=log)


def collect(reader, publish, want, seconds=30.0):
    """Publishes inputs every 0.1 s until a Twist satisfying `want` comes back."""
    end = time.time() + seconds
    seen = []
    while time.time() < end:
        publish()
        time.sleep(0.1)
        for t in reader.take(N=100):
            seen.append(t)
            if want(t):
                return t, seen
    return None, seen


def show(t):
    return "None" if t is None else f"linear=({t.linear.x:.4f}, {t.linear.y:.4f}) angular.z={t.angular.z:.4f}"


def main():
    tmp = tempfile.mkdtemp(prefix="socnav-ros-interop-")
    cfg = os.path.join(tmp, "node.toml")
    with open(cfg, "w") as f:
        f.write(f"domain_id = {DOMAIN}\nloopback_only = true\n[rates]\nstale_after_s = 2.0\n")
    dp = DomainParticipant(DOMAIN)
    w_odom = DataWriter(dp, Topic(dp, "rt/odom", Odometry), qos=BEST_EFFORT)
    w_goal = DataWriter(dp, Topic(dp, "rt/goal_pose", PoseStamped), qos=RELIABLE)
    w_scan = DataWriter(dp, Topic(dp, "rt/scan", LaserScan), qos=BEST_EFFORT)
    w_people = DataWriter(dp, Topic(dp, "rt/people", People), qos=BEST_EFFORT)
    r_cmd = DataReader(dp, Topic(dp, "rt/cmd_vel", Twist), qos=RELIABLE)

    log = open(os.path.join(tmp, "goal.err"), "w")
    p = node("goal", ["--model", f"{ROOT}/models/goal-dqn.safetensors", "--map", f"{ROOT}/maps/open.toml"], cfg, log)
    t0 = time.time()

    def frame(gx, gy, value=5.0, frame_id="odom"):
        def go():
            w_odom.write(odometry(0.0, 0.0, 0.0))
            w_goal.write(goal(gx, gy, frame_id))
            w_scan.write(scan(value))
        return go

    t, seen = collect(r_cmd, frame(4.0, 0.0), lambda t: t.linear.x > 0.0)
    check(t is not None and abs(t.angular.z) <= 2.0 and t.linear.x <= 1.0,
          f"goal node: goal 4 m ahead in free space -> {show(t)} (after {len(seen)} twists, {time.time() - t0:.1f} s)")
    t, seen = collect(r_cmd, frame(0.0, 3.0), lambda t: t.angular.z > 0.1)
    check(t is not None, f"goal node: goal 3 m to the left -> turns left: {show(t)}")
    t, seen = collect(r_cmd, frame(4.0, 0.0, float("nan")),
                      lambda t: (t.linear.x, t.linear.y, t.angular.z) == (0.0, 0.0, 0.0))
    check(t is not None, f"goal node: an all-NaN scan -> zero twist: {show(t)}")
    t, seen = collect(r_cmd, frame(4.0, 0.0, frame_id="map"),
                      lambda t: (t.linear.x, t.angular.z) == (0.0, 0.0), seconds=10.0)
    check(t is not None, f"goal node: a goal in frame 'map' -> stop: {show(t)}")
    r_cmd.take(N=1000)
    p.send_signal(signal.SIGTERM)
    code = p.wait(timeout=20)
    time.sleep(0.5)
    last = r_cmd.take(N=1000)
    check(code == 0 and last and last[-1].linear.x == 0.0 and last[-1].angular.z == 0.0,
          f"goal node: SIGTERM -> exit {code}, last twist {show(last[-1] if last else None)}")
    log.close()
    err = open(os.path.join(tmp, "goal.err")).read()
    check("no usable" in err and '"map"' in err, "goal node: stderr reports the NaN scan and the map-frame goal")

    log = open(os.path.join(tmp, "crowd.err"), "w")
    p = node("crowd", ["--policy", "sarl", "--model", f"{ROOT}/models/sarl.safetensors"], cfg, log)

    def crowd():
        w_odom.write(odometry(0.0, -4.0, math.pi / 2))
        w_goal.write(goal(0.0, 4.0))
        h = Person(name="p0", position=Point(x=3.0, y=0.0), velocity=Point(x=-0.5, y=0.0))
        w_people.write(People(header=Header(stamp=stamp(), frame_id="odom"), people=[h]))

    t, seen = collect(r_cmd, crowd, lambda t: t.linear.x > 0.1)
    check(t is not None and math.hypot(t.linear.x, t.linear.y) <= 1.0 + 1e-9,
          f"crowd node (SARL): goal 8 m ahead, one person crossing -> {show(t)}")
    p.send_signal(signal.SIGTERM)
    code = p.wait(timeout=20)
    check(code == 0, f"crowd node: SIGTERM -> exit {code}")
    log.close()
    print(f"{6 + 2 - len(failures)} passed, {len(failures)} failed", flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
