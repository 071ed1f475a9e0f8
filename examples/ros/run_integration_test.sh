#!/bin/sh
# The node's integration test against a real ROS 1 graph, run by CTest
# (ros_integration):
#   1. a rosmaster on a free loopback port, private ROS_HOME and log folder;
#   2. rosbag record of the simulator's frames (shapesac_ros_integration publish:
#      tabletop Kinect frames, rolling-sphere LiDAR frames with their Imu);
#   3. two nodes (pipeline objects on the camera topic, started by roslaunch
#      from examples/ros/shapesac.launch where ROSLAUNCH is given, so the launch
#      file is tested too; ground on the LiDAR and Imu topics) and the checker
#      (shapesac_ros_integration check);
#   4. rosbag play at 3x the recording's 10 Hz: the frames arrive at 30 Hz;
#   5. the checker compares every result with the truth, checks that no frame
#      was dropped, sends bad messages, and draws the first frame's markers.
# usage: run_integration_test.sh NODE TOOL ROSMASTER RECORD PLAY WORKDIR [ROSLAUNCH LAUNCHFILE]
# Exit 0 passed, 1 failed, 77 skipped. The work folder keeps the logs, the
# truth and markers.png (the bag is removed after a pass).
set -u
NODE=$1 TOOL=$2 MASTER=$3 RECORD=$4 PLAY=$5 WORK=$6 LAUNCH=${7:-} LAUNCHFILE=${8:-}
rm -rf "$WORK" && mkdir -p "$WORK/ros_home" "$WORK/log" || exit 1

PORT=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])') || exit 1
export ROS_MASTER_URI="http://127.0.0.1:$PORT" ROS_IP=127.0.0.1 ROS_HOME="$WORK/ros_home" ROS_LOG_DIR="$WORK/log"
unset ROS_HOSTNAME ROS_NAMESPACE

PIDS=""
cleanup() {
    for p in $PIDS; do kill -INT "$p" 2>/dev/null; done
    sleep 1
    for p in $PIDS; do kill -KILL "$p" 2>/dev/null; done
}
trap cleanup EXIT
fail() { echo "ros_integration: $*"; for f in "$WORK"/*.log; do echo "--- $f"; tail -n 20 "$f"; done; exit 1; }

"$MASTER" --core -p "$PORT" >"$WORK/master.log" 2>&1 &
PIDS="$PIDS $!"
python3 - "$ROS_MASTER_URI" <<'PY' || fail "rosmaster did not start within 30 s"
import sys, time, xmlrpc.client
end = time.time() + 30
while time.time() < end:
    try:
        xmlrpc.client.ServerProxy(sys.argv[1]).getPid("/ros_integration")
        sys.exit(0)
    except OSError:
        time.sleep(0.1)
sys.exit(1)
PY

"$RECORD" -O "$WORK/sim.bag" /camera/depth/points /lidar/points /imu >"$WORK/record.log" 2>&1 &
REC=$!
PIDS="$PIDS $REC"
"$TOOL" publish --truth "$WORK/truth.json" --tabletop 24 --lidar-per-run 20 --period-ms 100 >"$WORK/publish.log" 2>&1 || fail "publish failed"
kill -INT "$REC"
wait "$REC"
[ -f "$WORK/sim.bag" ] || fail "rosbag record wrote no bag"

if [ -n "$LAUNCH" ] && [ -x "$LAUNCH" ] && [ -f "$LAUNCHFILE" ]; then
    # roslaunch finds the node through the package.xml configured beside it.
    ROS_PACKAGE_PATH="$(dirname "$NODE")${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}" \
        "$LAUNCH" "$LAUNCHFILE" name:=objects pipeline:=objects cloud:=/camera/depth/points >"$WORK/objects.log" 2>&1 &
    echo "ros_integration: the objects node started by roslaunch $LAUNCHFILE"
else
    "$NODE" __name:=objects _pipeline:=objects cloud:=/camera/depth/points >"$WORK/objects.log" 2>&1 &
fi
PIDS="$PIDS $!"
"$NODE" __name:=ground _pipeline:=ground cloud:=/lidar/points imu:=/imu >"$WORK/ground.log" 2>&1 &
PIDS="$PIDS $!"
"$TOOL" check --truth "$WORK/truth.json" --objects-node /objects --ground-node /ground --ready "$WORK/ready" \
    --png "$WORK/markers.png" --timeout 90 >"$WORK/check.log" 2>&1 &
CHECK=$!
PIDS="$PIDS $CHECK"
n=0
while [ ! -f "$WORK/ready" ]; do
    kill -0 "$CHECK" 2>/dev/null || fail "the checker exited before the nodes connected"
    n=$((n + 1)); [ $n -le 600 ] || fail "the nodes did not connect within 60 s"
    sleep 0.1
done
# -d 2: the nodes connect to the player's publishers before the first frame.
"$PLAY" -q -d 2 -r 3 "$WORK/sim.bag" >"$WORK/play.log" 2>&1 || fail "rosbag play failed"
wait "$CHECK"
RC=$?
cat "$WORK/check.log"
[ $RC -eq 0 ] || fail "the checks failed"
rm -f "$WORK/sim.bag"
exit 0
