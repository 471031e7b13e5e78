#!/usr/bin/env bash
# The README's two-computer recipe, tried on one machine with two loopback addresses: "computer A"
# (ROS_IP=127.0.0.1) runs the master and camera_node, "computer B" (ROS_IP=127.0.0.2) runs
# fastorient_node. B must advertise and listen on its own address only, and the orientations must
# flow (`make check-multi-machine`, from a built checkout).
set -eo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
source "$REPO/build/devel/setup.bash"
WORK=$(mktemp -d /tmp/fastorient-mm-XXXX)
PORT=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$PORT ROS_HOME=$WORK
unset ROS_HOSTNAME
PIDS=()
trap 'kill "${PIDS[@]}" 2>/dev/null; wait 2>/dev/null' EXIT
python3 "$REPO/test/rostest/make_scenes" --out "$WORK/frames" --angles=-60,-30,0,30,60 --shape rectangle \
  --floor beige > "$WORK/scenes.json"

# computer A: the master and the camera
ROS_IP=127.0.0.1 roscore -p "$PORT" > "$WORK/roscore.log" 2>&1 & PIDS+=($!)
for i in $(seq 50); do rostopic list >/dev/null 2>&1 && break; sleep 0.2; done
ROS_IP=127.0.0.1 rosrun fastorient camera_node _source:="$WORK/frames" _rate:=5 \
  image_raw:=/camera/image_raw camera_info:=/camera/camera_info > "$WORK/camera.log" 2>&1 & PIDS+=($!)
# computer B: FastOrient
ROS_IP=127.0.0.2 rosrun fastorient fastorient_node image_raw:=/camera/image_raw \
  __name:=fastorient_node > "$WORK/fastorient.log" 2>&1 & PIDS+=($!)

ROS_IP=127.0.0.1 timeout 60 rostopic echo -n 3 /orientation/found > "$WORK/echo.log"
[ "$(grep -cx "True" "$WORK/echo.log")" = 3 ] || { echo "orientations did not flow:"; cat "$WORK/echo.log"; exit 1; }
URI=$(ROS_IP=127.0.0.1 rosnode info /fastorient_node 2>/dev/null | awk '/contacting node/{print $3}')
echo "== fastorient_node (computer B) advertises $URI"
case "$URI" in http://127.0.0.2:*) ;; *) echo "expected 127.0.0.2"; exit 1 ;; esac
PID=${PIDS[2]}
ADDRS=$(ss -ltnpH | awk -v p="pid=$PID," 'index($0, p) {print $4}' | sort -u | tr '\n' ' ')
echo "== fastorient_node listens on: $ADDRS"
for a in $ADDRS; do case "$a" in 127.0.0.2:*) ;; *) echo "listens on $a (expected 127.0.0.2 only)"; exit 1 ;; esac; done
echo "== two-address graph: 3 orientations from B read on A"
