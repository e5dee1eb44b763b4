#!/usr/bin/env bash
# The Debian packages bwibots uses: Festival (text2wave) with a 16 kHz voice and espeak-ng for
# speech, sox to convert audio, and ROS 1 (rospy, the master, actionlib and the message packages
# the ROS backend speaks: hal/ros; check_urdf to check the robot_description served), Chromium, the browser the view's tests drive through Playwright
# (app/view), Mosquitto, the MQTT broker of the fleet (app/fleet), and g++, cmake and make, with which
# it then builds the real BehaviorTree.CPP the tests check our XML against (scripts/build-btcpp.sh;
# BWI_NO_BTCPP=1 leaves that out). Installs what is missing; does nothing when all is there. Needs
# root (or sudo) and Debian's package archive.
#
# Exits 1, naming each package it could not install, when any is still missing at the end: the
# tests of speech, ROS, the browser and the fleet would not run without them (and fail under CI=true).
# A package the archive lacks does not keep the others out: they are installed one by one then.
set -u
packages=(festival festvox-kallpc16k espeak-ng sox
          python3-rospy python3-rosmaster python3-actionlib python3-std-msgs python3-geometry-msgs
          python3-nav-msgs python3-sensor-msgs python3-actionlib-msgs python3-move-base-msgs python3-tf2-msgs
          python3-tf2-ros python3-rosbag python3-rosgraph-msgs liburdfdom-tools python3-visualization-msgs
          python3-std-srvs
          chromium mosquitto g++ cmake make)
missing_now() {
  local left=()
  for p in "$@"; do
    dpkg -s "$p" >/dev/null 2>&1 || left+=("$p")
  done
  echo "${left[*]}"
}
read -r -a missing <<< "$(missing_now "${packages[@]}")"
build_btcpp() {
  [ "${BWI_NO_BTCPP:-}" = 1 ] && exit 0
  bash "$(cd "$(dirname "$0")" && pwd)/build-btcpp.sh"
  exit $?
}
[ ${#missing[@]} -eq 0 ] && build_btcpp
if ! command -v apt-get >/dev/null 2>&1; then
  echo "install-debian.sh: no apt-get here; install these (speech, ROS, the browser and the broker): ${missing[*]}" >&2
  exit 1
fi
sudo=""
[ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null 2>&1 && sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
log=$(mktemp)
trap 'rm -f "$log"' EXIT
if ! $sudo apt-get update -qq >"$log" 2>&1; then
  echo "install-debian.sh: apt-get update failed:" >&2
  tail -5 "$log" >&2
fi
if ! $sudo apt-get install -y -qq "${missing[@]}" >"$log" 2>&1; then
  for p in "${missing[@]}"; do  # one the archive lacks fails the batch: the others one by one
    $sudo apt-get install -y -qq "$p" >>"$log" 2>&1
  done
fi
read -r -a left <<< "$(missing_now "${missing[@]}")"
if [ ${#left[@]} -ne 0 ]; then
  echo "install-debian.sh: could not install: ${left[*]}" >&2
  grep -E "^E:" "$log" | sort -u | head -10 >&2
  exit 1
fi
build_btcpp
