#!/usr/bin/env bash
# The route a ROS developer takes: the committed repository in a new catkin workspace, built and
# installed with Debian's /usr/bin/python3 (no .venv, no `make setup`), then fastorient.launch run
# from the install space answering frames (`make check-install`).
#
#   bash test/install_check.sh [WORKDIR]      (default: a fresh mktemp directory)
#
# Needs the package.xml dependencies from Debian (the Makefile's APT_PACKAGES plus python3-numpy
# and python3-opencv); nothing from PyPI: fastorient_node needs no pybullet.
set -euo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
WORK=${1:-$(mktemp -d /tmp/fastorient-ws-XXXX)}
WS=$WORK/ws
echo "== workspace $WS (from the committed HEAD of $REPO)"
rm -rf "$WS" && mkdir -p "$WS/src"
git -C "$REPO" archive --format=tar --prefix=fastorient/ HEAD | tar -x -C "$WS/src"
# control_msgs is not packaged by Debian: the repository's copy is a package of its own.
if ! env -i /usr/bin/python3 -c 'import control_msgs.msg' 2>/dev/null; then
  ln -s fastorient/vendor/control_msgs "$WS/src/control_msgs"
fi
CLEAN=(env -i HOME="$HOME" PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8)
cd "$WS"
"${CLEAN[@]}" bash -c "catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release install" \
  > "$WORK/build.log" 2>&1 || { tail -n 40 "$WORK/build.log"; exit 1; }
echo "== built and installed: $(ls "$WS/install/lib/fastorient" | tr '\n' ' ')"
test -z "$(find "$WS/src/fastorient/src" -name '*.so')" || { echo "a compiled module was written into src/"; exit 1; }
for f in "$WS"/install/lib/fastorient/*; do
  [ "$(head -1 "$f")" = "#!/usr/bin/python3" ] || { echo "$f starts with $(head -1 "$f")"; exit 1; }
done
echo "== installed nodes start /usr/bin/python3"
find "$WS/install" -name pixel_model.npz | grep -q . || { echo "the learned cue's model (pixel_model.npz) is not installed"; exit 1; }
echo "== the learned cue's model is installed"

# Run from the install space only: move the sources and the devel space away first, and put a
# python3 that cannot start first on PATH (the nodes must not depend on which python3 that is).
mkdir -p "$WORK/decoy" && printf '#!/bin/sh\necho decoy python3 >&2; exit 1\n' > "$WORK/decoy/python3"
chmod +x "$WORK/decoy/python3"
mv "$WS/src" "$WS/src.away" && mv "$WS/devel" "$WS/devel.away" && mv "$WS/build" "$WS/build.away"
PORT=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
env -i HOME="$HOME" PATH="$WORK/decoy:/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin" LANG=C.UTF-8 \
  ROS_MASTER_URI=http://127.0.0.1:$PORT ROS_HOSTNAME=localhost ROS_HOME="$WORK/ros_home" \
  WS="$WS" bash -c '
set -e
source "$WS/install/setup.bash"
roscore -p '"$PORT"' > "$ROS_HOME.roscore.log" 2>&1 &
CORE=$!
trap "kill \$LAUNCH \$CORE 2>/dev/null; wait" EXIT
for i in $(seq 50); do rostopic list >/dev/null 2>&1 && break; sleep 0.2; done
roslaunch fastorient fastorient.launch image:=/camera/image_raw > "$ROS_HOME.launch.log" 2>&1 &
LAUNCH=$!
/usr/bin/python3 - <<EOF
import sys, time
import rospy
from sensor_msgs.msg import Image
from fastorient.msg import Orientation
from fastorient.vision.synthetic import sample_scenes
rospy.init_node("install_check")
got = []
rospy.Subscriber("/fastorient/orientation", Orientation, got.append, queue_size=50)
pub = rospy.Publisher("/camera/image_raw", Image, queue_size=5)
scenes = sample_scenes(0)
deadline = time.time() + 60
sent = 0
while time.time() < deadline and len(got) < 10:
    s = scenes[sent % len(scenes)]
    rgb = s.rgb
    msg = Image(height=rgb.shape[0], width=rgb.shape[1], encoding="rgb8", step=rgb.shape[1] * 3,
                data=rgb.tobytes())
    msg.header.stamp = rospy.Time.now()
    msg.header.frame_id = "camera"
    pub.publish(msg)
    sent += 1
    time.sleep(0.2)
found = sum(m.found for m in got)
print(f"== install space: {len(got)} orientations for {sent} frames, {found} found")
sys.exit(0 if len(got) >= 10 and found >= 8 else 1)
EOF
'
